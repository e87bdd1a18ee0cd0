// A lab of several machines on one PostgreSQL index (docs/postgresql.md): two divitor-scp
// nodes on one shared archive folder and three divitor-renderd hosts. Every exam's series
// arrive split over both nodes (associations balanced between them); one render host is
// killed with SIGKILL while it holds a job. Every instance is stored once, every series
// completes once (on one node), every exam gets one render job and is published once, no
// job is left claimed, and each node's query endpoint shows a clinic only its own exams.
#include <gtest/gtest.h>

#include <signal.h>

#include <map>
#include <regex>
#include <set>
#include <thread>

#include "core/archive/open_index.h"
#include "core/config/config.h"
#include "core/protocol/messages.h"
#include "core/protocol/request_xml.h"
#include "core/protocol/response_xml.h"
#include "tests/renderd/renderd_fixture.h"
#include "tests/testing/postgres_cluster.h"

namespace divitor::testing {
namespace {

namespace fs = std::filesystem;
using archive::JobState;

constexpr int kExams = 20;

struct Node {
  int dicomPort = 0, queryPort = 0;
  fs::path config, log;
};

std::string examCode(int seed) { return "PH" + std::to_string(seed); }

// One storescu association per call, as a scanner sends; TCP_NODELAY as DCMTK needs.
RunResult storescu(int port, const std::vector<fs::path>& files) {
  std::vector<std::string> argv{"storescu", "-v", "-aet", "CT01", "-aec", "DIVITOR", "127.0.0.1", std::to_string(port)};
  for (const auto& f : files) argv.push_back(f.string());
  return run(argv, std::chrono::seconds(300), {"TCP_NODELAY=1"});
}

std::string post(int port, const std::string& key, const std::string& requestXml, const fs::path& dir) {
  const fs::path request = dir / ("request-" + std::to_string(port) + ".xml");
  writeFile(request, requestXml);
  const RunResult r = run({"curl", "-sS", "--max-time", "20", "-X", "POST", "-H", "Content-Type: application/xml", "-H",
                           "Authorization: Bearer " + key, "--data-binary", "@" + request.string(),
                           "http://127.0.0.1:" + std::to_string(port) + "/v1/xml"},
                          std::chrono::seconds(30));
  EXPECT_EQ(r.exitCode, 0) << r.err;
  return r.out;
}

std::set<std::string> examsSeenBy(int port, const std::string& key, const fs::path& dir) {
  protocol::QueryExamsRequest all;
  all.limit = 100;
  const std::string body = post(port, key, protocol::requestXml(all), dir);
  const auto response = protocol::parseResponse(body, "query-exams response");
  std::set<std::string> codes;
  if (!std::holds_alternative<protocol::ExamListResponse>(response)) {
    ADD_FAILURE() << body;
    return codes;
  }
  for (const auto& e : std::get<protocol::ExamListResponse>(response).exams) codes.insert(e.code);
  return codes;
}

// "series UID: complete, N instances" lines of the SCP logs: per series, how often each
// number of instances was completed. A series that went quiet for stable-seconds while its
// sender paused completes with what it had and again once the rest arrived (a new state);
// two nodes completing one state would show the same N twice.
std::map<std::string, std::map<int, int>> completionsIn(const std::string& logs) {
  std::map<std::string, std::map<int, int>> out;
  static const std::regex line("series ([0-9.]+): complete, ([0-9]+) instances, exam");
  for (auto it = std::sregex_iterator(logs.begin(), logs.end(), line); it != std::sregex_iterator(); ++it)
    ++out[(*it)[1].str()][std::stoi((*it)[2].str())];
  return out;
}

TEST(LabOnPostgresql, TwoScpNodesAndThreeRenderHostsRenderEveryExamOnce) {
  PostgresCluster& cluster = PostgresCluster::shared();
  const std::string connection = cluster.connection(cluster.createDatabase());
  TempDir dir("divitor-lab");
  const fs::path archiveRoot = dir.path() / "shared-archive";  // a network file system in a lab
  Node nodes[2];
  for (int i = 0; i < 2; ++i) {
    Node& n = nodes[i];
    n.dicomPort = freeLoopbackPort();
    n.queryPort = freeLoopbackPort();
    n.config = dir.path() / ("node" + std::to_string(i) + ".xml");
    n.log = dir.path() / ("scp" + std::to_string(i) + ".log");
    // stable-seconds well above the senders' pauses on a loaded 2-core machine (2 s were
    // exceeded once in CI: a series completed with part of its instances, then again).
    writeFile(n.config, "<divitor>\n  <archive root=\"" + archiveRoot.string() + "\" index=\"postgresql\" connection=\"" +
                            connection + "\"/>\n  <scp aet=\"DIVITOR\" bind=\"127.0.0.1\" port=\"" +
                            std::to_string(n.dicomPort) + "\" stable-seconds=\"10\"/>\n  <query bind=\"127.0.0.1\" port=\"" +
                            std::to_string(n.queryPort) +
                            "\"/>\n  <renderd workers=\"1\" window=\"always\" job-timeout=\"600s\" retries=\"1\" "
                            "retry-backoff=\"0s\" lease=\"5s\" poll=\"1s\"/>\n  <log level=\"info\"/>\n</divitor>\n");
  }
  // The exams' clinics, registered before the scans (odd seeds North, even South).
  {
    const auto index = archive::openIndex(config::loadConfig(nodes[0].config).archive);
    for (int seed = 1; seed <= kExams; ++seed)
      index->registerReceipt(examCode(seed), {seed % 2 ? "North" : "South", "", "", "", "", ""}, 1);
  }
  const auto addKey = [&](const std::string& clinic) {
    const RunResult r =
        run({binaryPath("divitor").string(), "clinic", "add", clinic, "--config", nodes[1].config.string()});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return r.out.substr(0, r.out.find_first_of("\r\n"));
  };
  const std::string north = addKey("North"), south = addKey("South");

  // The casts, each exam its own study (seeded UIDs and accession PH<seed>); small slices.
  std::vector<std::vector<fs::path>> halves(2);
  std::set<std::string> sopUids;
  for (int seed = 1; seed <= kExams; ++seed) {
    const fs::path out = dir.path() / ("cast" + std::to_string(seed));
    const RunResult made = run({binaryPath("divitor").string(), "phantom", "--pair", "--size", "256", "--spacing", "0.8",
                                "--seed", std::to_string(seed), "--threads", "1", "--out", out.string()});
    ASSERT_EQ(made.exitCode, 0) << made.err;
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(out))
      if (e.path().extension() == ".dcm") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (std::size_t k = 0; k < files.size(); ++k) halves[k % 2].push_back(files[k]);  // every series on both nodes
  }
  const std::size_t total = halves[0].size() + halves[1].size();

