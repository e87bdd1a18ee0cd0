// divitor-renderd end to end: the real binary on a temporary archive, phantom exams.
#include <signal.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>

#include <chrono>
#include <set>
#include <thread>

#include "core/archive/sqlite_index.h"
#include "core/image/nrrd.h"
#include "core/mesh/stl.h"
#include "tests/renderd/renderd_fixture.h"

namespace divitor::testing {

namespace fs = std::filesystem;
using archive::JobState;

namespace {

std::optional<archive::RenderJob> jobOf(const RenderdArchive& a, const std::string& exam) {
  auto index = a.index();
  std::optional<archive::RenderJob> last;
  for (const auto& j : index->listRenderJobs(std::nullopt))
    if (j.examCode == exam) last = j;
  return last;
}

template <class Pred>
bool waitFor(Pred pred, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return pred();
}

bool hasStagingFolder(const RenderdArchive& a) {
  std::error_code ec;
  if (!fs::is_directory(a.archive() / "exams")) return false;
  for (const auto& e : fs::directory_iterator(a.archive() / "exams", ec))
    if (e.path().filename().string().front() == '.') return true;
  return false;
}

}  // namespace

TEST(Renderd, RendersAPendingExamWithEveryOutputAndAVerifiedManifest) {
  RenderdArchive a;
  a.drop(a.phantomBatch("E100"));
  const auto r = a.renderNow();
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto names = verifyManifest(a.examDir("E100"));
  const std::set<std::string> got(names.begin(), names.end());
  for (const char* expected : {"maxillary.stl", "maxillary.ply", "mandible.stl", "mandible.ply", "render.xml",
                               "cuts/cuts.xml", "cuts/maxillary-midsagittal.stl", "snapshots/maxillary-occlusal.png",
                               "snapshots/mandible-frontal.png", "volume/maxillary.nrrd", "volume/mandible.nrrd",
                               "previews/maxillary.png", "occlusion.xml", "occluded.stl", "occluded.ply",
                               "cuts/occluded-midsagittal.stl", "snapshots/occluded-frontal.png",
                               "snapshots/occluded-midsagittal-cut.png", "teeth/maxillary/tooth-11.stl",
                               "teeth/mandible/tooth-46.stl", "teeth/maxillary-teeth.ply", "teeth/mandible-teeth.ply",
                               "teeth/teeth.xml", "teeth/tooth-grid.render.xml", "measurements.xml", "measurements.csv"})
    EXPECT_TRUE(got.count(expected)) << "missing " << expected;
  // The light volume is the cast's box, not the field of view, and holds the whole arch mesh.
  for (const char* arch : {"maxillary", "mandible"}) {
    const Volume light = readNrrd(a.examDir("E100") / "volume" / (std::string(arch) + ".nrrd")).volume;
    EXPECT_LT(light.size[0], 256) << arch;
    EXPECT_LT(light.size[1], 256) << arch;
    const Mesh mesh = readStl(a.examDir("E100") / (std::string(arch) + ".stl"));
    ASSERT_FALSE(mesh.vertices.empty());
    const Vec3 lo = light.toPatient(0, 0, 0), hi = light.toPatient(light.size[0] - 1, light.size[1] - 1, light.size[2] - 1);
    for (const Vec3& p : mesh.vertices) {
      ASSERT_TRUE(p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z && p.z <= hi.z)
          << arch << " vertex " << p.x << " " << p.y << " " << p.z << " outside the light volume";
    }
  }
  // The occlusion record finds the phantom's bed slope (2° about x) and both marks.
  pugi::xml_document occlusion;
  ASSERT_TRUE(occlusion.load_file((a.examDir("E100") / "occlusion.xml").c_str()));
  const auto root = occlusion.child("occlusion");
  EXPECT_NEAR(root.attribute("tilt-x-deg").as_double(), 2.0, 0.1);
  EXPECT_NEAR(root.attribute("tilt-y-deg").as_double(), 0.0, 0.1);
  EXPECT_EQ(std::distance(root.children("mark").begin(), root.children("mark").end()), 2);
  // The occluded model's mid-sagittal cut has closed sections (the two casts).
  pugi::xml_document cuts;
  ASSERT_TRUE(cuts.load_file((a.examDir("E100") / "cuts/cuts.xml").c_str()));
  const auto occludedCut = cuts.child("cuts").find_child_by_attribute("cut", "name", "occluded-midsagittal");
  ASSERT_TRUE(occludedCut);
  int closedSections = 0;
  for (auto sec : occludedCut.children("section")) closedSections += sec.attribute("closed").as_bool() ? 1 : 0;
  EXPECT_GE(closedSections, 2);
  // Its contacts record the arches' closest approach in that plane: the phantom's teeth
  // never touch (each stops short of the occlusal plane), so no contact, and the closest
  // pair lies between the base faces (19 mm apart), the maxillary point above.
  const auto contacts = occludedCut.child("contacts");
  EXPECT_EQ(contacts.attribute("count").as_int(-1), 0);
  const auto closest = contacts.child("closest");
  ASSERT_TRUE(closest);
  EXPECT_GT(closest.attribute("distance-mm").as_double(), 0.3);
  EXPECT_LT(closest.attribute("distance-mm").as_double(), 19.0);
  double ux = 0, uy = 0, uz = 0, lx = 0, ly = 0, lz = 0;
  ASSERT_EQ(std::sscanf(closest.attribute("maxillary").value(), "%lf %lf %lf", &ux, &uy, &uz), 3);
  ASSERT_EQ(std::sscanf(closest.attribute("mandible").value(), "%lf %lf %lf", &lx, &ly, &lz), 3);
  EXPECT_GT(uz, lz);
  // Every tooth of both casts, by the proposed grid, and measurements near the truth.
  pugi::xml_document teeth;
  ASSERT_TRUE(teeth.load_file((a.examDir("E100") / "teeth/teeth.xml").c_str()));
  for (auto arch : teeth.child("teeth").children("arch")) {
    EXPECT_STREQ(arch.attribute("status").value(), "segmented") << arch.attribute("reason").value();
    EXPECT_STREQ(arch.attribute("grid").value(), "proposed");
    EXPECT_EQ(std::distance(arch.children("tooth").begin(), arch.children("tooth").end()), 14);
  }
  const auto truth = nlohmann::json::parse(readFile(phantomPair() / "ground-truth.json"));
  pugi::xml_document measurements;
  ASSERT_TRUE(measurements.load_file((a.examDir("E100") / "measurements.xml").c_str()));
  for (const auto& cast : truth["casts"]) {
    const std::string jaw = cast["jaw"];
    const auto arch = measurements.select_node(("//arch[@name='" + jaw + "']").c_str()).node();
    ASSERT_TRUE(arch) << jaw;
    const auto width = [&](const char* name) {
      return arch.select_node((std::string("measurement[@name='") + name + "']").c_str()).node().attribute("value").as_double(-1);
    };
    EXPECT_NEAR(width("inter-canine-width"), cast["landmarks"]["interCanineWidth"].get<double>(), 0.3) << jaw;
    EXPECT_NEAR(width("inter-molar-width"), cast["landmarks"]["interMolarWidth"].get<double>(), 0.3) << jaw;
  }
  const double bolton =
      measurements.select_node("//measurement[@name='bolton-overall']").node().attribute("value").as_double(-1);
  const double trueBolton = truth["occlusion"]["boltonOverallPercent"].get<double>();
  EXPECT_NEAR(bolton, trueBolton, 0.01 * trueBolton);  // within 1 %

  const auto job = jobOf(a, "E100");
  ASSERT_TRUE(job);
  EXPECT_EQ(job->state, JobState::Finished);
  EXPECT_EQ(job->attempts, 1);
  EXPECT_EQ(a.index()->findExam("E100")->state, archive::ExamState::Finished);
  EXPECT_FALSE(hasStagingFolder(a));
  // Progress and the summary are logged.
  EXPECT_NE(r.err.find("stage=maxillary/surface"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("night: done 1/1"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("summary: finished 1, failed 0"), std::string::npos) << r.err;
  // Nothing left to do: a second run renders nothing again.
  const auto again = a.renderNow();
  EXPECT_EQ(again.exitCode, 0) << again.err;
  EXPECT_EQ(jobOf(a, "E100")->id, job->id);
  const auto list = run(a.daemonArgv({"--list"}));
  EXPECT_NE(list.out.find("E100"), std::string::npos);
  EXPECT_NE(list.out.find("finished"), std::string::npos);
}

TEST(Renderd, MalformedBatchAndCorruptSeriesFailOnlyTheirOwnJobs) {
  RenderdArchive a;
  a.drop(a.phantomBatch("GOOD1"));
  a.dropRaw("BAD1", "<render-batch version=\"1\">\n  <exam code=\"BAD1\"/>\n  <series role=\"maxillary\"");
  const fs::path corrupt = a.root() / "corrupt-series";
  fs::create_directories(corrupt);
  writeFile(corrupt / "1.dcm", std::string(4096, 'x'));
  auto bad2 = a.phantomBatch("BAD2");
  bad2.series[0].directory = corrupt.string();
  a.drop(bad2);
  const auto r = a.renderNow();
  EXPECT_EQ(r.exitCode, 1) << "failed jobs make --now exit 1\n" << r.err;
  EXPECT_EQ(jobOf(a, "GOOD1")->state, JobState::Finished);
  verifyManifest(a.examDir("GOOD1"));
  const auto bad1 = jobOf(a, "BAD1");
  ASSERT_TRUE(bad1);
  EXPECT_EQ(bad1->state, JobState::Failed);
  EXPECT_EQ(bad1->attempts, 1) << "bad input is not retried";
  // The error names the batch file (moved to spool/taken/ when taken) and its line.
  EXPECT_NE(bad1->lastError.find("spool/taken/BAD1."), std::string::npos) << bad1->lastError;
  EXPECT_NE(bad1->lastError.find(".render.xml:"), std::string::npos) << bad1->lastError;
  const auto b2 = jobOf(a, "BAD2");
  ASSERT_TRUE(b2);
  EXPECT_EQ(b2->state, JobState::Failed);
  EXPECT_NE(b2->lastError.find("corrupt-series"), std::string::npos) << b2->lastError;
  EXPECT_FALSE(fs::exists(a.examDir("BAD1")));
  EXPECT_FALSE(fs::exists(a.examDir("BAD2")));
  EXPECT_NE(r.err.find("summary: failed exam=BAD1"), std::string::npos) << r.err;
}

TEST(Renderd, CrashingWorkerIsRetriedThenFailedForGood) {
  RenderdArchive a({.retries = 1});
  a.drop(a.phantomBatch("CRASH1"));
  a.drop(a.phantomBatch("FINE1"));
  // In a sanitizer build ASan's own SEGV handler would turn the crash into exit status 1;
  // the daemon must see the signal, as in the release build.
  const auto r = a.renderNow({"DIVITOR_RENDER_FAULT=crash:CRASH1", "ASAN_OPTIONS=handle_segv=0"});
  EXPECT_EQ(r.exitCode, 1) << r.err;
  const auto crash = jobOf(a, "CRASH1");
  ASSERT_TRUE(crash);
  EXPECT_EQ(crash->state, JobState::Failed);
  EXPECT_EQ(crash->attempts, 2) << "one attempt and one retry";
  EXPECT_NE(crash->lastError.find("signal 11"), std::string::npos) << crash->lastError;
  EXPECT_EQ(jobOf(a, "FINE1")->state, JobState::Finished) << "the daemon goes on";
  // --retry queues it again; without the fault it renders.
  const auto retry = run(a.daemonArgv({"--retry", "CRASH1"}));
  ASSERT_EQ(retry.exitCode, 0) << retry.err;
  EXPECT_EQ(jobOf(a, "CRASH1")->state, JobState::Pending);
  ASSERT_EQ(a.renderNow().exitCode, 0);
  EXPECT_EQ(jobOf(a, "CRASH1")->state, JobState::Finished);
}

TEST(Renderd, HungWorkerIsKilledAtTheJobTimeout) {
  RenderdArchive a({.retries = 0, .jobTimeout = "2s"});
  a.drop(a.phantomBatch("HANG1"));
  const auto r = a.renderNow({"DIVITOR_RENDER_FAULT=hang:HANG1"});
  EXPECT_EQ(r.exitCode, 1);
  const auto job = jobOf(a, "HANG1");
  ASSERT_TRUE(job);
  EXPECT_EQ(job->state, JobState::Failed);
  EXPECT_NE(job->lastError.find("timed out after 2 s"), std::string::npos) << job->lastError;
}

TEST(Renderd, KillNineMidJobRequeuesItAndLeavesNoPartialExam) {
  RenderdArchive a;
  a.drop(a.phantomBatch("KILL1"));
  {
    Process daemon(a.daemonArgv(), {"DIVITOR_RENDER_FAULT=delay:60"}, a.root() / "daemon1.log");
    ASSERT_TRUE(waitFor([&] { return hasStagingFolder(a); }, std::chrono::seconds(120)))
        << readFile(a.root() / "daemon1.log");
    const auto running = jobOf(a, "KILL1");
    ASSERT_TRUE(running);
    EXPECT_EQ(running->state, JobState::Running);
    daemon.kill(SIGKILL);
    daemon.stop();
  }
  EXPECT_FALSE(fs::exists(a.examDir("KILL1"))) << "a half-made exam must never be visible";
  const auto r = a.renderNow();
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("re-queued 1 job"), std::string::npos) << r.err;
  EXPECT_EQ(jobOf(a, "KILL1")->state, JobState::Finished);
  verifyManifest(a.examDir("KILL1"));
  EXPECT_FALSE(hasStagingFolder(a));
}

TEST(Renderd, WindowIsHonouredAndARunningJobFinishesAfterItCloses) {
  RenderdArchive a({.window = "01:00-02:00"});
  const fs::path clock = a.root() / "clock";
  writeFile(clock, "12:00\n");
  a.drop(a.phantomBatch("WIN1"));
  Process daemon(a.daemonArgv(), {"DIVITOR_FAKE_CLOCK_FILE=" + clock.string(), "DIVITOR_RENDER_FAULT=delay:3"},
                 a.root() / "daemon.log");
  ASSERT_TRUE(waitFor([&] { return jobOf(a, "WIN1").has_value(); }, std::chrono::seconds(30)));
  std::this_thread::sleep_for(std::chrono::seconds(3));
  EXPECT_EQ(jobOf(a, "WIN1")->state, JobState::Pending) << "outside the window nothing starts";
  writeFile(clock, "01:30\n");
  ASSERT_TRUE(waitFor([&] { return jobOf(a, "WIN1")->state == JobState::Running; }, std::chrono::seconds(30)));
  writeFile(clock, "02:10\n");  // the window closes while the job runs
  ASSERT_TRUE(waitFor([&] { return jobOf(a, "WIN1")->state == JobState::Finished; }, std::chrono::seconds(120)))
      << readFile(a.root() / "daemon.log");
  a.drop(a.phantomBatch("WIN2"));
  std::this_thread::sleep_for(std::chrono::seconds(4));
  ASSERT_TRUE(jobOf(a, "WIN2"));
  EXPECT_EQ(jobOf(a, "WIN2")->state, JobState::Pending) << "the closed window starts nothing new";
  EXPECT_EQ(daemon.stop(), 0);
  const std::string log = readFile(a.root() / "daemon.log");
  EXPECT_NE(log.find("window closed"), std::string::npos) << log;
}

TEST(Renderd, TwoDaemonsOnOneIndexNeverRenderTheSameJob) {
  RenderdArchive a;
  const std::vector<std::string> exams{"TWO1", "TWO2", "TWO3", "TWO4"};
  for (const auto& e : exams) a.drop(a.phantomBatch(e));
  {
    Process d1(a.daemonArgv({"--now"}), {}, a.root() / "d1.log");
    Process d2(a.daemonArgv({"--now"}), {}, a.root() / "d2.log");
    ASSERT_TRUE(waitFor([&] { return !d1.running() && !d2.running(); }, std::chrono::seconds(300)));
  }
  const std::string logs = readFile(a.root() / "d1.log") + readFile(a.root() / "d2.log");
  for (const auto& e : exams) {
    const auto job = jobOf(a, e);
    ASSERT_TRUE(job) << e;
    EXPECT_EQ(job->state, JobState::Finished) << e << "\n" << logs;
    EXPECT_EQ(job->attempts, 1) << e;
    size_t starts = 0;
    for (size_t p = logs.find("exam=" + e + " attempt="); p != std::string::npos; p = logs.find("exam=" + e + " attempt=", p + 1))
      ++starts;
    EXPECT_EQ(starts, 1u) << e << " was started " << starts << " times\n" << logs;
  }
}

TEST(Renderd, BadCommandLineAndConfigAreUsageOrInputErrors) {
  RenderdArchive a;
  EXPECT_EQ(run({binaryPath("divitor-renderd").string()}).exitCode, 2);
  EXPECT_EQ(run(a.daemonArgv({"--bogus"})).exitCode, 2);
  writeFile(a.root() / "bad.xml", "<divitor><renderd workers=\"-1\"/></divitor>");
  const auto r = run({binaryPath("divitor-renderd").string(), "--config", (a.root() / "bad.xml").string(), "--now"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("bad.xml:1"), std::string::npos) << r.err;
  EXPECT_EQ(run(a.daemonArgv({"--check-config"})).exitCode, 0);
  EXPECT_EQ(run(a.daemonArgv({"--retry", "NOPE"})).exitCode, 1);
}

}  // namespace divitor::testing
