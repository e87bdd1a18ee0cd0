// divitor-renderd end to end: the real binary on a temporary archive, phantom exams.
#include <signal.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>

#include <algorithm>
#include <chrono>
#include <set>
#include <thread>

#include "core/archive/heartbeat.h"
#include "core/archive/sqlite_index.h"
#include "core/dicom/instance_file.h"
#include "core/dicom/series.h"
#include "core/image/nrrd.h"
#include "core/mesh/stl.h"
#include "core/protocol/exam_manifest.h"
#include "core/protocol/request_xml.h"
#include "core/protocol/response_xml.h"
#include "core/render/manifest_measurements.h"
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

TEST(Renderd, ManifestCarriesEveryMeasurementOfMeasurementsXmlThroughTheLiveQuery) {
  RenderdArchive a({.query = true});
  a.drop(a.phantomBatch("E101"));
  const auto r = a.renderNow();
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto expected = render::readManifestMeasurements(a.examDir("E101") / "measurements.xml");
  // Both casts' 14 teeth, three values each, three arch values each, and two Bolton ratios.
  EXPECT_EQ(expected.size(), 2u * (14 * 3 + 3) + 2);
  EXPECT_EQ(protocol::readExamManifest(a.examDir("E101")).measurements, expected);
  const std::string key = a.addClinicKey("North");
  const auto query = a.startQuery();
  const std::string body = query->post(key, protocol::requestXml(protocol::ExamManifestRequest{"E101"}));
  const auto response = protocol::parseResponse(body, "exam-manifest response");
  ASSERT_TRUE(std::holds_alternative<protocol::ManifestResponse>(response)) << body;
  const auto& manifest = std::get<protocol::ManifestResponse>(response);
  EXPECT_EQ(manifest.measurements, expected);
  // measurements.xml itself, as a clinic sees it: the same names, teeth, values.
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file((a.examDir("E101") / "measurements.xml").c_str()));
  const auto all = doc.select_nodes("//measurement");
  ASSERT_EQ(all.size(), manifest.measurements.size());
  size_t i = 0;
  for (const auto& n : all) {
    const auto& m = manifest.measurements[i++];
    EXPECT_EQ(m.name, n.node().attribute("name").value());
    EXPECT_EQ(m.tooth, n.node().attribute("tooth").as_int(0));
    EXPECT_EQ(m.value, n.node().attribute("value").value());
    EXPECT_EQ(m.absent, n.node().attribute("absent").value());
  }
}

