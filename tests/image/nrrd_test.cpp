// NRRD files: round trips in every encoding/layout, the header fields 3D Slicer and ITK
// need, teem's own reader (teem-unu) on our files, and hostile headers and data.
#include "core/image/nrrd.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/error/error.h"
#include "tests/testing/testing.h"

namespace divitor {
namespace {

// A small sheared (gantry-tilted) volume with noise, odd sizes so that axes cannot be confused.
Volume sampleVolume() {
  Volume v;
  v.size = {7, 5, 3};
  v.spacing = {0.4, 0.45, 1.25};
  v.origin = {-125.0, -123.5404569, 5.836};
  const double t = 18.5 * std::numbers::pi / 180;
  v.axes = {Vec3{1, 0, 0}, Vec3{0, std::cos(t), -std::sin(t)}, Vec3{0, 0, 1}};
  std::mt19937 rng(11);
  v.hu.resize(v.voxelCount());
  for (auto& x : v.hu) x = static_cast<int16_t>(static_cast<int>(rng() % 65536) - 32768);
  v.hu[0] = -32768, v.hu[1] = 32767, v.hu[2] = -1024;
  return v;
}

void expectSameVolume(const Volume& a, const Volume& b) {
  EXPECT_EQ(a.size, b.size);
  EXPECT_EQ(a.hu, b.hu);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(a.spacing[i], b.spacing[i], 1e-12);
    EXPECT_NEAR(a.origin[i], b.origin[i], 1e-12);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.axes[i][c], b.axes[i][c], 1e-12);
  }
}

NrrdWriteOptions detached(NrrdEncoding encoding) {
  NrrdWriteOptions o;
  o.encoding = encoding;
  o.detached = true;
  return o;
}

struct Layout {
  NrrdEncoding encoding;
  bool detached;
  const char* name;
};

TEST(Nrrd, RoundTripsEveryLayoutWithIdenticalVoxelsAndGeometry) {
  const Volume v = sampleVolume();
  for (const Layout& l : {Layout{NrrdEncoding::Gzip, false, "a.nrrd"}, Layout{NrrdEncoding::Raw, false, "b.nrrd"},
                          Layout{NrrdEncoding::Gzip, true, "c.nhdr"}, Layout{NrrdEncoding::Raw, true, "d.nhdr"}}) {
    testing::TempDir dir;
    NrrdWriteOptions options;
    options.encoding = l.encoding;
    options.detached = l.detached;
    options.keyValues = {{"divitor_series_uid", "1.2.3.4"}};
    writeNrrd(v, dir / l.name, options);
    const NrrdFile back = readNrrd(dir / l.name);
    SCOPED_TRACE(l.name);
    expectSameVolume(v, back.volume);
    EXPECT_EQ(back.keyValues.at("divitor_series_uid"), "1.2.3.4");
    size_t files = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
    EXPECT_EQ(files, l.detached ? 2u : 1u) << "no temporary file left behind";
  }
}

TEST(Nrrd, HeaderHasTheFieldsSlicerAndItkRead) {
  testing::TempDir dir;
  writeNrrd(sampleVolume(), dir / "v.nhdr", detached(NrrdEncoding::Gzip));
  const std::string h = testing::readFile(dir / "v.nhdr");
  EXPECT_EQ(h.rfind("NRRD0004\n", 0), 0u);
  for (const char* line : {"\ntype: short\n", "\ndimension: 3\n", "\nspace: left-posterior-superior\n", "\nsizes: 7 5 3\n",
                           "\nkinds: domain domain domain\n", "\nendian: little\n", "\nencoding: gzip\n",
                           "\nspace origin: (-125,-123.5404569,5.8360000000000003)\n", "\ndata file: v.raw.gz\n",
                           "\nspace directions: (0.40000000000000002,0,0) ("})
    EXPECT_NE(h.find(line), std::string::npos) << line << " not in\n" << h;
  EXPECT_TRUE(std::filesystem::exists(dir / "v.raw.gz"));
}

std::optional<std::string> teemUnu() {
  for (const char* dir : {"/usr/bin", "/usr/local/bin"})
    if (std::filesystem::exists(std::string(dir) + "/teem-unu")) return std::string(dir) + "/teem-unu";
  return std::nullopt;
}

