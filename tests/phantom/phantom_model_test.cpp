// The phantom's volume against its own ground truth: the analytic surface is the
// iso-surface of the voxels, teeth merge low and split high, bubbles are enclosed,
// needles are where the ground truth says, and the pair's occlusion transform is right.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "tests/testing/trilinear.h"
#include "core/error/error.h"
#include "core/phantom/exam_layout.h"
#include "core/phantom/ground_truth.h"
#include "core/phantom/true_surface.h"
#include "core/phantom/voxeliser.h"

namespace divitor::phantom {
namespace {

using testing::trilinear;

struct Scanned {
  ExamLayout layout;
  Volume volume;
  const PlacedCast& cast() const { return layout.casts.front(); }
};

const Scanned& maxillary() {
  static const Scanned s = [] {
    ExamOptions o;
    o.jaw = Jaw::Maxillary;
    o.tiltX = 2;
    o.tiltY = -1;
    o.seed = 7;
    Scanned out{layoutExam(o), {}};
    VoxeliseOptions v;
    v.seed = 7;
    v.noiseLabel = "maxillary";
    out.volume = voxelise(out.layout.series[0].grid, out.layout.casts, v);
    return out;
  }();
  return s;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

TEST(PhantomVolume, SameSeedSamePixelsWhateverTheThreadCount) {
  ExamOptions o;
  o.jaw = Jaw::Mandible;
  o.slices = 12;
  o.seed = 3;
  const ExamLayout l = layoutExam(o);
  VoxeliseOptions v;
  v.seed = 3;
  v.threads = 1;
  const Volume a = voxelise(l.series[0].grid, l.casts, v);
  v.threads = 2;
  const Volume b = voxelise(l.series[0].grid, l.casts, v);
  EXPECT_EQ(a.hu, b.hu);
  v.seed = 4;
  const Volume c = voxelise(l.series[0].grid, l.casts, v);
  EXPECT_NE(a.hu, c.hu);
  o.seed = 4;
  EXPECT_NE(layoutExam(o).studyUid, l.studyUid);
  o.seed = 3;
  EXPECT_EQ(layoutExam(o).studyUid, l.studyUid);
}

bool nearCrease(const CastModel& cast, Vec3 p, double h) {
  int near = 0;
  for (const Solid& solid : cast.plaster) near += std::fabs(bound(solid, p)) < h;
  ArchBand tall = cast.base;
  tall.zLow = -1e3;
  tall.zHigh = 1e3;
  const bool nearWall = std::fabs(bound(tall, p)) < h;
  const bool nearFace = std::fabs(p.z - cast.base.zLow) < h || std::fabs(p.z - cast.base.zHigh) < h;
  return near > 1 || (nearWall && nearFace);
}

TEST(PhantomVolume, TrueSurfaceIsTheHalfWayIsoSurfaceAndNormalsPointIntoAir) {
  const Scanned& s = maxillary();
  const double thr = HuValues{}.threshold();
  const double h = s.volume.spacing.x;
  const auto points = transformed(sampleTrueSurface(s.cast().cast, 0.2), s.cast().toPatient);
  ASSERT_GT(points.size(), 100000u);
  const RigidTransform toCast = s.cast().toPatient.inverse();
  const Vec3 needleTip = s.cast().toPatient.apply(s.cast().cast.mark.tip);
  const Vec3 needleAxis = s.cast().toPatient.applyToVector({0, 0, 1});
  std::vector<double> residual;
  size_t outward = 0, checked = 0;
  for (size_t n = 0; n < points.size(); n += 17) {
    const SurfacePoint& p = points[n];
    // Metal's partial volume is not plaster's: skip the needle's surroundings.
    const Vec3 d = p.position - needleTip;
    if (norm(d - needleAxis * dot(d, needleAxis)) < 2.0) continue;
    // Within a voxel of a crease (two solids meet) or of the base's rim, a probe along the
    // normal meets the other surface: such points test the probe, not the phantom.
    if (nearCrease(s.cast().cast, toCast.apply(p.position), h)) continue;
    const double inside = trilinear(s.volume, p.position - p.normal * (0.75 * h));
    const double outside = trilinear(s.volume, p.position + p.normal * (0.75 * h));
    if (std::isnan(inside) || std::isnan(outside)) continue;
    ++checked;
    if (inside > thr && outside < thr) ++outward;
    else continue;
    // Where the interpolated profile along the normal crosses the threshold (bisection).
    double lo = -0.75 * h, hi = 0.75 * h;
    for (int it = 0; it < 30; ++it) {
      const double mid = (lo + hi) / 2;
      (trilinear(s.volume, p.position + p.normal * mid) > thr ? lo : hi) = mid;
    }
    residual.push_back(std::fabs(lo + hi) / 2);
  }
  ASSERT_GT(checked, 5000u);
  EXPECT_GT(static_cast<double>(outward) / static_cast<double>(checked), 0.995);
  double mean = 0;
  for (double r : residual) mean += r;
  mean /= static_cast<double>(residual.size());
  std::printf("true surface vs iso-surface: %zu points, outward %.4f, mean %.4f mm, p95 %.4f mm, p99 %.4f mm\n", checked,
              static_cast<double>(outward) / static_cast<double>(checked), mean, percentile(residual, 0.95),
              percentile(residual, 0.99));
  EXPECT_LT(mean, 0.1 * h) << "mean distance of the true surface to the iso-surface, mm";
  EXPECT_LT(percentile(residual, 0.95), 0.15 * h);
}

// Components of the thresholded slice (4-connected), each with its pixel count.
std::vector<int> components(const Volume& v, int k, double thr) {
  const int nx = v.size[0], ny = v.size[1];
  std::vector<int> label(static_cast<size_t>(nx * ny), -1), sizes, stack;
  for (int start = 0; start < nx * ny; ++start) {
    if (label[static_cast<size_t>(start)] >= 0 || v.slice(k)[start] <= thr) continue;
    const int id = static_cast<int>(sizes.size());
    sizes.push_back(0);
    stack = {start};
    label[static_cast<size_t>(start)] = id;
    while (!stack.empty()) {
      const int at = stack.back();
      stack.pop_back();
      ++sizes.back();
      const int x = at % nx, y = at / nx;
      for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const int qx = x + dx, qy = y + dy, q = qy * nx + qx;
        if (qx < 0 || qy < 0 || qx >= nx || qy >= ny || label[static_cast<size_t>(q)] >= 0 || v.slice(k)[q] <= thr) continue;
        label[static_cast<size_t>(q)] = id;
        stack.push_back(q);
      }
    }
  }
  return sizes;
}

int largeComponents(const Volume& v, int k, int minPixels) {
  const auto sizes = components(v, k, HuValues{}.threshold());
  return static_cast<int>(std::count_if(sizes.begin(), sizes.end(), [&](int s) { return s >= minPixels; }));
}

// Untilted mandible so that slices are parallel to the base face.
TEST(PhantomVolume, TeethMergeNearTheBaseAndSplitTowardsTheCrowns) {
  ExamOptions o;
  o.jaw = Jaw::Mandible;
  o.seed = 11;
  const ExamLayout l = layoutExam(o);
  VoxeliseOptions vo;
  vo.seed = 11;
  const Volume v = voxelise(l.series[0].grid, l.casts, vo);
  const PlacedCast& pc = l.casts[0];
  auto sliceAtHeight = [&](double w) {  // w above the base face
    const double z = pc.toPatient.apply({0, 0, pc.cast.parameters.faceZ + w}).z;
    return static_cast<int>(std::lround((z - v.origin.z) / v.spacing.z));
  };
  // Just above the face all 14 crowns are one chain (the needle is a second component).
  EXPECT_EQ(largeComponents(v, sliceAtHeight(1.0), 4), 2);
  EXPECT_EQ(largeComponents(v, sliceAtHeight(2.0), 4), 2);
  // Near the cusps they stand apart.
  EXPECT_GE(largeComponents(v, sliceAtHeight(5.6), 4), 12);
}

TEST(PhantomVolume, BubblesAreAirEnclosedInPlaster) {
  const Scanned& s = maxillary();
  const double thr = HuValues{}.threshold();
  ASSERT_EQ(s.cast().cast.bubbles.size(), static_cast<size_t>(kBubbleCount));
  for (const Sphere& b : s.cast().cast.bubbles) {
    const Vec3 c = s.cast().toPatient.apply(b.centre);
    EXPECT_LT(trilinear(s.volume, c), b.radius >= 0.6 ? -500 : thr) << "bubble at " << c.x << "," << c.y << "," << c.z;
    for (Vec3 d : {Vec3{1, 0, 0}, Vec3{-1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, -1, 0}, Vec3{0, 0, 1}, Vec3{0, 0, -1}})
      EXPECT_GT(trilinear(s.volume, c + d * (b.radius + kBubbleMargin * 0.75)), thr);
  }
}

TEST(PhantomVolume, NeedleIsWhereTheGroundTruthSaysAndIsTheBrightestThing) {
  const Scanned& s = maxillary();
  const ReferenceMark& m = s.cast().cast.mark;
  const Vec3 tip = s.cast().toPatient.apply(m.tip);
  const Vec3 back = s.cast().toPatient.applyToVector(m.toTip) * -1.0;
  // On the axis, 1.5 mm before the tip: metal.
  const Vec3 onAxis = tip + back * 1.5;
  EXPECT_GT(trilinear(s.volume, onAxis), 2500);
  // Beyond the tip: air.
  EXPECT_LT(trilinear(s.volume, tip - back * 1.0), -500);
  // The brightest voxel of that slice is within a voxel of the axis.
  const int k = static_cast<int>(std::lround((onAxis.z - s.volume.origin.z) / s.volume.spacing.z));
  int best = 0;
  for (int i = 0; i < static_cast<int>(s.volume.sliceVoxels()); ++i)
    if (s.volume.slice(k)[i] > s.volume.slice(k)[best]) best = i;
  const Vec3 at = s.volume.toPatient(best % s.volume.size[0], best / s.volume.size[0], k);
  const Vec3 d = at - tip;
  EXPECT_LT(norm(d - back * dot(d, back)), 1.5 * s.volume.spacing.x);
}

TEST(PhantomModel, FourteenTeethWithTypicalWidthsTouchingTheirNeighbours) {
  const ArchLayout upper = layArch(Jaw::Maxillary, 1), lower = layArch(Jaw::Mandible, 1);
  for (const ArchLayout* arch : {&upper, &lower}) {
    ASSERT_EQ(arch->teeth.size(), 14u);
    for (size_t q = 0; q < 2; ++q)
      for (size_t i = 0; i + 1 < 7; ++i) {
        const ToothModel& a = arch->teeth[q * 7 + i];
        const ToothModel& b = arch->teeth[q * 7 + i + 1];
        EXPECT_EQ(b.spec.fdi, a.spec.fdi + 1);
        // Neighbours' footprints overlap by about 0.1 mm along the line of their centres:
        // a's boundary point on that line, pulled 0.04 mm back, is inside b; pulled 0.2 mm back, not.
        const Vec2 dir = (b.placement.centre - a.placement.centre) * (1.0 / norm(b.placement.centre - a.placement.centre));
        const double z = a.faceZ + a.up * 0.5;
        double reach = 0;
        while (bound(a.solids[0], Vec3{a.placement.centre.x + dir.x * reach, a.placement.centre.y + dir.y * reach, z}) < 0)
          reach += 1e-4;
        auto along = [&](double back) {
          const Vec2 at = a.placement.centre + dir * (reach - back);
          return Vec3{at.x, at.y, z};
        };
        EXPECT_LT(bound(b.solids[0], along(0.04)), 0.0) << a.spec.fdi << "-" << b.spec.fdi << " do not touch";
        EXPECT_GT(bound(b.solids[0], along(0.2)), 0.0) << a.spec.fdi << "-" << b.spec.fdi << " overlap too much";
      }
  }
  EXPECT_NEAR(upper.teeth[0].spec.mesiodistal, 8.5, 0.21);  // 11
  EXPECT_NEAR(upper.teeth[5].spec.mesiodistal, 10.0, 0.21); // 16
  EXPECT_NEAR(lower.teeth[0].spec.mesiodistal, 5.0, 0.21);  // 41
  // Central incisors meet at the midline.
  EXPECT_LT(upper.teeth[0].placement.centre.x, 0);
  EXPECT_GT(upper.teeth[7].placement.centre.x, 0);
  const ToothModel &t11 = upper.teeth[0], &t21 = upper.teeth[7];
  EXPECT_LT(bound(t21.solids[0], Vec3{-0.03, t21.placement.centre.y, t21.faceZ - 0.5}), 0.0);
  EXPECT_LT(bound(t11.solids[0], Vec3{0.03, t11.placement.centre.y, t11.faceZ - 0.5}), 0.0);
  EXPECT_GT(bound(t21.solids[0], Vec3{-0.2, t21.placement.centre.y, t21.faceZ - 0.5}), 0.0);
}

TEST(PhantomModel, ParabolaNearestPointMatchesBruteForce) {
  const Parabola p{1.5, 0.055, 30};
  for (Vec2 q : {Vec2{0, 5}, Vec2{10, 0}, Vec2{-20, 40}, Vec2{25, 30}, Vec2{0, 20}, Vec2{40, 60}, Vec2{-3, -8}}) {
    double best = INFINITY, bestX = 0;
    for (int i = 0; i <= 600000; ++i) {
      const double x = -30 + 60.0 * i / 600000;
      const double d = norm(p.at(x) - q);
      if (d < best) best = d, bestX = x;
    }
    EXPECT_NEAR(norm(p.at(p.nearestX(q)) - q), best, 1e-6) << q.x << "," << q.y << " brute x " << bestX;
  }
}

TEST(PhantomModel, BoundsAreConservativeAgainstSampledSurfaces) {
  const ArchLayout lower = layArch(Jaw::Mandible, 2);
  std::vector<Solid> solids(lower.teeth[5].solids.begin(), lower.teeth[5].solids.end());
  solids.push_back(ArchBand{Parabola{1.5, 0.055, 30}, 8, -21.5, -9.5});
  for (const Solid& s : solids) {
    std::vector<SurfacePoint> surface;
    sampleSurface(s, 0.3, surface);
    ASSERT_FALSE(surface.empty());
    for (const SurfacePoint& sp : surface) ASSERT_NEAR(bound(s, sp.position), 0.0, 1e-5);
    const Box3 b = box(s);
    for (int n = 0; n < 200; ++n) {
      const Vec3 p{b.lo.x - 2 + (b.hi.x - b.lo.x + 4) * ((n * 37) % 200) / 200.0,
                   b.lo.y - 2 + (b.hi.y - b.lo.y + 4) * ((n * 91) % 200) / 200.0,
                   b.lo.z - 2 + (b.hi.z - b.lo.z + 4) * ((n * 53) % 200) / 200.0};
      double nearest = INFINITY;
      for (const SurfacePoint& sp : surface) nearest = std::min(nearest, norm(sp.position - p));
      EXPECT_LE(std::fabs(bound(s, p)), nearest + 0.3) << "bound overestimates the distance";
    }
  }
}

TEST(PhantomExam, PairTransformBringsTheMandibleIntoOcclusion) {
  ExamOptions o;
  o.mode = ExamMode::Pair;
  o.tiltX = 3;
  o.tiltY = -2;
  o.shiftX = 6;
  o.shiftY = -4;
  o.gap = 18;
  const ExamLayout l = layoutExam(o);
  ASSERT_EQ(l.series.size(), 2u);
  EXPECT_EQ(l.series[0].description, "Maxillary");
  EXPECT_EQ(l.series[1].description, "Mandible");
  EXPECT_NE(l.series[0].seriesUid, l.series[1].seriesUid);
  GroundTruthInputs in;
  in.layout = &l;
  const auto gt = nlohmann::json::parse(groundTruthJson(in));
  auto transform = [](const nlohmann::json& m) {
    RigidTransform t;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) t.rotation(r, c) = m[r][c].get<double>();
      t.translation[r] = m[r][3].get<double>();
    }
    return t;
  };
  const RigidTransform toOcclusion = transform(gt["occlusion"]["mandibleToOcclusion"]);
  const PlacedCast *up = l.cast(Jaw::Maxillary), *low = l.cast(Jaw::Mandible);
  const Vec3 upTip = up->toPatient.apply(up->cast.mark.tip), lowTip = low->toPatient.apply(low->cast.mark.tip);
  EXPECT_NEAR(norm(upTip - lowTip), 18.0, 1e-9);
  EXPECT_LT(norm(toOcclusion.apply(lowTip) - upTip), 1e-9);
  // Every true-surface point of the scanned mandible lands where the occluded mandible is.
  const auto scanned = transformed(sampleTrueSurface(low->cast, 0.5), low->toPatient);
  const auto occluded = transformed(sampleTrueSurface(low->cast, 0.5), up->toPatient);
  ASSERT_EQ(scanned.size(), occluded.size());
  for (size_t i = 0; i < scanned.size(); i += 101)
    ASSERT_LT(norm(toOcclusion.apply(scanned[i].position) - occluded[i].position), 1e-9);