// A malformed batch fails its job at once; a corrupt series takes only its own arch: the
// exam is published with the other arch and says what is missing; a job whose every series
// is corrupt fails.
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
  auto bad3 = a.phantomBatch("BAD3");
  for (auto& series : bad3.series) series.directory = corrupt.string();
  a.drop(bad3);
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
  EXPECT_EQ(b2->state, JobState::Finished);
  EXPECT_NE(b2->attention.find("maxillary/volume failed"), std::string::npos) << b2->attention;
  EXPECT_NE(b2->attention.find("corrupt-series"), std::string::npos) << b2->attention;
  const auto names = verifyManifest(a.examDir("BAD2"));
  EXPECT_NE(std::find(names.begin(), names.end(), "mandible.stl"), names.end());
  EXPECT_EQ(std::find(names.begin(), names.end(), "maxillary.stl"), names.end());
  const auto b3 = jobOf(a, "BAD3");
  ASSERT_TRUE(b3);
  EXPECT_EQ(b3->state, JobState::Failed);
  EXPECT_EQ(b3->attempts, 1) << "bad input is not retried";
  EXPECT_NE(b3->lastError.find("corrupt-series"), std::string::npos) << b3->lastError;
  EXPECT_FALSE(fs::exists(a.examDir("BAD1")));
  EXPECT_FALSE(fs::exists(a.examDir("BAD3")));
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
    ASSERT_TRUE(eventually([&] { return hasStagingFolder(a); }, std::chrono::seconds(120)))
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
  // The daemon says when it holds a job back: after that, and after the loop came round
  // again (the delay fault holds a started job for 3 s), the job must still be pending.
  const fs::path log = a.root() / "daemon.log";
  const auto logged = [&](const std::string& text) { return fs::exists(log) && readFile(log).find(text) != std::string::npos; };
  ASSERT_TRUE(eventually([&] { return logged("exam=WIN1 waits for the window 01:00-02:00"); }, std::chrono::seconds(30)))
      << readFile(a.root() / "daemon.log");
  EXPECT_EQ(jobOf(a, "WIN1")->state, JobState::Pending) << "outside the window nothing starts";
  writeFile(clock, "01:30\n");
  ASSERT_TRUE(eventually([&] { return jobOf(a, "WIN1")->state == JobState::Running; }, std::chrono::seconds(30)));
  writeFile(clock, "02:10\n");  // the window closes while the job runs
  ASSERT_TRUE(eventually([&] { return jobOf(a, "WIN1")->state == JobState::Finished; }, std::chrono::seconds(120)))
      << readFile(a.root() / "daemon.log");
  // The job's stage durations reach the host's heartbeat (the SCP's /metrics reads them):
  // one run of every stage the worker logged.
  std::optional<archive::Heartbeat> beat;
  ASSERT_TRUE(eventually(
      [&] {
        const auto beats = archive::readHeartbeats(a.archive());
        beat = beats.size() == 1 ? beats[0].beat : std::nullopt;
        return beat && beat->stages.count("manifest") == 1;
      },
      std::chrono::seconds(20)))
      << readFile(log);
  for (const std::string stage : {"maxillary/volume", "maxillary/surface", "mandible/surface", "manifest"}) {
    ASSERT_EQ(beat->stages.count(stage), 1u) << stage;
    EXPECT_EQ(beat->stages.at(stage).count(), 1u) << stage;
    EXPECT_TRUE(logged("exam=WIN1 stage=" + stage + " seconds=")) << stage;
  }
  EXPECT_GT(beat->stages.at("maxillary/surface").sum, 0);
  a.drop(a.phantomBatch("WIN2"));
  ASSERT_TRUE(eventually([&] { return logged("exam=WIN2 waits for the window"); }, std::chrono::seconds(30)))
      << readFile(a.root() / "daemon.log");
  ASSERT_TRUE(jobOf(a, "WIN2"));
  EXPECT_EQ(jobOf(a, "WIN2")->state, JobState::Pending) << "the closed window starts nothing new";
  EXPECT_EQ(readFile(a.root() / "daemon.log").find("exam=WIN2 attempt"), std::string::npos) << "never started";
  EXPECT_EQ(daemon.stop(), 0);
  EXPECT_TRUE(logged("window closed")) << readFile(log);
}

// SIGTERM: a running job finishes and publishes within stop-timeout; past it, the job is
// stopped and re-queued, never half-published.
TEST(Renderd, StopLetsARunningJobFinishWithinStopTimeoutAndRequeuesItPastIt) {
  for (const bool inTime : {true, false}) {
    SCOPED_TRACE(inTime ? "stop-timeout 20s" : "stop-timeout 1s");
    RenderdArchive a({.stopTimeout = inTime ? "20s" : "1s"});
    a.drop(a.phantomBatch("STOP1"));
    const fs::path log = a.root() / "daemon.log";
    // The delay fault holds the rendered job 4 s before it publishes.
    Process daemon(a.daemonArgv(), {"DIVITOR_RENDER_FAULT=delay:4"}, log);
    ASSERT_TRUE(eventually(
        [&] {
          return fs::exists(log) && readFile(log).find("exam=STOP1 stage=manifest") != std::string::npos;
        },
        std::chrono::seconds(120)))
        << readFile(log);
    EXPECT_EQ(daemon.stop(std::chrono::seconds(30)), 0) << readFile(log);
    const std::string text = readFile(log);
    EXPECT_NE(text.find("may finish within stop-timeout"), std::string::npos) << text;
    const auto job = jobOf(a, "STOP1");
    ASSERT_TRUE(job);
    if (inTime) {
      EXPECT_EQ(job->state, JobState::Finished) << text;
      EXPECT_TRUE(fs::exists(a.examDir("STOP1") / "manifest.xml"));
      EXPECT_EQ(text.find("interrupted by shutdown"), std::string::npos) << text;
    } else {
      EXPECT_EQ(job->state, JobState::Pending) << text;
      EXPECT_FALSE(fs::exists(a.examDir("STOP1"))) << "nothing published by a stopped worker";
      EXPECT_NE(text.find("exam=STOP1 interrupted by shutdown: re-queued"), std::string::npos) << text;
    }
  }
}

