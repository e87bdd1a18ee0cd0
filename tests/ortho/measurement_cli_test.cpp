// `divitor measure` end to end on oracle phantom teeth written as tooth-<FDI>.stl folders,
// and its refusals of hostile input (exit 1 naming the folder or file, 2 for usage).
#include <gtest/gtest.h>

#include <filesystem>
#include <pugixml.hpp>
#include <sstream>

#include "core/mesh/ply.h"
#include "core/mesh/stl.h"
#include "tests/ortho/measurement_fixture.h"
#include "tests/testing/testing.h"

namespace divitor::ortho {
namespace {

namespace fs = std::filesystem;
using phantom::ExamMode;
using phantom::Jaw;
using testing::binaryPath;
using testing::OracleArch;
using testing::run;
using testing::TempDir;

void writeTeeth(const std::vector<ToothMesh>& teeth, const fs::path& dir) {
  fs::create_directories(dir);
  for (const ToothMesh& t : teeth) writeStl(t.mesh, dir / ("tooth-" + std::to_string(t.fdi) + ".stl"));
}

// One pair of oracle arches written once for the whole file.
class MeasureCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const phantom::ExamLayout layout = testing::phantomLayout(ExamMode::Pair, Jaw::Maxillary, 2, 1);
    upper_ = new OracleArch(testing::oracleArch(layout, Jaw::Maxillary, 0.3));
    lower_ = new OracleArch(testing::oracleArch(layout, Jaw::Mandible, 0.3));
    dir_ = new TempDir("divitor-measure");
    writeTeeth(upper_->teeth, dir_->path() / "upper");
    writeTeeth(lower_->teeth, dir_->path() / "lower");
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete upper_;
    delete lower_;
  }
  static fs::path upperDir() { return dir_->path() / "upper"; }
  static fs::path lowerDir() { return dir_->path() / "lower"; }
  // A copy of a folder to spoil.
  static fs::path copyOf(const fs::path& from, const TempDir& into) {
    const fs::path to = into / from.filename().string();
    fs::copy(from, to, fs::copy_options::recursive);
    return to;
  }
  static testing::RunResult measure(std::vector<std::string> args) {
    args.insert(args.begin(), {binaryPath("divitor").string(), "measure"});
    return run(args);
  }
  static void expectRefused(const testing::RunResult& r, int code, const std::string& what) {
    EXPECT_EQ(r.exitCode, code) << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  }

  static OracleArch* upper_;
  static OracleArch* lower_;
  static TempDir* dir_;
};

OracleArch* MeasureCli::upper_ = nullptr;
OracleArch* MeasureCli::lower_ = nullptr;
TempDir* MeasureCli::dir_ = nullptr;

