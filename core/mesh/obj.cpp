#include "core/mesh/obj.h"

#include <charconv>

#include "core/mesh/binary_io.h"
#include "core/mesh/text_tokens.h"

namespace divitor {

std::string objBytes(const Mesh& mesh) {
  std::string out = "# written by DIVITOR, millimetres\n";
  for (const Vec3& v : mesh.vertices)
    out += "v " + meshio::exactDecimal(v.x) + " " + meshio::exactDecimal(v.y) + " " + meshio::exactDecimal(v.z) + "\n";
  for (const Triangle& t : mesh.triangles)
    out += "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + " " + std::to_string(t[2] + 1) + "\n";
  return out;
}

void writeObj(const Mesh& mesh, const std::filesystem::path& path) { meshio::writeWholeFile(path, objBytes(mesh)); }

Mesh parseObj(std::string_view text, const std::string& where) {
  Mesh m;
  meshio::TextTokens tok(text, where);
  std::vector<uint32_t> corners;
  for (std::string_view word = tok.next(); !word.empty(); word = tok.next()) {
    if (word == "v") {
      Vec3 p;
      for (int k = 0; k < 3; ++k) p[k] = tok.number("vertex coordinate");
      m.vertices.push_back(p);
      tok.skipLine();  // an optional w or colour
    } else if (word == "f") {
      corners.clear();
      for (std::string_view c = tok.nextOnLine(); !c.empty(); c = tok.nextOnLine()) {
        const std::string_view first = c.substr(0, c.find('/'));
        long long idx = 0;
        const auto r = std::from_chars(first.data(), first.data() + first.size(), idx);
        if (r.ec != std::errc() || r.ptr != first.data() + first.size())
          tok.fail("face corner '" + std::string(c.substr(0, 40)) + "' is not an index");
        const auto n = static_cast<long long>(m.vertices.size());
        const long long resolved = idx < 0 ? n + idx : idx - 1;
        if (idx == 0 || resolved < 0 || resolved >= n)
          tok.fail("face index " + std::to_string(idx) + " out of range (" + std::to_string(n) + " vertices so far)");
        corners.push_back(static_cast<uint32_t>(resolved));
      }
      if (corners.size() < 3) tok.fail("face with " + std::to_string(corners.size()) + " corners (3 or more needed)");
      for (size_t i = 1; i + 1 < corners.size(); ++i) m.triangles.push_back({corners[0], corners[i], corners[i + 1]});
    } else {
      tok.skipLine();  // comments, vt, vn, g, o, s, usemtl, mtllib
    }
  }
  return m;
}

Mesh readObj(const std::filesystem::path& path) { return parseObj(meshio::readWholeFile(path), path.string()); }

}  // namespace divitor