TEST(Renderd, TwoDaemonsOnOneIndexNeverRenderTheSameJob) {
  RenderdArchive a;
  const std::vector<std::string> exams{"TWO1", "TWO2", "TWO3", "TWO4"};
  for (const auto& e : exams) a.drop(a.phantomBatch(e));
  {
    Process d1(a.daemonArgv({"--now"}), {}, a.root() / "d1.log");
    Process d2(a.daemonArgv({"--now"}), {}, a.root() / "d2.log");
    ASSERT_TRUE(eventually([&] { return !d1.running() && !d2.running(); }, std::chrono::seconds(300)));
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
  // No --config: $DIVITOR_CONFIG, else the installed config; absent, an input error naming it.
  const auto absent = run({binaryPath("divitor-renderd").string(), "--check-config"}, std::chrono::seconds(30),
                          {"DIVITOR_CONFIG=" + (a.root() / "none.xml").string()});
  EXPECT_EQ(absent.exitCode, 1);
  EXPECT_NE(absent.err.find("none.xml"), std::string::npos) << absent.err;
  EXPECT_EQ(run(a.daemonArgv({"--bogus"})).exitCode, 2);
  writeFile(a.root() / "bad.xml", "<divitor><renderd workers=\"-1\"/></divitor>");
  const auto r = run({binaryPath("divitor-renderd").string(), "--config", (a.root() / "bad.xml").string(), "--now"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("bad.xml:1"), std::string::npos) << r.err;
  EXPECT_EQ(run(a.daemonArgv({"--check-config"})).exitCode, 0);
  EXPECT_EQ(run(a.daemonArgv({"--retry", "NOPE"})).exitCode, 1);
}

}  // namespace divitor::testing

namespace divitor::testing {

namespace {

std::set<std::string> manifestNames(const RenderdArchive& a, const std::string& exam) {
  const auto names = verifyManifest(a.examDir(exam));
  return {names.begin(), names.end()};
}

bool startsWithAny(const std::string& name, const std::vector<std::string>& prefixes) {
  return std::any_of(prefixes.begin(), prefixes.end(), [&](const std::string& p) { return name.rfind(p, 0) == 0; });
}

}  // namespace

// Each stage fails in turn (one exam per stage, one daemon run): the exam is published
// with exactly the files that do not depend on that stage, its manifest names the stage
// for each missing output, and the job and exam are finished with attention.
TEST(RenderdStages, AFailureInEachStageGivesAPartialExamWithExactlyTheIndependentOutputs) {
  RenderdArchive a({.workers = 2});
  const std::vector<std::string> occluded{"occlusion.xml", "occluded.", "cuts/occluded-", "snapshots/occluded-"};
  const std::vector<std::string> occludedModel{"occluded.", "cuts/occluded-", "snapshots/occluded-"};
  struct Case {
    std::string stage;
    std::vector<std::string> lost;  // prefixes of the files that depend on it
  };
  std::vector<Case> cases;
  for (const std::string arch : {"maxillary", "mandible"}) {
    std::vector<std::string> surface{arch + ".stl", arch + ".ply", "cuts/" + arch + "-", "snapshots/" + arch + "-",
                                     "volume/" + arch + ".nrrd"};
    surface.insert(surface.end(), occludedModel.begin(), occludedModel.end());
    std::vector<std::string> validate{"cuts/" + arch + "-"};
    validate.insert(validate.end(), occludedModel.begin(), occludedModel.end());
    // An arch whose series cannot be read loses everything of its own, the occlusion
    // and the occluded model; the other arch's teeth still give measurements.
    std::vector<std::string> volume{surface};
    volume.insert(volume.end(), {"previews/" + arch + ".png", "teeth/" + arch + "/", "teeth/" + arch + "-teeth.ply"});
    volume.insert(volume.end(), occluded.begin(), occluded.end());
    cases.push_back({arch + "/volume", volume});
    cases.push_back({arch + "/marks", occluded});
    cases.push_back({arch + "/surface", surface});
    cases.push_back({arch + "/validate", validate});
    cases.push_back({arch + "/teeth", {"teeth/" + arch + "/", "teeth/" + arch + "-teeth.ply"}});
    cases.push_back({arch + "/meshes", {arch + ".stl", arch + ".ply"}});
    cases.push_back({arch + "/cuts", {"cuts/" + arch + "-"}});
    cases.push_back({arch + "/snapshots", {"snapshots/" + arch + "-"}});
    cases.push_back({arch + "/volume-files", {"volume/" + arch + ".nrrd"}});
    cases.push_back({arch + "/preview", {"previews/" + arch + ".png"}});
  }
  cases.push_back({"occlusion", occluded});
  cases.push_back({"occluded-model", occludedModel});
  cases.push_back({"measurements", {"measurements."}});
  cases.push_back({"teeth-records", {"teeth/teeth.xml", "teeth/tooth-grid.render.xml"}});
  a.drop(a.phantomBatch("FULL"));
  std::string faults;
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string exam = "F" + std::to_string(i);
    a.drop(a.phantomBatch(exam));
    faults += (faults.empty() ? "" : ",") + exam + "=" + cases[i].stage;
  }
  const auto r = a.renderNow({"DIVITOR_RENDER_FAULT=stage:" + faults});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::set<std::string> full = manifestNames(a, "FULL");
  ASSERT_GT(full.size(), 50u);
  EXPECT_TRUE(protocol::readExamManifest(a.examDir("FULL")).missing.empty());
  EXPECT_EQ(a.index()->findExam("FULL")->attention, "");
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string exam = "F" + std::to_string(i);
    SCOPED_TRACE(exam + " fails at " + cases[i].stage);
    std::set<std::string> expected;
    for (const std::string& name : full)
      if (!startsWithAny(name, cases[i].lost)) expected.insert(name);
    EXPECT_EQ(manifestNames(a, exam), expected);
    const auto manifest = protocol::readExamManifest(a.examDir(exam));
    ASSERT_FALSE(manifest.missing.empty());
    for (const auto& m : manifest.missing) {
      EXPECT_EQ(m.stage, cases[i].stage) << m.output;
      EXPECT_NE(m.reason.find("injected failure of stage " + cases[i].stage), std::string::npos) << m.reason;
    }
    const auto job = jobOf(a, exam);
    ASSERT_TRUE(job);
    EXPECT_EQ(job->state, JobState::Finished);
    EXPECT_EQ(job->attempts, 1) << "a failure on the input is not retried";
    EXPECT_NE(job->attention.find(cases[i].stage + " failed"), std::string::npos) << job->attention;
    const auto record = a.index()->findExam(exam);
    EXPECT_EQ(record->state, archive::ExamState::Finished);
    EXPECT_EQ(record->attention, job->attention);
  }
  EXPECT_NE(r.err.find("summary: finished " + std::to_string(cases.size() + 1) + ", failed 0, with attention " +
                       std::to_string(cases.size())),
            std::string::npos)
      << r.err;
  const auto marks = std::find_if(cases.begin(), cases.end(), [](const Case& c) { return c.stage == "maxillary/marks"; });
  ASSERT_NE(marks, cases.end());
  EXPECT_NE(r.err.find("summary: attention exam=F" + std::to_string(marks - cases.begin()) + " missing occluded-model"),
            std::string::npos)
      << r.err;
}

