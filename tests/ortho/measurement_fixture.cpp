#include "tests/ortho/measurement_fixture.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include "core/phantom/voxeliser.h"
#include "core/surface/volume_surface.h"

namespace divitor::testing {

namespace {

// The analytic crown's solids, alone (its column reaches 1 mm into the base: the face cut
// removes that).
phantom::PlacedCast lonelyCrown(const phantom::ToothModel& t, const phantom::PlacedCast& cast) {
  phantom::PlacedCast pc;
  pc.cast.jaw = cast.cast.jaw;
  pc.cast.parameters = cast.cast.parameters;
  pc.cast.plaster = t.solids;
  pc.cast.mark.needle = phantom::Cylinder{{5000, 5000, 0}, {0, 0, 1}, 0.1, 0.1};  // far outside every grid
  pc.toPatient = cast.toPatient;
  return pc;
}

Mesh crownMesh(const phantom::ToothModel& t, const phantom::PlacedCast& cast, double spacing) {
  const double reach = std::max(t.spec.mesiodistal, t.spec.vestibulolingual) / 2 + 1.0;
  const double z0 = t.faceZ - t.up * 1.0, z1 = t.faceZ + t.up * (t.spec.crownHeight + 1.0);
  phantom::Box3 box{{1e300, 1e300, 1e300}, {-1e300, -1e300, -1e300}};
  for (int c = 0; c < 8; ++c) {
    const Vec3 p{t.placement.centre.x + (c & 1 ? reach : -reach), t.placement.centre.y + (c & 2 ? reach : -reach),
                 c & 4 ? z1 : z0};
    const Vec3 q = cast.toPatient.apply(p);
    box.extend({q, q});
  }
  phantom::VoxelGrid grid;
  grid.spacing = spacing;
  grid.origin = box.lo;
  for (int k = 0; k < 3; ++k) grid.size[static_cast<size_t>(k)] = static_cast<int>(std::ceil((box.hi[k] - box.lo[k]) / spacing)) + 1;
  phantom::VoxeliseOptions vo;
  vo.noiseSigma = 0;
  vo.threads = 2;
  const std::vector<phantom::PlacedCast> casts{lonelyCrown(t, cast)};
  Volume v = phantom::voxelise(grid, casts, vo);
  // Partial-volume cut at the base face: the weight ramps over one voxel across the face.
  const phantom::RigidTransform toOcclusal = cast.toPatient.inverse();
  const double air = vo.hu.air;
  for (int k = 0; k < grid.size[2]; ++k)
    for (int j = 0; j < grid.size[1]; ++j)
      for (int i = 0; i < grid.size[0]; ++i) {
        const Vec3 o = toOcclusal.apply(grid.at(i, j, k));
        const double above = t.up * (o.z - t.faceZ);
        const double w = std::clamp(0.5 + above / spacing, 0.0, 1.0);
        int16_t& hu = v.hu[v.index(i, j, k)];
        hu = static_cast<int16_t>(std::lround(air + (hu - air) * w));
      }
  surface::VolumeSurfaceOptions so;
  so.contours.thresholdHu = vo.hu.threshold();
  so.threads = 2;
  return surface::surfaceFromVolume(v, so).mesh;
}

// Marching tetrahedra (6 Kuhn tetrahedra per cube, conforming across cubes) over the
// crown's inside test in the occlusal frame; edge crossings bisected onto the surface.
Mesh analyticCrownMesh(const phantom::ToothModel& t, const phantom::RigidTransform& toPatient, double step) {
  auto above = [&](Vec3 p) { return t.up * (p.z - t.faceZ); };
  auto inside = [&](Vec3 p) {
    if (above(p) <= 0) return false;
    for (const phantom::Solid& s : t.solids)
      if (phantom::bound(s, p) < 0) return true;
    return false;
  };
  const double reach = std::max(t.spec.mesiodistal, t.spec.vestibulolingual) / 2 + 0.5;
  // Offset off the round numbers so that no grid point lies on the face.
  const Vec3 lo{t.placement.centre.x - reach + 0.0371, t.placement.centre.y - reach + 0.0173,
                std::min(t.faceZ, t.faceZ + t.up * (t.spec.crownHeight + 0.5)) - 0.5 + 0.0219};
  const int n[3] = {static_cast<int>(2 * reach / step) + 2, static_cast<int>(2 * reach / step) + 2,
                    static_cast<int>((t.spec.crownHeight + 1.5) / step) + 2};
  auto point = [&](int i, int j, int k) { return lo + Vec3{i * step, j * step, k * step}; };
  auto id = [&](int i, int j, int k) { return static_cast<uint64_t>(i + n[0] * (j + n[1] * k)); };
  std::vector<char> in(static_cast<size_t>(n[0]) * static_cast<size_t>(n[1]) * static_cast<size_t>(n[2]));
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) in[id(i, j, k)] = inside(point(i, j, k));