  // The occlusion method's frame: Z = unit mark vector, Y from patient y, X = Y × Z.
  const Vec3 Z = normalized(upTip - lowTip);
  const Vec3 Y = normalized(Vec3{0, 1, 0} - Z * Z.y);
  const Vec3 X = cross(Y, Z);
  const RigidTransform slope = transform(gt["occlusion"]["maxillaryBedSlopeCorrection"]);
  const Vec3 rows[3] = {X, Y, Z};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(slope.rotation(r, c), rows[r][c], 1e-12);
  EXPECT_NEAR(slope.rotation.determinant(), 1.0, 1e-12);
  const RigidTransform mand = transform(gt["occlusion"]["mandibleToCorrectedOcclusion"]);
  EXPECT_NEAR(mand.translation.x, 0, 1e-9);
  EXPECT_NEAR(mand.translation.y, 0, 1e-9);
  EXPECT_NEAR(mand.translation.z, 18.0, 1e-9);
  // Both marks meet after the corrections.
  EXPECT_LT(norm(mand.apply(lowTip) - slope.apply(upTip)), 1e-9);
}

TEST(PhantomExam, OptionsOutOfRangeAreUsageErrors) {
  auto usage = [](auto change) {
    ExamOptions o;
    change(o);
    try {
      o.validate();
      layoutExam(o);
    } catch (const Error& e) {
      return e.kind() == ErrorKind::Usage;
    }
    return false;
  };
  EXPECT_TRUE(usage([](ExamOptions& o) { o.size = 300; }));
  EXPECT_TRUE(usage([](ExamOptions& o) { o.slices = -1; }));
  EXPECT_TRUE(usage([](ExamOptions& o) { o.spacing = -0.1; }));
  EXPECT_TRUE(usage([](ExamOptions& o) { o.spacing = NAN; }));
  EXPECT_TRUE(usage([](ExamOptions& o) { o.tiltX = 45; }));
  EXPECT_TRUE(usage([](ExamOptions& o) { o.gap = 0; }));
  EXPECT_TRUE(usage([](ExamOptions& o) { o.spacing = 0.2; o.size = 256; }));  // 51 mm field of view: too small
  EXPECT_FALSE(usage([](ExamOptions&) {}));
}

TEST(TrueSurfacePly, RoundTripsAndRefusesTruncatedFiles) {
  const std::vector<SurfacePoint> pts{{{1, 2, 3}, {0, 0, 1}}, {{-4.5, 5, 6.25}, {1, 0, 0}}};
  const auto dir = std::filesystem::temp_directory_path() / "divitor-ply-test";
  std::filesystem::create_directories(dir);
  writeSurfacePly(dir / "s.ply", pts);
  const auto back = readSurfacePly(dir / "s.ply");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].position.x, -4.5);
  EXPECT_EQ(back[1].normal.x, 1);
  std::filesystem::resize_file(dir / "s.ply", std::filesystem::file_size(dir / "s.ply") - 5);
  try {
    readSurfacePly(dir / "s.ply");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("s.ply"), std::string::npos);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace divitor::phantom