TEST(RenderdStages, ATransientStageFailureIsRetriedAndNothingIsPublished) {
  RenderdArchive a({.retries = 1});
  a.drop(a.phantomBatch("T1"));
  const auto r = a.renderNow({"DIVITOR_RENDER_FAULT=stage-transient:T1=maxillary/surface"});
  EXPECT_EQ(r.exitCode, 1) << r.err;
  const auto job = jobOf(a, "T1");
  ASSERT_TRUE(job);
  EXPECT_EQ(job->state, JobState::Failed);
  EXPECT_EQ(job->attempts, 2) << "one attempt and one retry";
  EXPECT_NE(job->lastError.find("injected transient failure of stage maxillary/surface"), std::string::npos)
      << job->lastError;
  EXPECT_FALSE(fs::exists(a.examDir("T1")));
}

// The reference marks cannot be found (detection off, none placed by hand): the exam is
// published with everything but the occluded model, and the manifest, the query and
// --list say why.
TEST(RenderdStages, MarksNotFoundPublishesEverythingButTheOccludedModelAndSaysWhy) {
  RenderdArchive a({.query = true});
  auto b = a.phantomBatch("M1");
  b.referenceMarks.detect = false;
  a.drop(b);
  const auto r = a.renderNow();
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::set<std::string> got = manifestNames(a, "M1");
  for (const char* present : {"maxillary.stl", "mandible.ply", "cuts/maxillary-midsagittal.stl", "snapshots/mandible-left.png",
                              "volume/maxillary.nrrd", "previews/mandible.png", "teeth/maxillary/tooth-11.stl",
                              "teeth/teeth.xml", "measurements.xml", "measurements.csv", "render.xml", "cuts/cuts.xml"})
    EXPECT_TRUE(got.count(present)) << "missing " << present;
  for (const std::string& name : got)
    EXPECT_TRUE(name.find("occluded") == std::string::npos && name != "occlusion.xml")
        << "an occlusion output without marks: " << name;
  const auto manifest = protocol::readExamManifest(a.examDir("M1"));
  ASSERT_EQ(manifest.missing.size(), 1u);
  EXPECT_EQ(manifest.missing[0].output, "occluded-model");
  EXPECT_EQ(manifest.missing[0].stage, "maxillary/marks");
  EXPECT_NE(manifest.missing[0].reason.find("reference mark missing"), std::string::npos) << manifest.missing[0].reason;
  EXPECT_NE(manifest.missing[0].reason.find("maxillary"), std::string::npos) << manifest.missing[0].reason;
  // Measurements are still made, about the teeth's own fitted axis.
  EXPECT_EQ(manifest.measurements, render::readManifestMeasurements(a.examDir("M1") / "measurements.xml"));
  EXPECT_FALSE(manifest.measurements.empty());

  const std::string key = a.addClinicKey("North");
  const auto query = a.startQuery();
  const std::string body = query->post(key, protocol::requestXml(protocol::ExamManifestRequest{"M1"}));
  const auto response = protocol::parseResponse(body, "exam-manifest response");
  ASSERT_TRUE(std::holds_alternative<protocol::ManifestResponse>(response)) << body;
  const auto& answer = std::get<protocol::ManifestResponse>(response);
  EXPECT_EQ(answer.missing, manifest.missing);
  EXPECT_EQ(answer.exam.state, archive::ExamState::Finished);
  EXPECT_NE(answer.exam.attention.find("missing occluded-model (maxillary/marks failed:"), std::string::npos)
      << answer.exam.attention;
  EXPECT_NE(body.find("attention=\""), std::string::npos) << body;
  const auto list = run(a.daemonArgv({"--list"}));
  EXPECT_NE(list.out.find("attention: missing occluded-model"), std::string::npos) << list.out;
  EXPECT_NE(r.err.find("summary: attention exam=M1 missing occluded-model"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("stage=maxillary/marks failed"), std::string::npos) << r.err;
}

// One series of the exam cannot be read (its folder is gone): the other arch is rendered
// and published with its teeth and measurements, the exam says what is missing and why.
// When no series can be read there is nothing to publish and the job fails at once.
TEST(RenderdStages, AnArchWhoseSeriesCannotBeReadIsMissingAndTheOtherArchIsRendered) {
  RenderdArchive a;
  auto b = a.phantomBatch("V1");
  const fs::path gone = a.root() / "no-such-series";
  b.series[0].directory = gone.string();
  ASSERT_EQ(b.series[0].role, batch::Arch::Maxillary);
  a.drop(b);
  auto none = a.phantomBatch("V2");
  for (auto& s : none.series) s.directory = gone.string();
  a.drop(none);
  const auto r = a.renderNow();
  EXPECT_EQ(r.exitCode, 1) << "V2 failed for good: " << r.err;

  const std::set<std::string> got = manifestNames(a, "V1");
  for (const char* present : {"mandible.stl", "mandible.ply", "cuts/mandible-midsagittal.stl", "snapshots/mandible-left.png",
                              "volume/mandible.nrrd", "previews/mandible.png", "teeth/mandible/tooth-31.stl",
                              "teeth/teeth.xml", "measurements.xml", "render.xml"})
    EXPECT_TRUE(got.count(present)) << "missing " << present;
  for (const std::string& name : got)
    EXPECT_TRUE(name.find("maxillary") == std::string::npos && name.find("occluded") == std::string::npos &&
                name != "occlusion.xml")
        << "an output of the unreadable maxillary series: " << name;
  const auto manifest = protocol::readExamManifest(a.examDir("V1"));
  std::set<std::string> missing;
  for (const auto& m : manifest.missing) {
    missing.insert(m.output + "/" + m.arch);
    EXPECT_EQ(m.stage, "maxillary/volume") << m.output;
    EXPECT_NE(m.reason.find(gone.string()), std::string::npos) << "names the folder: " << m.reason;
  }
  for (const char* output : {"arch-stl/maxillary", "arch-ply/maxillary", "tooth-meshes/maxillary", "cuts/maxillary",
                             "snapshots/maxillary", "volume/maxillary", "previews/maxillary", "occluded-model/"})
    EXPECT_TRUE(missing.count(output)) << output;
  const auto job = jobOf(a, "V1");
  ASSERT_TRUE(job);
  EXPECT_EQ(job->state, JobState::Finished);
  EXPECT_NE(job->attention.find("maxillary/volume failed"), std::string::npos) << job->attention;

  const auto failed = jobOf(a, "V2");
  ASSERT_TRUE(failed);
  EXPECT_EQ(failed->state, JobState::Failed);
  EXPECT_EQ(failed->attempts, 1) << "bad input is not retried";
  EXPECT_NE(failed->lastError.find(gone.string()), std::string::npos) << failed->lastError;
  EXPECT_FALSE(fs::exists(a.examDir("V2")));
}

// No tooth grid can be proposed for an arch (an edentulous cast): the arch is delivered
// without teeth, the exam lists the tooth meshes as missing with the proposal's reason,
// and the other arch's teeth and measurements are there.
TEST(RenderdStages, AnArchWithoutAProposedGridIsListedAsMissingItsTeeth) {
  RenderdArchive a;
  const fs::path edentulous = a.root() / "edentulous";
  std::string all;
  for (int q = 1; q <= 2; ++q)
    for (int t = 1; t <= 7; ++t) all += (all.empty() ? "" : ",") + std::to_string(q * 10 + t);
  const auto made = run({binaryPath("divitor").string(), "phantom", "--jaw", "maxillary", "--missing", all, "--out",
                         edentulous.string(), "--threads", "2"});
  ASSERT_EQ(made.exitCode, 0) << made.err;
  auto b = a.phantomBatch("T1");
  fs::path series;
  for (const auto& e : fs::recursive_directory_iterator(edentulous))
    if (e.path().extension() == ".dcm") series = e.path().parent_path();
  ASSERT_FALSE(series.empty());
  b.series[0].directory = series.string();
  const auto files = dicom::collectFiles({series});
  const auto header = dicom::InstanceFile::open(files.at(0)).header();
  b.series[0].seriesUid = header.series.instanceUid;
  b.series[0].studyUid = header.study.instanceUid;
  b.series[0].instances = static_cast<int>(files.size());
  b.outputs.erase(std::remove(b.outputs.begin(), b.outputs.end(), batch::Output::OccludedModel), b.outputs.end());
  a.drop(b);
  const auto r = a.renderNow();
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::set<std::string> got = manifestNames(a, "T1");
  for (const char* present : {"maxillary.stl", "teeth/mandible/tooth-31.stl", "teeth/teeth.xml", "measurements.xml"})
    EXPECT_TRUE(got.count(present)) << "missing " << present;
  for (const std::string& name : got) EXPECT_EQ(name.find("teeth/maxillary"), std::string::npos) << name;
  const auto manifest = protocol::readExamManifest(a.examDir("T1"));
  ASSERT_EQ(manifest.missing.size(), 1u);
  EXPECT_EQ(manifest.missing[0].output, "tooth-meshes");
  EXPECT_EQ(manifest.missing[0].arch, "maxillary");
  EXPECT_EQ(manifest.missing[0].stage, "maxillary/teeth");
  EXPECT_NE(manifest.missing[0].reason.find("automatic tooth grid of the maxillary arch"), std::string::npos)
      << manifest.missing[0].reason;
  pugi::xml_document teeth;
  ASSERT_TRUE(teeth.load_file((a.examDir("T1") / "teeth/teeth.xml").c_str()));
  const auto upper = teeth.child("teeth").find_child_by_attribute("arch", "role", "maxillary");
  EXPECT_STREQ(upper.attribute("status").value(), "failed");
  EXPECT_FALSE(std::string(upper.attribute("reason").value()).empty());
  const auto job = jobOf(a, "T1");
  ASSERT_TRUE(job);
  EXPECT_EQ(job->state, JobState::Finished);
  EXPECT_NE(job->attention.find("missing tooth-meshes (maxillary) (maxillary/teeth failed:"), std::string::npos)
      << job->attention;
}

}  // namespace divitor::testing