// teem is the reference NRRD implementation (ITK's NrrdIO is cut from it): it must
// decode our gzip stream and geometry; its re-encoded file must match ours.
TEST(Nrrd, TeemReadsOurGzipFile) {
  const auto unu = teemUnu();
  ASSERT_TRUE(unu) << "teem-unu (Debian teem-apps, installed by scripts/setup) not found";
  testing::TempDir dir;
  Volume v = sampleVolume();
  v.size = {64, 48, 40};  // several gzip chunks
  v.hu.assign(v.voxelCount(), 0);
  for (size_t i = 0; i < v.hu.size(); ++i) v.hu[i] = static_cast<int16_t>((i * 7919) % 4000 - 1024);
  NrrdWriteOptions options;
  options.threads = 3;
  writeNrrd(v, dir / "ours.nrrd", options);
  const auto r = testing::run({*unu, "save", "-f", "nrrd", "-e", "raw", "-i", (dir / "ours.nrrd").string(), "-o",
                               (dir / "teem.nrrd").string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  expectSameVolume(v, readNrrd(dir / "teem.nrrd").volume);
  const auto head = testing::run({*unu, "head", (dir / "ours.nrrd").string()});
  EXPECT_EQ(head.exitCode, 0) << head.err;
}

TEST(Nrrd, RefusesToWriteAnEmptyVolume) {
  testing::TempDir dir;
  try {
    writeNrrd(Volume{}, dir / "x.nrrd");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Usage);
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "x.nrrd"));
}

TEST(Nrrd, WriteToAMissingDirectoryIsAnIoError) {
  try {
    writeNrrd(sampleVolume(), "/nonexistent-dir/x.nrrd");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
  }
}

const char* kGoodHeader =
    "NRRD0004\n"
    "type: short\n"
    "dimension: 3\n"
    "space: left-posterior-superior\n"
    "sizes: 2 2 2\n"
    "space directions: (1,0,0) (0,1,0) (0,0,1)\n"
    "kinds: domain domain domain\n"
    "endian: little\n"
    "encoding: raw\n"
    "space origin: (0,0,0)\n";

std::string withLine(const std::string& field, const std::string& replacement) {
  std::string h = kGoodHeader;
  const auto at = h.find("\n" + field) + 1;
  const auto end = h.find('\n', at);
  return h.substr(0, at) + replacement + h.substr(end);
}

struct Hostile {
  std::string name, header;
  std::string data;
  std::string where, fragment;  // where: ":LINE" after the file name
};

TEST(Nrrd, HostileHeadersNameTheFileAndLine) {
  const std::string eight(16, '\x01');
  const std::vector<Hostile> cases = {
      {"empty", "", "", ":1", "empty file"},
      {"not nrrd", "P5\n2 2\n255\n", "", ":1", "not a NRRD file"},
      {"NRRD9", "NRRD0009\n\n", "", ":1", "not a NRRD file"},
      {"no colon", withLine("type", "type short"), eight, ":2", "not a 'field: value' line"},
      {"unknown field", withLine("kinds", "frobnicate: yes"), eight, ":7", "unknown field 'frobnicate'"},
      {"twice", withLine("kinds", "type: short"), eight, ":7", "given twice"},
      {"float", withLine("type", "type: float"), eight, ":2", "only signed 16-bit"},
      {"2-D", withLine("dimension", "dimension: 2"), eight, ":3", "must be 3"},
      {"zero size", withLine("sizes", "sizes: 2 0 2"), eight, ":5", "not a size"},
      {"huge size", withLine("sizes", "sizes: 2 99999999999999999999 2"), eight, ":5", "not a size"},
      {"two sizes", withLine("sizes", "sizes: 2 2"), eight, ":5", "needs 3 values"},
      {"word size", withLine("sizes", "sizes: 2 two 2"), eight, ":5", "not a size"},
      {"space", withLine("space", "space: scanner-xyz"), eight, ":4", "not supported"},
      {"2 directions", withLine("space directions", "space directions: (1,0,0) (0,1,0)"), eight, ":6", "needs 3 vectors"},
      {"short vector", withLine("space directions", "space directions: (1,0) (0,1,0) (0,0,1)"), eight, ":6", "not a vector"},
      {"nan vector", withLine("space directions", "space directions: (nan,0,0) (0,1,0) (0,0,1)"), eight, ":6", "not a vector"},
      {"zero vector", withLine("space directions", "space directions: (0,0,0) (0,1,0) (0,0,1)"), eight, ":6", "zero length"},
      {"none vector", withLine("space directions", "space directions: none (0,1,0) (0,0,1)"), eight, ":6", "not a vector"},
      {"origin", withLine("space origin", "space origin: (0,0)"), eight, ":10", "not a vector"},
      {"kinds", withLine("kinds", "kinds: RGB-color domain domain"), eight, ":7", "spatial axes"},
      {"encoding", withLine("encoding", "encoding: bzip2"), eight, ":9", "not supported"},
      {"endian", withLine("endian", "endian: middle"), eight, ":8", "little or big"},
      {"byte skip", std::string(kGoodHeader) + "byte skip: -1\n", eight, ":11", "not supported"},
      {"missing type", withLine("type", "# no type"), eight, ":1", "'type' is missing"},
      {"nul", std::string("NRRD0004\ntype: sh\0rt\n", 21), "", ":2", "NUL byte"},
      {"long line", std::string("NRRD0004\ncontent: ") + std::string(70000, 'x'), "", ":2", "longer than 64 KiB"},
  };
  for (const auto& c : cases) {
    testing::TempDir dir;
    const auto path = dir / "h.nrrd";
    testing::writeFile(path, c.header + (c.header.empty() || c.data.empty() ? "" : "\n") + c.data);
    try {
      readNrrd(path);
      ADD_FAILURE() << c.name << ": accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput) << c.name;
      EXPECT_EQ(e.where(), path.string() + c.where) << c.name << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(c.fragment), std::string::npos) << c.name << ": " << e.what();
    }
  }
}

