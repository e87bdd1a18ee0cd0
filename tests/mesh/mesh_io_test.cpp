#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/error/error.h"
#include "core/mesh/binary_io.h"
#include "core/mesh/mesh_file.h"
#include "core/mesh/obj.h"
#include "core/mesh/ply.h"
#include "core/mesh/primitives.h"
#include "core/mesh/stl.h"
#include "core/mesh/validation.h"
#include "tests/testing/testing.h"

namespace divitor {
namespace {

using testing::TempDir;
using testing::writeFile;

Mesh floatSphere() {
  Mesh m = makeUvSphere({10.5, -3.25, 7}, 12.3, 16, 32);
  for (Vec3& v : m.vertices)
    for (int k = 0; k < 3; ++k) v[k] = meshio::roundToFloat(v[k]);
  return m;
}

// Same triangles at the same positions (vertex numbering may differ).
void expectSameGeometry(const Mesh& a, const Mesh& b) {
  ASSERT_EQ(a.triangles.size(), b.triangles.size());
  for (size_t f = 0; f < a.triangles.size(); ++f)
    for (size_t c = 0; c < 3; ++c) ASSERT_EQ(a.vertices[a.triangles[f][c]], b.vertices[b.triangles[f][c]]) << f;
}

// Runs fn, expects a BadInput whose message contains every fragment.
template <typename Fn>
void expectBadInput(Fn fn, std::initializer_list<const char*> fragments) {
  try {
    fn();
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
    for (const char* f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what() << " lacks " << f;
  }
}

TEST(Stl, BinaryRoundTripIsExact) {
  TempDir dir;
  const Mesh m = floatSphere();
  writeStl(m, dir / "s.stl");
  EXPECT_EQ(std::filesystem::file_size(dir / "s.stl"), 84 + 50 * m.triangles.size());
  const Mesh back = readStl(dir / "s.stl");
  EXPECT_EQ(back.vertices.size(), m.vertices.size());  // corners welded back
  expectSameGeometry(m, back);
  EXPECT_TRUE(validateMesh(back).valid());
}

TEST(Stl, AsciiIsRead) {
  const std::string text =
      "solid tetra\n"
      " facet normal 0 0 -1\n  outer loop\n   vertex 0 0 0\n   vertex 0 1 0\n   vertex 1 0 0\n  endloop\n endfacet\n"
      " facet normal 0 -1 0\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 0 1\n  endloop\n endfacet\n"
      " facet normal -1 0 0\n  outer loop\n   vertex 0 0 0\n   vertex 0 0 1\n   vertex 0 1 0\n  endloop\n endfacet\n"
      " facet normal 1 1 1\n  outer loop\n   vertex 1 0 0\n   vertex 0 1 0\n   vertex +0.0 0 1.0e+00\n  endloop\n endfacet\n"
      "endsolid tetra\n";
  const Mesh m = parseStl(text, "t.stl");
  EXPECT_EQ(m.vertices.size(), 4u);
  EXPECT_EQ(m.triangles.size(), 4u);
  const MeshReport r = validateMesh(m);
  EXPECT_TRUE(r.valid());
  EXPECT_NEAR(r.volume, 1.0 / 6.0, 1e-12);
}

TEST(Stl, HostileFiles) {
  const std::string good = stlBytes(makeBox({0, 0, 0}, {1, 1, 1}));
  expectBadInput([&] { parseStl(good.substr(0, good.size() - 7), "cut.stl"); }, {"cut.stl", "declares 12 triangles"});
  expectBadInput([&] { parseStl(good.substr(0, 50), "short.stl"); }, {"short.stl", "truncated"});
  std::string huge = good;
  const uint32_t big = 0xFFFFFFFFu;
  std::memcpy(huge.data() + 80, &big, 4);
  expectBadInput([&] { parseStl(huge, "huge.stl"); }, {"huge.stl", "4294967295"});
  std::string nan = good;
  const float q = std::nanf("");
  std::memcpy(nan.data() + 84 + 50 * 3 + 12 + 4, &q, 4);
  expectBadInput([&] { parseStl(nan, "nan.stl"); }, {"nan.stl", "triangle 3", "byte offset 246", "non-finite"});
  expectBadInput([] { parseStl("solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 1 0\n", "a.stl"); },
                 {"a.stl:", "end of file", "vertex coordinate"});
  expectBadInput([] { parseStl("solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0 nan\n", "n.stl"); }, {"n.stl:4", "not finite"});
  expectBadInput([] { parseStl("solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 0 0 0\n vertex 0 0 0\n endloop\n", "e.stl"); },
                 {"e.stl", "end of file", "endfacet"});
  expectBadInput([] { parseStl("solid x\n hello\n", "h.stl"); }, {"h.stl:2", "hello"});
  expectBadInput([] { parseStl("", "empty.stl"); }, {"empty.stl"});
  try {
    readStl("/nonexistent/dir/x.stl");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.stl"), std::string::npos);
  }
}

TEST(Ply, BinaryRoundTripsAreExact) {
  TempDir dir;
  Mesh m = floatSphere();
  m.labels.resize(m.vertices.size());
  for (size_t i = 0; i < m.labels.size(); ++i) m.labels[i] = static_cast<int32_t>(11 + i % 37);
  writePly(m, dir / "f.ply");
  PlyContent back = readPly(dir / "f.ply");
  EXPECT_EQ(back.mesh.vertices, m.vertices);
  EXPECT_EQ(back.mesh.triangles, m.triangles);
  EXPECT_EQ(back.mesh.labels, m.labels);
  EXPECT_TRUE(back.hasFaces);
  EXPECT_TRUE(back.normals.empty());

  // Doubles: exact for any coordinate, with normals.
  Mesh d = makeTorus({0.1, 0.2, 0.3}, 7.7, 2.2, 20, 10);
  writePly(d, dir / "d.ply", {PlyEncoding::BinaryLittleEndian, true, true});
  back = readPly(dir / "d.ply");
  EXPECT_EQ(back.mesh.vertices, d.vertices);
  EXPECT_EQ(back.mesh.triangles, d.triangles);
  ASSERT_EQ(back.normals.size(), d.vertices.size());
  for (const Vec3& n : back.normals) EXPECT_NEAR(norm(n), 1.0, 1e-12);
}

TEST(Ply, AsciiRoundTripIsExact) {
  TempDir dir;
  Mesh d = makeTorus({0.1, 0.2, 0.3}, 7.7, 2.2, 12, 8);
  d.labels.assign(d.vertices.size(), -5);
  writePly(d, dir / "a.ply", {PlyEncoding::Ascii, true, true});
  const PlyContent back = readPly(dir / "a.ply");
  EXPECT_EQ(back.mesh.vertices, d.vertices);
  EXPECT_EQ(back.mesh.triangles, d.triangles);
  EXPECT_EQ(back.mesh.labels, d.labels);
  EXPECT_EQ(back.normals.size(), d.vertices.size());
}

TEST(Ply, PointCloudWithNormalsAsThePhantomWritesIt) {
  TempDir dir;
  PointCloud c;
  for (int i = 0; i < 100; ++i) {
    c.points.push_back({i * 0.5, -i * 0.25, 3.0});
    c.normals.push_back({0, 0, 1});
  }
  writePlyPoints(c, dir / "true-surface.ply");
  const std::string bytes = testing::readFile(dir / "true-surface.ply");
  EXPECT_NE(bytes.find("format binary_little_endian 1.0\n"), std::string::npos);
  EXPECT_NE(bytes.find("element vertex 100\nproperty float x\nproperty float y\nproperty float z\n"
                       "property float nx\nproperty float ny\nproperty float nz\nend_header\n"), std::string::npos);
  EXPECT_EQ(bytes.find("element face"), std::string::npos);
  const SurfaceData s = readSurfaceFile(dir / "true-surface.ply");
  ASSERT_TRUE(std::holds_alternative<PointCloud>(s));
  EXPECT_EQ(std::get<PointCloud>(s).points, c.points);
  EXPECT_EQ(std::get<PointCloud>(s).normals, c.normals);
}

TEST(Ply, BigEndianWithExtraPropertiesAndElements) {
  // Hand-made: big-endian doubles, an extra vertex property, a quad, and an edge element.
  std::string b =
      "ply\r\nformat binary_big_endian 1.0\r\ncomment hand made\r\nelement vertex 4\r\n"
      "property double x\r\nproperty double y\r\nproperty double z\r\nproperty uchar red\r\n"
      "element face 1\r\nproperty uchar flags\r\nproperty list uchar uint vertex_indices\r\n"
      "element edge 1\r\nproperty int vertex1\r\nproperty int vertex2\r\nend_header\r\n";
  auto be = [&](auto v) {
    v = meshio::byteSwapped(v);
    b.append(reinterpret_cast<const char*>(&v), sizeof v);
  };
  const double pts[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  for (const auto& p : pts) {
    for (double x : p) be(x);
    b += static_cast<char>(200);
  }
  b += static_cast<char>(7);
  b += static_cast<char>(4);
  for (uint32_t i : {0u, 1u, 2u, 3u}) be(i);
  be(int32_t{0});
  be(int32_t{1});
  const PlyContent c = parsePly(b, "be.ply");
  ASSERT_EQ(c.mesh.vertices.size(), 4u);
  EXPECT_EQ(c.mesh.vertices[2], (Vec3{1, 1, 0}));
  EXPECT_EQ(c.mesh.triangles, (std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}}));
}

TEST(Ply, HostileFiles) {
  const std::string good = plyBytes(makeBox({0, 0, 0}, {1, 1, 1}));
  const size_t body = good.find("end_header\n") + 11;
  expectBadInput([&] { parsePly(good.substr(0, good.size() - 3), "cut.ply"); }, {"cut.ply", "truncated at byte offset"});
  expectBadInput([&] { parsePly(good.substr(0, body - 5), "hdr.ply"); }, {"hdr.ply", "end_header"});
  expectBadInput([] { parsePly("plx\n", "magic.ply"); }, {"magic.ply", "not a PLY"});
  expectBadInput([] { parsePly("ply\nformat binary_middle_endian 1.0\nend_header\n", "fmt.ply"); }, {"fmt.ply:2", "unknown PLY format"});
  expectBadInput([] { parsePly("ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n", "type.ply"); },
                 {"type.ply:4", "unknown property type"});
  // A huge declared count must be refused before allocation.
  std::string huge = good;
  huge.replace(huge.find("element vertex 8"), 16, "element vertex 99999999999999");
  expectBadInput([&] { parsePly(huge, "huge.ply"); }, {"huge.ply:4", "declares 99999999999999"});
  std::string hugeList = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                         "element face 1\nproperty list uint int vertex_indices\nend_header\n";
  hugeList.append(36, '\0');
  hugeList += std::string("\xff\xff\xff\x7f", 4);
  expectBadInput([&] { parsePly(hugeList, "list.ply"); }, {"list.ply", "impossible corner count"});
  // Wrong count: fewer records than declared.
  expectBadInput([] { parsePly("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 1 1\n", "few.ply"); },
                 {"few.ply", "x"});
  expectBadInput([] { parsePly("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 nan 1\n", "nan.ply"); },
                 {"nan.ply:9", "not finite"});
  std::string nanBin = good;
  const float q = std::nanf("");
  std::memcpy(nanBin.data() + body + 12 * 2 + 4, &q, 4);
  expectBadInput([&] { parsePly(nanBin, "nanb.ply"); }, {"nanb.ply", "vertex 2", "non-finite"});
  expectBadInput([] { parsePly("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                               "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", "idx.ply"); },
                 {"idx.ply", "vertex index 7 out of range"});
  expectBadInput([] { parsePly("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                               "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", "neg.ply"); },
                 {"neg.ply:13", "out of range"});
  expectBadInput([] { parsePly("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                               "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "two.ply"); },
                 {"two.ply:13", "2 corners"});
  expectBadInput([] { parsePly("ply\nformat ascii 1.0\nelement vertex 1\nproperty float y\nend_header\n0\n", "noxyz.ply"); }, {"noxyz.ply", "lacks x"});
}

TEST(Obj, RoundTripIsExactAndHostileInputRejected) {
  TempDir dir;
  const Mesh m = makeTorus({0.1, 0.2, 0.3}, 7.7, 2.2, 12, 8);
  writeObj(m, dir / "t.obj");
  const Mesh back = readObj(dir / "t.obj");
  EXPECT_EQ(back.vertices, m.vertices);
  EXPECT_EQ(back.triangles, m.triangles);
  const Mesh quad = parseObj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1 -1/1\n", "q.obj");
  EXPECT_EQ(quad.triangles, (std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}}));
  expectBadInput([] { parseObj("v 0 0 0\nv 1 0 0\nf 1 2 3\n", "r.obj"); }, {"r.obj:3", "out of range"});
  expectBadInput([] { parseObj("v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 0 3\n", "z.obj"); }, {"z.obj:4", "index 0"});
  expectBadInput([] { parseObj("v 0 0\nv 1 0 0\n", "short.obj"); }, {"short.obj", "vertex coordinate"});
  expectBadInput([] { parseObj("v 0 inf 0\n", "inf.obj"); }, {"inf.obj:1", "not finite"});
  expectBadInput([] { parseObj("v 0 0 0\nv 1 0 0\nf 1 2\n", "f.obj"); }, {"f.obj:3", "2 corners"});
}

TEST(MeshFile, DispatchesOnExtension) {
  TempDir dir;
  const Mesh box = makeBox({0, 0, 0}, {1, 2, 3});
  for (const char* name : {"b.stl", "b.PLY", "b.obj"}) {
    writeMeshFile(box, dir / name);
    EXPECT_EQ(readMeshFile(dir / name).triangles.size(), 12u) << name;
  }
  // Replaced whole, no temporary file left behind; a missing folder is an Io error.
  writeMeshFile(makeBox({0, 0, 0}, {1, 1, 1}), dir / "b.stl");
  EXPECT_EQ(std::filesystem::file_size(dir / "b.stl"), 84u + 12u * 50u);
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    ++files;
    EXPECT_EQ(e.path().string().find(".partial"), std::string::npos) << e.path();
  }
  EXPECT_EQ(files, 3u);
  try {
    writeMeshFile(box, dir / "no-such-folder" / "b.stl");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
    EXPECT_NE(std::string(e.what()).find("no-such-folder"), std::string::npos);
  }
  try {
    writeMeshFile(box, dir / "b.vtk");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Unsupported);
  }
}

}  // namespace
}  // namespace divitor