namespace divitor::testing {

// The marks were not found: the lab places them by hand and renders the exam again. The
// partial version stays served while the new one renders, also when the daemon is killed
// mid-way (the job is re-queued); the new version has the occluded model; both versions
// are in the index with when and why.
TEST(RenderdRerender, CorrectedMarksGiveANewVersionWhileTheOldOneStaysServedThroughKillNine) {
  RenderdArchive a;
  a.drop(a.phantomBatch("REF"));
  auto b = a.phantomBatch("R1");
  b.referenceMarks.detect = false;
  a.drop(b);
  ASSERT_EQ(a.renderNow().exitCode, 0);
  const auto v1 = protocol::readExamManifest(a.examDir("R1"));
  ASSERT_EQ(v1.missing.size(), 1u);
  ASSERT_FALSE(fs::exists(a.examDir("R1") / "occluded.stl"));

  // By hand, where the needles are (here: where detection found them on the same casts).
  pugi::xml_document occlusion;
  ASSERT_TRUE(occlusion.load_file((a.examDir("REF") / "occlusion.xml").c_str()));
  for (auto mark : occlusion.child("occlusion").children("mark")) {
    batch::ReferenceMark m;
    m.role = std::string(mark.attribute("role").value()) == "maxillary" ? batch::Arch::Maxillary : batch::Arch::Mandible;
    m.slice = mark.attribute("slice").as_int();
    m.column = mark.attribute("column").as_double();
    m.row = mark.attribute("row").as_double();
    b.referenceMarks.manual.push_back(m);
  }
  ASSERT_EQ(b.referenceMarks.manual.size(), 2u);
  const fs::path corrected = a.root() / "R1.corrected.render.xml";
  writeFile(corrected, batch::renderBatchToXml(b));
  const auto queued = run({binaryPath("divitor").string(), "rerender", "R1", "--batch", corrected.string(), "--reason",
                           "marks placed by hand", "--config", a.config().string()});
  ASSERT_EQ(queued.exitCode, 0) << queued.err;

  {
    Process daemon(a.daemonArgv(), {"DIVITOR_RENDER_FAULT=delay:60"}, a.root() / "rerender.log");
    ASSERT_TRUE(eventually([&] { return hasStagingFolder(a); }, std::chrono::seconds(120)))
        << readFile(a.root() / "rerender.log");
    EXPECT_EQ(protocol::readExamManifest(a.examDir("R1")), v1) << "the old version is served while the new one renders";
    daemon.kill(SIGKILL);
    daemon.stop();
  }
  EXPECT_EQ(protocol::readExamManifest(a.examDir("R1")), v1) << "kill -9 leaves the old version served";
  verifyManifest(a.examDir("R1"));
  const auto r = a.renderNow();
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("re-queued 1 job"), std::string::npos) << r.err;
  const auto v2 = protocol::readExamManifest(a.examDir("R1"));
  EXPECT_TRUE(v2.missing.empty());
  const auto names = verifyManifest(a.examDir("R1"));
  EXPECT_NE(std::find(names.begin(), names.end(), "occluded.stl"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "occlusion.xml"), names.end());
  pugi::xml_document marks;
  ASSERT_TRUE(marks.load_file((a.examDir("R1") / "occlusion.xml").c_str()));
  EXPECT_STREQ(marks.child("occlusion").child("mark").attribute("source").value(), "manual");
  EXPECT_EQ(a.index()->findExam("R1")->attention, "");
  EXPECT_FALSE(hasStagingFolder(a));
  // Only the marks changed: both surfaces are reused, and they give the very files a fresh
  // computation gives (REF computed them from the same series and settings).
  // So are both arches' teeth (the grid did not change either).
  for (const std::string arch : {"maxillary", "mandible"}) {
    const size_t at = r.err.find("exam=R1 arch=" + arch + " ");
    ASSERT_NE(at, std::string::npos) << r.err;
    const std::string line = r.err.substr(at, r.err.find('\n', at) - at);
    EXPECT_NE(line.find("surface=reused"), std::string::npos) << line;
    EXPECT_NE(r.err.find("exam=R1 arch=" + arch + " teeth=reused"), std::string::npos) << r.err;
    std::vector<std::string> files{arch + ".stl", arch + ".ply", "cuts/" + arch + "-midsagittal.stl",
                                   "volume/" + arch + ".nrrd", "teeth/" + arch + "-teeth.ply"};
    for (const auto& tooth : fs::directory_iterator(a.examDir("REF") / "teeth" / arch))
      files.push_back("teeth/" + arch + "/" + tooth.path().filename().string());
    ASSERT_GE(files.size(), 5u + 10u) << arch;
    for (const std::string& file : files)
      EXPECT_EQ(readFile(a.examDir("R1") / file), readFile(a.examDir("REF") / file)) << file;
  }
  EXPECT_EQ(readFile(a.examDir("R1") / "measurements.csv"), readFile(a.examDir("REF") / "measurements.csv"));