  Mesh mesh;
  std::unordered_map<uint64_t, uint32_t> edgeVertex;
  const uint64_t total = in.size();
  auto crossing = [&](uint64_t a, Vec3 pa, uint64_t b, Vec3 pb) {
    const uint64_t key = std::min(a, b) * total + std::max(a, b);
    if (auto it = edgeVertex.find(key); it != edgeVertex.end()) return it->second;
    Vec3 pin = in[a] ? pa : pb, pout = in[a] ? pb : pa;
    for (int it = 0; it < 24; ++it) {  // 0.2 mm / 2^24: exact for the tests
      const Vec3 mid = (pin + pout) * 0.5;
      (inside(mid) ? pin : pout) = mid;
    }
    mesh.vertices.push_back(toPatient.apply((pin + pout) * 0.5));
    return edgeVertex[key] = static_cast<uint32_t>(mesh.vertices.size() - 1);
  };
  static constexpr int kTets[6][4] = {{0, 1, 3, 7}, {0, 3, 2, 7}, {0, 2, 6, 7}, {0, 6, 4, 7}, {0, 4, 5, 7}, {0, 5, 1, 7}};
  for (int k = 0; k + 1 < n[2]; ++k)
    for (int j = 0; j + 1 < n[1]; ++j)
      for (int i = 0; i + 1 < n[0]; ++i) {
        uint64_t ids[8];
        Vec3 ps[8];
        int count = 0;
        for (int c = 0; c < 8; ++c) {
          ids[c] = id(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
          ps[c] = point(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
          count += in[ids[c]];
        }
        if (count == 0 || count == 8) continue;
        for (const auto& tet : kTets) {
          std::vector<int> ins, outs;
          for (int c : tet) (in[ids[c]] ? ins : outs).push_back(c);
          if (ins.empty() || outs.empty()) continue;
          Vec3 inMean{}, outMean{};
          for (int c : ins) inMean += ps[c] / static_cast<double>(ins.size());
          for (int c : outs) outMean += ps[c] / static_cast<double>(outs.size());
          const Vec3 outward = toPatient.applyToVector(outMean - inMean);
          auto emit = [&](uint32_t a, uint32_t b, uint32_t c) {
            const Vec3 nrm = cross(mesh.vertices[b] - mesh.vertices[a], mesh.vertices[c] - mesh.vertices[a]);
            mesh.triangles.push_back(dot(nrm, outward) >= 0 ? Triangle{a, b, c} : Triangle{a, c, b});
          };
          auto v = [&](int a, int b) { return crossing(ids[a], ps[a], ids[b], ps[b]); };
          if (ins.size() == 1 || outs.size() == 1) {
            const int apex = ins.size() == 1 ? ins[0] : outs[0];
            const std::vector<int>& rest = ins.size() == 1 ? outs : ins;
            emit(v(apex, rest[0]), v(apex, rest[1]), v(apex, rest[2]));
          } else {
            const uint32_t ac = v(ins[0], outs[0]), ad = v(ins[0], outs[1]), bd = v(ins[1], outs[1]), bc = v(ins[1], outs[0]);
            emit(ac, ad, bd);
            emit(ac, bd, bc);
          }
        }
      }
  return mesh;
}

}  // namespace

const phantom::ToothModel& OracleArch::tooth(int fdi) const {
  for (const phantom::ToothModel& t : truth)
    if (t.spec.fdi == fdi) return t;
  throw std::out_of_range("no phantom tooth " + std::to_string(fdi));
}

Vec3 OracleArch::crownDirection() const { return toPatient.applyToVector({0, 0, truth.front().up}); }

phantom::ExamLayout phantomLayout(phantom::ExamMode mode, phantom::Jaw jaw, double tiltX, double tiltY, uint64_t seed) {
  phantom::ExamOptions o;
  o.mode = mode;
  o.jaw = jaw;
  o.tiltX = tiltX;
  o.tiltY = tiltY;
  o.seed = seed;
  o.validate();
  return phantom::layoutExam(o);
}

OracleArch oracleArch(const phantom::ExamLayout& layout, phantom::Jaw jaw, double spacing, OracleMesh kind) {
  const phantom::PlacedCast* cast = layout.cast(jaw);
  if (!cast) throw std::invalid_argument("the layout holds no such cast");
  OracleArch a;
  a.jaw = jaw;
  a.toPatient = cast->toPatient;
  a.truth = cast->cast.teeth;
  for (const phantom::ToothModel& t : a.truth) a.teeth.push_back({t.spec.fdi, kind == OracleMesh::Analytic ? analyticCrownMesh(t, cast->toPatient, spacing)
                                                                                  : crownMesh(t, *cast, spacing)});
  return a;
}

std::vector<ortho::ToothMesh> withoutTeeth(const std::vector<ortho::ToothMesh>& teeth, std::vector<int> fdis) {
  std::vector<ortho::ToothMesh> out;
  for (const ortho::ToothMesh& t : teeth)
    if (std::find(fdis.begin(), fdis.end(), t.fdi) == fdis.end()) out.push_back(t);
  return out;
}

}  // namespace divitor::testing