  std::vector<std::unique_ptr<Process>> scps;
  for (const Node& n : nodes) {
    scps.push_back(std::make_unique<Process>(
        std::vector<std::string>{binaryPath("divitor-scp").string(), "--config", n.config.string()},
        std::vector<std::string>{}, n.log));
    ASSERT_TRUE(waitForPort(n.dicomPort, std::chrono::milliseconds(20000))) << readFile(n.log);
  }
  // Three render hosts; host A's worker holds its job (delay) until A is killed.
  const auto renderd = [&](const std::string& name, const std::vector<std::string>& env) {
    return std::make_unique<Process>(
        std::vector<std::string>{binaryPath("divitor-renderd").string(), "--config", nodes[0].config.string()}, env,
        dir.path() / (name + ".log"));
  };
  auto hostA = renderd("renderd-a", {"DIVITOR_RENDER_FAULT=delay:600"});
  auto hostB = renderd("renderd-b", {});
  auto hostC = renderd("renderd-c", {});

  // Both nodes receive at once: each half over its own associations.
  RunResult sent[2];
  {
    std::thread other([&] { sent[1] = storescu(nodes[1].dicomPort, halves[1]); });
    sent[0] = storescu(nodes[0].dicomPort, halves[0]);
    other.join();
  }
  for (int i = 0; i < 2; ++i) ASSERT_EQ(sent[i].exitCode, 0) << sent[i].err.substr(0, 4000) << readFile(nodes[i].log);