  const auto versions = a.index()->listExamVersions("R1");
  ASSERT_EQ(versions.size(), 2u);
  EXPECT_EQ(versions[0].reason, "");
  EXPECT_NE(versions[0].attention.find("missing occluded-model"), std::string::npos);
  EXPECT_EQ(versions[1].reason, "marks placed by hand");
  EXPECT_EQ(versions[1].attention, "");
  EXPECT_LE(versions[0].publishedAt, versions[1].publishedAt);
  const auto listed = run({binaryPath("divitor").string(), "rerender", "R1", "--versions", "--config", a.config().string()});
  EXPECT_NE(listed.out.find("version 2"), std::string::npos) << listed.out;
  EXPECT_NE(listed.out.find("marks placed by hand"), std::string::npos) << listed.out;
  // A batch of another exam is refused.
  const auto wrong = run({binaryPath("divitor").string(), "rerender", "REF", "--batch", corrected.string(), "--config",
                          a.config().string()});
  EXPECT_EQ(wrong.exitCode, 1) << wrong.err;

  // The lab corrects the mandible's grid (the proposal's, as the night wrote it): one tooth
  // less. Only the mandible's teeth are made again; the surfaces and the maxillary's teeth
  // are reused.
  batch::RenderBatch regrid = batch::readRenderBatchFile(a.examDir("R1") / "teeth/tooth-grid.render.xml");
  int dropped = 0;
  for (batch::KeyImage& key : regrid.toothGrid)
    if (key.role == batch::Arch::Mandible && !key.cells.empty()) {
      dropped = key.cells.back().fdi;
      key.cells.pop_back();
    }
  ASSERT_NE(dropped, 0);
  ASSERT_TRUE(fs::exists(a.examDir("R1") / ("teeth/mandible/tooth-" + std::to_string(dropped) + ".stl")));
  writeFile(corrected, batch::renderBatchToXml(regrid));
  ASSERT_EQ(run({binaryPath("divitor").string(), "rerender", "R1", "--batch", corrected.string(), "--reason",
                 "grid corrected", "--config", a.config().string()})
                .exitCode,
            0);
  const auto regridded = a.renderNow();
  ASSERT_EQ(regridded.exitCode, 0) << regridded.err;
  EXPECT_NE(regridded.err.find("exam=R1 arch=maxillary teeth=reused"), std::string::npos) << regridded.err;
  EXPECT_EQ(regridded.err.find("exam=R1 arch=mandible teeth=reused"), std::string::npos) << regridded.err;
  for (const std::string arch : {"maxillary", "mandible"}) {
    const size_t at = regridded.err.find("exam=R1 arch=" + arch + " triangles=");
    ASSERT_NE(at, std::string::npos) << regridded.err;
    EXPECT_NE(regridded.err.substr(at, regridded.err.find('\n', at) - at).find("surface=reused"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(a.examDir("R1") / ("teeth/mandible/tooth-" + std::to_string(dropped) + ".stl")));
  EXPECT_EQ(readFile(a.examDir("R1") / "teeth/maxillary-teeth.ply"), readFile(a.examDir("REF") / "teeth/maxillary-teeth.ply"));
  EXPECT_NE(readFile(a.examDir("R1") / "teeth/mandible-teeth.ply"), readFile(a.examDir("REF") / "teeth/mandible-teeth.ply"));
  b = regrid;

  // Another threshold changes the surfaces: they are computed again.
  b.segmentation.thresholdHu = 600;
  writeFile(corrected, batch::renderBatchToXml(b));
  ASSERT_EQ(run({binaryPath("divitor").string(), "rerender", "R1", "--batch", corrected.string(), "--config",
                 a.config().string()})
                .exitCode,
            0);
  const auto again = a.renderNow();
  ASSERT_EQ(again.exitCode, 0) << again.err;
  for (const std::string arch : {"maxillary", "mandible"})
    EXPECT_NE(again.err.find("exam=R1 arch=" + arch + " "), std::string::npos) << again.err;
  EXPECT_EQ(again.err.find("surface=reused"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("surface=computed"), std::string::npos) << again.err;
  EXPECT_EQ(again.err.find("teeth=reused"), std::string::npos) << again.err;
}

}  // namespace divitor::testing
