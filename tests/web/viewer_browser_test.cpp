// The viewer in Debian's headless Chromium (web/tests/viewer.test.mjs, playwright-core)
// against the real divitor-scp serving a phantom exam rendered by divitor-renderd, with
// keys of the exam's clinic, another clinic and the lab; its virtual cuts are checked
// against cuts.xml and `divitor cut`. With DIVITOR_UPDATE_SCREENSHOT=1 its screenshots become
// the README's, docs/images/viewer.png, and docs/viewer.md's, docs/images/viewer-cut.png.
#include <gtest/gtest.h>

#include <cstdlib>

#include "tests/renderd/renderd_fixture.h"

namespace divitor::testing {
namespace {

namespace fs = std::filesystem;

// Chromium and node are installed by scripts/setup: missing, the test fails under CI=true.
bool browserPresent() {
  const bool present = fs::exists("/usr/bin/chromium") && fs::exists("/usr/bin/node");
  if (!present && inCi()) ADD_FAILURE() << "chromium or node missing: run scripts/setup";
  return present;
}

TEST(Viewer, HeadlessChromiumSignsInSearchesViewsMeasuresAndDownloadsAPhantomExam) {
  if (!browserPresent()) GTEST_SKIP() << "chromium or node missing: run scripts/setup";
  const fs::path site = binaryDir() / "web" / "site";
  ASSERT_TRUE(fs::exists(site / "index.html")) << "build the web target";
  RenderdArchive a({.query = true, .queryAttributes = "web=\"" + site.string() + "\""});
  a.drop(a.phantomBatch("E700"));
  const RunResult rendered = a.renderNow();
  ASSERT_EQ(rendered.exitCode, 0) << rendered.err;
  const std::string keyA = a.addClinicKey("North"), keyB = a.addClinicKey("South");
  const RunResult lab = run({binaryPath("divitor").string(), "clinic", "add", "Lab", "--lab", "--config", a.config().string()});
  ASSERT_EQ(lab.exitCode, 0) << lab.err;
  std::string keyLab = lab.out;
  while (!keyLab.empty() && (keyLab.back() == '\n' || keyLab.back() == '\r')) keyLab.pop_back();
  const auto query = a.startQuery();
  TempDir work("divitor-viewer");
  // The picture goes to the test's folder; DIVITOR_UPDATE_SCREENSHOT=1 also makes it the
  // README's (docs/images/viewer.png), so a plain run leaves the tree as it was.
  const fs::path screenshot = work.path() / "viewer.png", cutScreenshot = work.path() / "viewer-cut.png";
  const RunResult r = run({"/usr/bin/node", (sourceDir() / "web" / "tests" / "viewer.test.mjs").string()},
                          std::chrono::seconds(400),
                          {"DIVITOR_URL=" + a.queryUrl(), "DIVITOR_EXAM=E700", "DIVITOR_KEY_A=" + keyA,
                           "DIVITOR_KEY_B=" + keyB, "DIVITOR_KEY_LAB=" + keyLab, "DIVITOR_WORK=" + work.path().string(),
                           "DIVITOR_SCREENSHOT=" + screenshot.string(), "DIVITOR_SCREENSHOT_CUT=" + cutScreenshot.string(),
                           "DIVITOR_CLI=" + binaryPath("divitor").string()});
  EXPECT_EQ(r.exitCode, 0) << r.out << r.err << "\nscp log:\n" << readFile(a.root() / "scp.log");
  EXPECT_GT(fs::exists(screenshot) ? fs::file_size(screenshot) : 0u, 10000u) << "the view's screenshot";
  EXPECT_GT(fs::exists(cutScreenshot) ? fs::file_size(cutScreenshot) : 0u, 10000u) << "the virtual cut's screenshot";
  if (const char* update = std::getenv("DIVITOR_UPDATE_SCREENSHOT"); update && std::string(update) == "1") {
    fs::copy_file(screenshot, sourceDir() / "docs" / "images" / "viewer.png", fs::copy_options::overwrite_existing);
    fs::copy_file(cutScreenshot, sourceDir() / "docs" / "images" / "viewer-cut.png", fs::copy_options::overwrite_existing);
  }
  std::cout << r.out;
}

}  // namespace
}  // namespace divitor::testing