  const auto index = archive::openIndex(config::loadConfig(nodes[0].config).archive);
  const std::string ownerA = ":" + std::to_string(hostA->pid());
  ASSERT_TRUE(eventually(
      [&] {
        for (const auto& j : index->listRenderJobs(JobState::Running))
          if (j.leaseOwner.ends_with(ownerA)) return true;
        return false;
      },
      std::chrono::seconds(300)))
      << readFile(dir.path() / "renderd-a.log") << readFile(nodes[0].log);
  hostA->kill(SIGKILL);
  hostA->stop();

  const bool done = eventually(
      [&] {
        const auto jobs = index->listRenderJobs(std::nullopt);
        return jobs.size() >= static_cast<std::size_t>(kExams) &&
               std::all_of(jobs.begin(), jobs.end(), [](const auto& j) { return j.state == JobState::Finished; });
      },
      std::chrono::seconds(900));
  const std::string renderLogs = readFile(dir.path() / "renderd-b.log") + readFile(dir.path() / "renderd-c.log");
  const std::string scpLogs = readFile(nodes[0].log) + readFile(nodes[1].log);
  ASSERT_TRUE(done) << renderLogs.substr(renderLogs.size() > 20000 ? renderLogs.size() - 20000 : 0);

  // Every instance once, in the index and on disk.
  std::size_t rows = 0;
  for (archive::RowId after = 0;;) {
    const auto page = index->listInstances(after, 500);
    if (page.empty()) break;
    for (const auto& row : page) {
      EXPECT_TRUE(sopUids.insert(row.sopInstanceUid).second) << row.sopInstanceUid << " twice";
      EXPECT_TRUE(fs::exists(archiveRoot / row.path)) << row.path;
      after = row.id;
    }
    rows += page.size();
  }
  EXPECT_EQ(rows, total);
  EXPECT_EQ(countFiles(archiveRoot / "dicom", ".dcm"), total);

  // Every series state completed once, by one node, the last one with all its instances;
  // every exam one published version.
  const auto completions = completionsIn(scpLogs);
  EXPECT_EQ(completions.size(), 2u * kExams) << scpLogs.substr(0, 20000);
  for (const auto& [series, byCount] : completions) {
    for (const auto& [instances, n] : byCount)
      EXPECT_EQ(n, 1) << "series " << series << " completed " << n << " times with " << instances << " instances";
    const auto row = index->findSeries(series);
    ASSERT_TRUE(row) << series;
    EXPECT_EQ(byCount.rbegin()->first, row->instanceCount) << "series " << series << ": the last completion had all";
  }
  std::map<std::string, int> jobsPerExam;
  for (const auto& j : index->listRenderJobs(std::nullopt)) ++jobsPerExam[j.examCode];
  EXPECT_TRUE(index->listRenderJobs(JobState::Running).empty()) << "a job left claimed";
  for (int seed = 1; seed <= kExams; ++seed) {
    const std::string code = examCode(seed);
    EXPECT_EQ(jobsPerExam[code], 1) << code << " got " << jobsPerExam[code] << " render jobs";
    EXPECT_EQ(index->listExamVersions(code).size(), 1u) << code;
    const auto exam = index->findExam(code);
    ASSERT_TRUE(exam) << code;
    EXPECT_EQ(exam->state, archive::ExamState::Finished) << code;
    verifyManifest(archiveRoot / "exams" / code);
  }

  // Keys and clinics are the database's: the same answer on both nodes, each clinic its own.
  std::set<std::string> northExams, southExams;
  for (int seed = 1; seed <= kExams; ++seed) (seed % 2 ? northExams : southExams).insert(examCode(seed));
  for (const Node& n : nodes) {
    EXPECT_EQ(examsSeenBy(n.queryPort, north, dir.path()), northExams) << "node on port " << n.queryPort;
    EXPECT_EQ(examsSeenBy(n.queryPort, south, dir.path()), southExams) << "node on port " << n.queryPort;
    const std::string other = post(n.queryPort, north, protocol::requestXml(protocol::ExamManifestRequest{"PH2"}), dir.path());
    const auto refused = protocol::parseResponse(other, "exam-manifest response");
    EXPECT_TRUE(std::holds_alternative<protocol::ErrorResponse>(refused)) << other;
  }
  hostB->stop();
  hostC->stop();
  for (auto& p : scps) EXPECT_EQ(p->stop(std::chrono::seconds(20)), 0);
}

}  // namespace
}  // namespace divitor::testing