TEST_F(MeasureCli, BothArchesWriteXmlAndCsvWithEveryValue) {
  TempDir out("divitor-measure-out");
  // The phantom's truth is parallel to its base: measured in the gum-line frame, the cusp plane reported.
  const auto r = measure({upperDir().string(), "--mandible", lowerDir().string(), "--frame", "gum-line", "-o", out.path().string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("bolton-overall"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("alternative axis"), std::string::npos) << r.out;

  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file((out / "measurements.xml").c_str()));
  const pugi::xml_node root = doc.child("measurements");
  EXPECT_STREQ(root.attribute("format").value(), "divitor-measurements");
  int arches = 0;
  for (const pugi::xml_node arch : root.children("arch")) {
    ++arches;
    const OracleArch& truth = std::string(arch.attribute("name").value()) == "maxillary" ? *upper_ : *lower_;
    size_t count = 0;
    for (const pugi::xml_node m : arch.children("measurement")) {
      ++count;
      ASSERT_TRUE(m.attribute("value")) << m.attribute("name").value() << ": " << m.attribute("absent").value();
      EXPECT_STREQ(m.attribute("unit").value(), "mm");
      EXPECT_GE(std::distance(m.children("landmark").begin(), m.children("landmark").end()), 2);
      if (std::string(m.attribute("name").value()) == "mesiodistal-width") {
        const int fdi = m.attribute("tooth").as_int();
        EXPECT_NEAR(m.attribute("value").as_double(), truth.tooth(fdi).spec.mesiodistal, 0.3) << fdi;
        const pugi::xml_node mesial = m.child("landmark");
        EXPECT_STREQ(mesial.attribute("name").value(), "mesial-contact");
        EXPECT_EQ(mesial.attribute("tooth").as_int(), fdi);
        const Vec3 p{mesial.attribute("x").as_double(), mesial.attribute("y").as_double(), mesial.attribute("z").as_double()};
        const Vec3 n = truth.crownDirection();
        const Vec3 d = p - truth.patient(truth.tooth(fdi).mesialContact);
        EXPECT_LT(norm(d - n * dot(d, n)), 0.3) << fdi;
      }
    }
    EXPECT_EQ(count, 14u * 3 + 3);
    EXPECT_STREQ(arch.child("occlusal-axis").attribute("source").value(), "fitted to the cervical cuts");
    EXPECT_STREQ(arch.child("alternative-axis").attribute("source").value(), "fitted to the cusp tips");
    EXPECT_GT(arch.child("alternative-axis").attribute("lean-deg").as_double(), 2);  // the phantom's tips fall towards the molars
  }
  EXPECT_EQ(arches, 2);
  int bolton = 0;
  for (const pugi::xml_node m : root.child("exam").children("measurement")) {
    ++bolton;
    EXPECT_STREQ(m.attribute("unit").value(), "%");
    EXPECT_TRUE(m.attribute("value"));
  }
  EXPECT_EQ(bolton, 2);

  std::istringstream csv(testing::readFile(out / "measurements.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "arch,tooth,measurement,value,unit,absent_reason,landmarks\r");
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 2 * (14 * 3 + 3) + 2);
}

TEST_F(MeasureCli, OneFolderTakesItsJawFromTheNumbersAndLeavesBoltonAbsent) {
  TempDir out("divitor-measure-out");
  const auto r = measure({lowerDir().string(), "-o", out.path().string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file((out / "measurements.xml").c_str()));
  const pugi::xml_node root = doc.child("measurements");
  EXPECT_STREQ(root.child("arch").attribute("name").value(), "mandible");
  EXPECT_FALSE(root.child("arch").next_sibling("arch"));
  for (const pugi::xml_node m : root.child("exam").children("measurement")) {
    EXPECT_FALSE(m.attribute("value")) << "a Bolton value from one arch";
    EXPECT_STREQ(m.attribute("absent").value(), "needs both arches: the maxillary was not measured");
  }
  EXPECT_NE(testing::readFile(out / "measurements.csv").find(",bolton-overall,,%,needs both arches"), std::string::npos);
}

TEST_F(MeasureCli, MissingCanineIsReportedAbsentInTheFiles) {
  TempDir work("divitor-measure-work"), out("divitor-measure-out");
  const fs::path dir = copyOf(upperDir(), work);
  fs::remove(dir / "tooth-13.stl");
  const auto r = measure({"--maxillary", dir.string(), "-o", out.path().string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("absent: tooth 13 missing"), std::string::npos) << r.out;
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file((out / "measurements.xml").c_str()));
  const pugi::xml_node icw = doc.select_node("//measurement[@name='inter-canine-width']").node();
  ASSERT_TRUE(icw);
  EXPECT_FALSE(icw.attribute("value"));
  EXPECT_STREQ(icw.attribute("absent").value(), "tooth 13 missing");
}

TEST_F(MeasureCli, HostileInputIsRefusedWithTheFileNamed) {
  TempDir work("divitor-measure-work"), out("divitor-measure-out");
  const std::string o = out.path().string();
  expectRefused(measure({(work / "nowhere").string(), "-o", o}), 1, "nowhere: no such folder");

  const fs::path empty = work / "empty";
  fs::create_directories(empty);
  testing::writeFile(empty / "notes.txt", "not a tooth");
  expectRefused(measure({empty.string(), "-o", o}), 1, "no tooth-<FDI>.stl files");

  const fs::path garbage = copyOf(upperDir(), work);
  testing::writeFile(garbage / "tooth-11.stl", "solid broken\n facet normal 0 0 1\n  outer loop\n   vertex 1 2\n");
  expectRefused(measure({garbage.string(), "-o", o}), 1, "tooth-11.stl");

  const fs::path truncated = work / "truncated";
  fs::create_directories(truncated);
  const std::string bytes = stlBytes(upper_->teeth.front().mesh);
  testing::writeFile(truncated / "tooth-11.stl", bytes.substr(0, bytes.size() / 2 + 7));
  expectRefused(measure({truncated.string(), "-o", o}), 1, "tooth-11.stl");

  const fs::path wrongJaw = work / "wrong-jaw";
  fs::copy(upperDir(), wrongJaw, fs::copy_options::recursive);
  fs::copy_file(lowerDir() / "tooth-31.stl", wrongJaw / "tooth-31.stl");
  expectRefused(measure({"--maxillary", wrongJaw.string(), "-o", o}), 1,
                "tooth-31.stl: tooth 31 is a mandibular tooth, but the folder is the maxillary's");
  expectRefused(measure({wrongJaw.string(), "-o", o}), 1, "holds maxillary and mandibular teeth");

  const fs::path twice = work / "twice";
  fs::copy(upperDir(), twice, fs::copy_options::recursive);
  writePly(upper_->teeth.front().mesh, twice / "tooth-11.ply");
  expectRefused(measure({twice.string(), "-o", o}), 1, "tooth 11 twice");

  const fs::path badNumber = work / "bad-number";
  fs::copy(upperDir(), badNumber, fs::copy_options::recursive);
  fs::copy_file(upperDir() / "tooth-11.stl", badNumber / "tooth-19.stl");
  expectRefused(measure({badNumber.string(), "-o", o}), 1, "tooth-19.stl: file name is not tooth-<FDI>.stl");

  const fs::path whole = work / "whole-arch";
  fs::create_directories(whole);
  Mesh all;
  for (const ToothMesh& t : upper_->teeth) {
    const auto base = static_cast<uint32_t>(all.vertices.size());
    all.vertices.insert(all.vertices.end(), t.mesh.vertices.begin(), t.mesh.vertices.end());
    for (Triangle tr : t.mesh.triangles) all.triangles.push_back({tr[0] + base, tr[1] + base, tr[2] + base});
  }
  writeStl(all, whole / "tooth-11.stl");
  expectRefused(measure({whole.string(), "-o", o}), 1, "not one tooth crown");

  expectRefused(measure({upperDir().string()}), 2, "-o OUT_DIR is required");
  expectRefused(measure({upperDir().string(), "--axis", "0,0", "-o", o}), 2, "option --axis");
  expectRefused(measure({upperDir().string(), "--axis", "0,0,0", "-o", o}), 2, "option --axis");
  expectRefused(measure({"-o", o}), 2, "no teeth folder given");
  expectRefused(measure({upperDir().string(), "--frame", "base", "-o", o}), 2, "option --frame: 'base' is not cusps or gum-line");
  expectRefused(measure({upperDir().string(), "--mandible", upperDir().string(), "-o", o}), 1,
                "is a maxillary tooth, but the folder is the mandible's");
  const fs::path blocker = work / "file";
  testing::writeFile(blocker, "x");
  expectRefused(measure({upperDir().string(), "-o", (blocker / "out").string()}), 1, "cannot create the output folder");
}

TEST_F(MeasureCli, GivenAxisIsUsed) {
  TempDir out("divitor-measure-out");
  const Vec3 n = upper_->crownDirection();
  const std::string axis = std::to_string(n.x) + "," + std::to_string(n.y) + "," + std::to_string(n.z);
  const auto r = measure({"--maxillary", upperDir().string(), "--axis", axis, "-o", out.path().string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find(") given"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("alternative axis"), std::string::npos) << r.out;
}

TEST_F(MeasureCli, DefaultFrameIsTheCuspPlane) {
  TempDir out("divitor-measure-out");
  const auto r = measure({"--maxillary", upperDir().string(), "-o", out.path().string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find(") fitted to the cusp tips"), std::string::npos) << r.out;
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file((out / "measurements.xml").c_str()));
  const pugi::xml_node arch = doc.child("measurements").child("arch");
  EXPECT_STREQ(arch.child("occlusal-axis").attribute("source").value(), "fitted to the cusp tips");
  EXPECT_STREQ(arch.child("alternative-axis").attribute("source").value(), "fitted to the cervical cuts");
}

}  // namespace
}  // namespace divitor::ortho
