#include "core/mesh/stl.h"

#include <cmath>

#include "core/mesh/binary_io.h"
#include "core/mesh/normals.h"
#include "core/mesh/text_tokens.h"
#include "core/mesh/weld.h"

namespace divitor {

namespace {

constexpr size_t kHeader = 80;
constexpr size_t kFacetBytes = 50;

Mesh parseBinary(std::string_view bytes, const std::string& where) {
  meshio::ByteCursor in(bytes, where, kHeader);
  const uint32_t count = in.read<uint32_t>(false, "triangle count");
  const uint64_t needed = kHeader + 4 + uint64_t{count} * kFacetBytes;
  if (needed != bytes.size())
    throwBadInput(where, "binary STL declares " + std::to_string(count) + " triangles (" + std::to_string(needed) +
                             " bytes) but the file has " + std::to_string(bytes.size()) + " bytes");
  Mesh m;
  m.vertices.reserve(size_t{count} * 3);
  m.triangles.reserve(count);
  for (uint32_t f = 0; f < count; ++f) {
    for (int k = 0; k < 3; ++k) in.read<float>(false, "normal");
    for (uint32_t c = 0; c < 3; ++c) {
      const size_t at = in.offset();
      Vec3 p;
      for (int k = 0; k < 3; ++k) p[k] = in.read<float>(false, "vertex");
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        throwBadInput(where, "triangle " + std::to_string(f) + " at byte offset " + std::to_string(at) +
                                 ": non-finite vertex coordinate");
      m.vertices.push_back(p);
    }
    in.read<uint16_t>(false, "attribute");
    m.triangles.push_back({3 * f, 3 * f + 1, 3 * f + 2});
  }
  return m;
}

Mesh parseAscii(std::string_view text, const std::string& where) {
  meshio::TextTokens tok(text, where);
  Mesh m;
  tok.expectWord("solid");
  tok.skipLine();  // the solid's name, possibly empty
  for (;;) {
    const std::string_view word = tok.expect("'facet' or 'endsolid'");
    if (word == "endsolid") {
      tok.skipLine();
      if (tok.atEnd()) break;
      tok.expectWord("solid");  // several solids in one file
      tok.skipLine();
      continue;
    }
    if (word != "facet") tok.fail("expected 'facet' or 'endsolid', found '" + std::string(word.substr(0, 40)) + "'");
    tok.expectWord("normal");
    for (int k = 0; k < 3; ++k) tok.number("facet normal");
    tok.expectWord("outer");
    tok.expectWord("loop");
    const auto base = static_cast<uint32_t>(m.vertices.size());
    for (int c = 0; c < 3; ++c) {
      tok.expectWord("vertex");
      Vec3 p;
      for (int k = 0; k < 3; ++k) p[k] = tok.number("vertex coordinate");
      m.vertices.push_back(p);
    }
    tok.expectWord("endloop");
    tok.expectWord("endfacet");
    if (m.vertices.size() > UINT32_MAX - 3) tok.fail("too many vertices");
    m.triangles.push_back({base, base + 1, base + 2});
  }
  return m;
}

bool startsWithSolid(std::string_view bytes) {
  size_t i = 0;
  while (i < bytes.size() && (bytes[i] == ' ' || bytes[i] == '\t' || bytes[i] == '\r' || bytes[i] == '\n')) ++i;
  return bytes.substr(i, 5) == "solid";
}

}  // namespace

std::string stlBytes(const Mesh& mesh) {
  if (mesh.triangles.size() > UINT32_MAX) throwUsage("writeStl: more than 2^32 triangles");
  std::string out;
  out.reserve(kHeader + 4 + mesh.triangles.size() * kFacetBytes);
  std::string header = "binary STL written by DIVITOR, millimetres";
  header.resize(kHeader, ' ');
  out += header;
  meshio::appendLittleEndian(out, static_cast<uint32_t>(mesh.triangles.size()));
  for (const Triangle& t : mesh.triangles) {
    const Vec3 n = faceNormal(mesh, t);
    for (int k = 0; k < 3; ++k) meshio::appendLittleEndian(out, static_cast<float>(n[k]));
    for (uint32_t i : t)
      for (int k = 0; k < 3; ++k) meshio::appendLittleEndian(out, static_cast<float>(mesh.vertices[i][k]));
    meshio::appendLittleEndian(out, uint16_t{0});
  }
  return out;
}

void writeStl(const Mesh& mesh, const std::filesystem::path& path) { meshio::writeWholeFile(path, stlBytes(mesh)); }

Mesh parseStl(std::string_view bytes, const std::string& where) {
  Mesh m;
  if (bytes.size() >= kHeader + 4) {
    meshio::ByteCursor in(bytes, where, kHeader);
    const uint64_t count = in.read<uint32_t>();
    if (kHeader + 4 + count * kFacetBytes == bytes.size()) m = parseBinary(bytes, where);
    else if (startsWithSolid(bytes)) m = parseAscii(bytes, where);
    else m = parseBinary(bytes, where);  // reports the count mismatch
  } else if (startsWithSolid(bytes)) {
    m = parseAscii(bytes, where);
  } else {
    throwBadInput(where, "truncated: " + std::to_string(bytes.size()) + " bytes is shorter than a binary STL header (84)");
  }
  weldVertices(m, 0);
  return m;
}

Mesh readStl(const std::filesystem::path& path) { return parseStl(meshio::readWholeFile(path), path.string()); }

}  // namespace divitor
