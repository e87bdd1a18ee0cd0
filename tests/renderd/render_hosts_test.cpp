// Several render hosts on one PostgreSQL index (docs/postgresql.md): jobs claimed with
// SKIP LOCKED and leases, a host killed with SIGKILL mid-job loses its lease and another
// host renders the job; every exam rendered (published) exactly once, none twice at once.
#include <gtest/gtest.h>

#include <signal.h>

#include <map>
#include <regex>
#include <thread>

#include "tests/renderd/renderd_fixture.h"
#include "tests/testing/postgres_cluster.h"

namespace divitor::testing {
namespace {

using archive::JobState;


// "exam=E attempt=N started" lines per exam in a daemon log.
std::map<std::string, int> startsIn(const std::string& log) {
  std::map<std::string, int> starts;
  static const std::regex line("exam=([A-Z0-9]+) attempt=[0-9]+ started");
  for (auto it = std::sregex_iterator(log.begin(), log.end(), line); it != std::sregex_iterator(); ++it)
    ++starts[(*it)[1].str()];
  return starts;
}

TEST(RenderHosts, ThreeHostsOnPostgresqlOneKilledMidJob) {
  PostgresCluster& cluster = PostgresCluster::shared();
  const std::string db = cluster.createDatabase();
  RenderdArchive a({.lease = "5s", .pgConnection = cluster.connection(db)});
  const std::vector<std::string> exams{"H1", "H2", "H3", "H4", "H5"};
  for (const auto& e : exams) a.drop(a.phantomBatch(e));

  // Host A's worker hangs: it holds one job when it is killed.
  Process hostA(a.daemonArgv(), {"DIVITOR_RENDER_FAULT=delay:120"}, a.root() / "a.log");
  std::string killedExam;
  ASSERT_TRUE(eventually(
      [&] {
        for (const auto& j : a.index()->listRenderJobs(JobState::Running))
          if (j.leaseOwner.ends_with(":" + std::to_string(hostA.pid()))) killedExam = j.examCode;
        return !killedExam.empty();
      },
      std::chrono::seconds(180)))
      << readFile(a.root() / "a.log");
  hostA.kill(SIGKILL);
  hostA.stop();

  Process hostB(a.daemonArgv(), {}, a.root() / "b.log");
  Process hostC(a.daemonArgv(), {}, a.root() / "c.log");
  const bool done = eventually(
      [&] {
        const auto jobs = a.index()->listRenderJobs(std::nullopt);
        return jobs.size() == exams.size() &&
               std::all_of(jobs.begin(), jobs.end(), [](const auto& j) { return j.state == JobState::Finished; });
      },
      std::chrono::seconds(300));
  hostB.stop();
  hostC.stop();
  const std::string logB = readFile(a.root() / "b.log"), logC = readFile(a.root() / "c.log");
  ASSERT_TRUE(done) << logB << logC;

  const auto index = a.index();
  EXPECT_TRUE(index->listRenderJobs(JobState::Running).empty()) << "no job left claimed";
  const auto startsB = startsIn(logB), startsC = startsIn(logC);
  for (const auto& e : exams) {
    const auto versions = index->listExamVersions(e);
    EXPECT_EQ(versions.size(), 1u) << e << " published " << versions.size() << " times";
    const int starts = (startsB.count(e) ? startsB.at(e) : 0) + (startsC.count(e) ? startsC.at(e) : 0);
    EXPECT_EQ(starts, 1) << e << " started " << starts << " times on the surviving hosts\n" << logB << logC;
    verifyManifest(a.examDir(e));
  }
  // The killed host's job went back to pending with its interrupted attempt not counted:
  // its attempts are the surviving hosts' starts plus any attempt host A ended itself
  // before it was killed (under load its worker may time out and A retry it).
  const std::string logA = readFile(a.root() / "a.log");
  const auto startsA = startsIn(logA);
  for (const auto& j : index->listRenderJobs(std::nullopt)) {
    if (j.examCode != killedExam) continue;
    const int onA = startsA.count(killedExam) ? startsA.at(killedExam) : 0;
    const int survivors = (startsB.count(killedExam) ? startsB.at(killedExam) : 0) +
                          (startsC.count(killedExam) ? startsC.at(killedExam) : 0);
    EXPECT_GE(onA, 1) << logA;
    EXPECT_EQ(j.attempts, (onA - 1) + survivors) << killedExam << "\n" << logA;
  }
  EXPECT_NE((logB + logC).find("re-queued"), std::string::npos) << logB << logC;
}

}  // namespace
}  // namespace divitor::testing
