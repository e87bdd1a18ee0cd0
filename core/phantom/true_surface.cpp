#include "core/phantom/true_surface.h"

#include <bit>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "core/error/error.h"

namespace divitor::phantom {

namespace {

constexpr double kInsideTolerance = 1e-7;  // mm: points on two solids' common boundary stay

bool strictlyInside(const Solid& s, Vec3 p) { return bound(s, p) < -kInsideTolerance; }

// metal: the needle, then other metal parts. A point of one solid is kept when it lies in
// no other solid of the cast (metal points are checked against plaster and other metal).
void keepOutside(const std::vector<SurfacePoint>& candidates, const CastModel& cast, const std::vector<Solid>& metal,
                 const Solid* self, std::vector<SurfacePoint>& out) {
  for (const SurfacePoint& sp : candidates) {
    bool hidden = false;
    for (size_t i = 0; !hidden && i < metal.size(); ++i)
      if (&metal[i] != self) hidden = strictlyInside(metal[i], sp.position);
    for (size_t i = 0; !hidden && i < cast.plaster.size(); ++i)
      if (&cast.plaster[i] != self) hidden = strictlyInside(cast.plaster[i], sp.position);
    if (!hidden) out.push_back(sp);
  }
}

static_assert(std::endian::native == std::endian::little, "the PLY writer assumes a little-endian host");

}  // namespace

std::vector<SurfacePoint> sampleTrueSurface(const CastModel& cast, double step) {
  std::vector<SurfacePoint> out, candidates;
  std::vector<Solid> metal{Solid{cast.mark.needle}};
  metal.insert(metal.end(), cast.otherMetal.begin(), cast.otherMetal.end());
  for (const Solid& s : cast.plaster) {
    candidates.clear();
    sampleSurface(s, step, candidates);
    keepOutside(candidates, cast, metal, &s, out);
  }
  for (const Solid& m : metal) {
    candidates.clear();
    sampleSurface(m, step, candidates);
    keepOutside(candidates, cast, metal, &m, out);
  }
  return out;
}

std::vector<SurfacePoint> transformed(const std::vector<SurfacePoint>& points, const RigidTransform& t) {
  std::vector<SurfacePoint> out;
  out.reserve(points.size());
  for (const SurfacePoint& p : points) out.push_back({t.apply(p.position), t.applyToVector(p.normal)});
  return out;
}

void writeSurfacePly(const std::filesystem::path& path, const std::vector<SurfacePoint>& points) {
  auto tmp = path;
  tmp.replace_filename("." + path.filename().string() + ".tmp");
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throwIo(tmp.string(), "cannot create");
    f << "ply\nformat binary_little_endian 1.0\ncomment DIVITOR phantom true surface (patient mm, outward normals)\n"
      << "element vertex " << points.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
      << "end_header\n";
    std::vector<float> row(6 * points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      const SurfacePoint& p = points[i];
      const float v[6] = {static_cast<float>(p.position.x), static_cast<float>(p.position.y),
                          static_cast<float>(p.position.z), static_cast<float>(p.normal.x),
                          static_cast<float>(p.normal.y),   static_cast<float>(p.normal.z)};
      std::memcpy(&row[6 * i], v, sizeof v);
    }
    f.write(reinterpret_cast<const char*>(row.data()), static_cast<std::streamsize>(row.size() * sizeof(float)));
    if (!f.flush()) throwIo(tmp.string(), "cannot write");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throwIo(path.string(), "cannot rename the temporary file into place");
}

std::vector<SurfacePoint> readSurfacePly(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throwIo(path.string(), "cannot open");
  std::string line;
  size_t count = 0;
  bool sawCount = false;
  for (int lineNo = 1; std::getline(f, line); ++lineNo) {
    if (lineNo == 1 && line != "ply") throwBadInput(path.string() + ":1", "not a PLY file");
    if (line.rfind("format", 0) == 0 && line != "format binary_little_endian 1.0")
      throwBadInput(path.string() + ":" + std::to_string(lineNo), "expected binary_little_endian 1.0");
    if (line.rfind("element vertex ", 0) == 0) {
      std::istringstream in(line.substr(15));
      if (!(in >> count)) throwBadInput(path.string() + ":" + std::to_string(lineNo), "bad vertex count");
      sawCount = true;
    }
    if (line == "end_header") break;
  }
  if (!sawCount) throwBadInput(path.string(), "no 'element vertex' line");
  const auto start = f.tellg();
  f.seekg(0, std::ios::end);
  const auto available = static_cast<size_t>(f.tellg() - start);
  if (count > available / (6 * sizeof(float)))
    throwBadInput(path.string(), "declares " + std::to_string(count) + " vertices, holds " +
                                     std::to_string(available / (6 * sizeof(float))));
  f.seekg(start);
  std::vector<float> data(6 * count);
  f.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(data.size() * sizeof(float)));
  std::vector<SurfacePoint> out(count);
  for (size_t i = 0; i < count; ++i)
    out[i] = {{data[6 * i], data[6 * i + 1], data[6 * i + 2]}, {data[6 * i + 3], data[6 * i + 4], data[6 * i + 5]}};
  return out;
}

}  // namespace divitor::phantom