void expectDataError(const std::filesystem::path& path, const std::string& where, const std::string& fragment) {
  try {
    readNrrd(path);
    ADD_FAILURE() << "accepted; expected " << fragment;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_EQ(e.where(), where) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(Nrrd, RefusesDataShorterOrLongerThanDeclared) {
  testing::TempDir dir;
  const auto path = dir / "h.nrrd";
  testing::writeFile(path, std::string(kGoodHeader) + "\n" + std::string(16, '\x01'));
  EXPECT_EQ(readNrrd(path).volume.hu[7], 0x0101);
  testing::writeFile(path, std::string(kGoodHeader) + "\n" + std::string(15, '\x01'));
  expectDataError(path, path.string(), "data ends after 15 of 16 bytes");
  testing::writeFile(path, std::string(kGoodHeader) + "\n" + std::string(17, '\x01'));
  expectDataError(path, path.string(), "more data");
  // A header that declares far more voxels than its gzip data could ever hold is refused before allocating.
  testing::writeFile(path, withLine("sizes", "sizes: 1048576 1048576 8") + "\n");
  expectDataError(path, path.string(), "2^33");
  testing::writeFile(path, withLine("encoding", "encoding: gzip") + "\n" + "\x1f\x8b\x08 junk");
  expectDataError(path, path.string(), "corrupt");
  testing::writeFile(path, withLine("encoding", "encoding: gzip").replace(std::string(kGoodHeader).find("sizes: 2 2 2"), 12,
                                                                          "sizes: 1000 1000 100") + "\n" + "\x1f\x8b\x08");
  expectDataError(path, path.string(), "bytes of gzip can hold");
  testing::writeFile(path, withLine("sizes", "sizes: 1000 1000 100") + "\n");
  expectDataError(path, path.string(), "data ends after 0");
}

TEST(Nrrd, DetachedDataFileMissingOrShortIsNamed) {
  testing::TempDir dir;
  writeNrrd(sampleVolume(), dir / "v.nhdr", detached(NrrdEncoding::Raw));
  const std::string data = testing::readFile(dir / "v.raw");
  testing::writeFile(dir / "v.raw", data.substr(0, data.size() - 2));
  expectDataError(dir / "v.nhdr", (dir / "v.raw").string(), "data ends after");
  std::filesystem::remove(dir / "v.raw");
  try {
    readNrrd(dir / "v.nhdr");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
    EXPECT_EQ(e.where(), (dir / "v.raw").string());
  }
}

TEST(Nrrd, TruncatedGzipFilesAtManyOffsetsAreRefused) {
  testing::TempDir dir;
  writeNrrd(sampleVolume(), dir / "v.nrrd");
  const std::string whole = testing::readFile(dir / "v.nrrd");
  for (size_t cut = 0; cut < whole.size(); cut += 13) {
    testing::writeFile(dir / "t.nrrd", whole.substr(0, cut));
    EXPECT_THROW(readNrrd(dir / "t.nrrd"), Error) << "cut at " << cut;
  }
}

TEST(Nrrd, ReadsRasSpaceAsLps) {
  testing::TempDir dir;
  testing::writeFile(dir / "r.nrrd", withLine("space origin", "space origin: (10,20,30)")
                                         .replace(std::string(kGoodHeader).find("left-posterior-superior"), 23,
                                                  "right-anterior-superior") +
                                         "\n" + std::string(16, '\0'));
  const Volume v = readNrrd(dir / "r.nrrd").volume;
  EXPECT_EQ(v.origin, (Vec3{-10, -20, 30}));
  EXPECT_EQ(v.axes[0], (Vec3{-1, 0, 0}));
  EXPECT_EQ(v.axes[1], (Vec3{0, -1, 0}));
}

}  // namespace
}  // namespace divitor
