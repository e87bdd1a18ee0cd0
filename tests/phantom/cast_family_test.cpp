// The cast family (core/phantom/cast_variation.h): each variation changes the analytic
// cast and its voxels the way it says, the default variation is the classic phantom, and
// --variety draws every parameter within its range, the same for the same seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "core/error/error.h"
#include "core/phantom/cast_variation.h"
#include "core/phantom/exam_layout.h"
#include "core/phantom/voxeliser.h"

namespace divitor::phantom {
namespace {

const PlacedCast& castOf(const ExamLayout& l, Jaw jaw) { return *l.cast(jaw); }

Vec3 toPatient(const PlacedCast& c, Vec3 p) { return c.toPatient.apply(p); }

TEST(CastFamily, TheDefaultVariationIsTheClassicPhantom) {
  ExamOptions classic;
  classic.mode = ExamMode::Pair;
  ExamOptions varied = classic;
  varied.variation = CastVariation{};
  EXPECT_EQ(classic.canonical(), varied.canonical());  // the UIDs hash this text
  const ExamLayout l = layoutExam(varied);
  const CastModel& c = castOf(l, Jaw::Maxillary).cast;
  EXPECT_FALSE(c.ridge.has_value());
  EXPECT_FALSE(c.palate.has_value());
  EXPECT_EQ(c.teeth.size(), 14u);
  EXPECT_DOUBLE_EQ(c.base.zHigh - c.base.zLow, kBaseThickness);
  EXPECT_EQ(c.bubbles.size(), static_cast<size_t>(kBubbleCount));
  EXPECT_TRUE(c.otherMetal.empty());
}

TEST(CastFamily, VarietyDrawsEveryParameterInItsRangeAndTheSameForTheSameSeed) {
  std::set<bool> turned, inAir;
  double ridgeMax = 0;
  size_t missing = 0;
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    const Variety v = drawVariety(seed);
    EXPECT_EQ(v.cast.canonical(), drawVariety(seed).cast.canonical());
    ExamOptions o = varietyExam(v);
    EXPECT_NO_THROW(o.validate()) << "seed " << seed;
    EXPECT_GE(v.scan.inPlane, 0.2);
    EXPECT_LE(v.scan.inPlane, 0.5);
    EXPECT_GE(v.scan.sliceSpacing, 0.2);
    EXPECT_LE(v.scan.sliceSpacing, 1.25);
    EXPECT_LE(std::fabs(v.scan.tiltX), 5.0);
    EXPECT_GE(v.scan.noiseHu, 10.0);
    EXPECT_LE(v.scan.noiseHu, 60.0);
    for (const auto& [fdi, t] : v.cast.teeth) {
      EXPECT_LE(std::fabs(t.rotationDeg), 30.0) << fdi;
      EXPECT_GE(t.mesialOverlap, -3.0) << fdi;
      EXPECT_LE(t.mesialOverlap, 1.5) << fdi;
    }
    turned.insert(v.cast.maxillaryBelow);
    inAir.insert(v.cast.needleMount == NeedleMount::InAir);
    ridgeMax = std::max(ridgeMax, v.cast.ridgeHeight);
    missing += v.cast.missing.size();
  }
  // The family covers both box orientations, both mounts, high ridges and missing teeth.
  EXPECT_EQ(turned.size(), 2u);
  EXPECT_EQ(inAir.size(), 2u);
  EXPECT_GT(ridgeMax, 10.0);
  EXPECT_GT(missing, 100u);
}

TEST(CastFamily, ARidgeStandsBetweenTheBaseAndTheCrownsAndAPalateFillsTheMaxillary) {
  ExamOptions o;
  o.mode = ExamMode::Pair;
  o.variation.ridgeHeight = 7;
  o.variation.baseThickness = 10;
  const ExamLayout l = layoutExam(o);
  for (Jaw jaw : {Jaw::Maxillary, Jaw::Mandible}) {
    SCOPED_TRACE(jawName(jaw));
    const CastModel& c = castOf(l, jaw).cast;
    ASSERT_TRUE(c.ridge.has_value());
    const double up = c.parameters.up, face = c.parameters.faceZ;
    // Under a crown's footprint: plaster down through the ridge and the base, air beyond.
    const Vec2 foot = c.teeth[3].placement.centre;
    for (double depth : {0.5, 3.5, 6.5, 8.0, 16.5})
      EXPECT_EQ(c.materialAt({foot.x, foot.y, face - up * depth}), Material::Plaster) << depth;
    EXPECT_EQ(c.materialAt({foot.x, foot.y, face - up * 17.5}), Material::Air);
    // Beside the ridge but within the base's width: air at ridge level, plaster in the base.
    const Vec2 buccal = foot + c.teeth[3].placement.buccal * (c.ridge->halfWidth + 0.5);
    EXPECT_EQ(c.materialAt({buccal.x, buccal.y, face - up * 3}), Material::Air);
    EXPECT_EQ(c.materialAt({buccal.x, buccal.y, face - up * 12}), Material::Plaster);
    // The arch's inside: the palate on the maxillary, the tongue space open on the mandible.
    const Vec2 inside{0, c.parameters.curve.y0 + 15};
    EXPECT_EQ(c.materialAt({inside.x, inside.y, face - up * 6.5}), jaw == Jaw::Maxillary ? Material::Plaster : Material::Air);
  }
}

TEST(CastFamily, MissingTeethLeaveTheirPlaceAndTheOthersStandWhereTheyWould) {
  ExamOptions full, gap;
  gap.variation.missing = {14, 26};
  const ExamLayout a = layoutExam(full), b = layoutExam(gap);
  const CastModel &ca = castOf(a, Jaw::Maxillary).cast, &cb = castOf(b, Jaw::Maxillary).cast;
  EXPECT_EQ(cb.teeth.size(), 12u);
  for (const ToothModel& t : cb.teeth) {
    EXPECT_NE(t.spec.fdi, 14);
    EXPECT_NE(t.spec.fdi, 26);
    const auto same = std::find_if(ca.teeth.begin(), ca.teeth.end(), [&](const ToothModel& x) { return x.spec.fdi == t.spec.fdi; });
    ASSERT_NE(same, ca.teeth.end());
    EXPECT_LT(norm(same->placement.centre - t.placement.centre), 1e-12) << t.spec.fdi;
  }
  // Where 14 stood there is no plaster above the base face.
  const ToothModel& t14 = *std::find_if(ca.teeth.begin(), ca.teeth.end(), [](const ToothModel& x) { return x.spec.fdi == 14; });
  EXPECT_EQ(cb.materialAt(t14.centre), Material::Air);
  EXPECT_EQ(ca.materialAt(t14.centre), Material::Plaster);
}

TEST(CastFamily, DiastemasCrowdingAndRotationsSetTheContacts) {
  ExamOptions o;
  o.variation.teeth[12].mesialOverlap = -2.5;  // a diastema between 11 and 12
  o.variation.teeth[13].mesialOverlap = 1.2;   // 13 crowds 12
  o.variation.teeth[15].rotationDeg = 25;
  const ExamLayout l = layoutExam(o);  // held: the cast is a reference into it
  const CastModel& c = castOf(l, Jaw::Maxillary).cast;
  auto tooth = [&](int fdi) { return *std::find_if(c.teeth.begin(), c.teeth.end(), [&](const ToothModel& t) { return t.spec.fdi == fdi; }); };
  // Along the line of the centres: the footprints' gap (negative: overlap).
  auto gapBetween = [&](int a, int b) {
    const ToothModel &ta = tooth(a), &tb = tooth(b);
    const Vec2 d = tb.placement.centre - ta.placement.centre;
    const double dist = norm(d);
    double lo = 0, hi = dist;  // where the segment leaves a's footprint, and enters b's
    auto inside = [](const ToothModel& t, Vec2 q) {
      const Vec2 r = q - t.placement.centre;
      const double u = dot(r, t.placement.distal) / (t.spec.mesiodistal / 2), v = dot(r, t.placement.buccal) / (t.spec.vestibulolingual / 2);
      return u * u + v * v <= 1;
    };
    for (int i = 0; i < 60; ++i) {
      const double m = (lo + hi) / 2;
      (inside(ta, ta.placement.centre + d * (m / dist)) ? lo : hi) = m;
    }
    const double leaveA = lo;
    lo = 0, hi = dist;
    for (int i = 0; i < 60; ++i) {
      const double m = (lo + hi) / 2;
      (inside(tb, ta.placement.centre + d * (m / dist)) ? hi : lo) = m;
    }
    return hi - leaveA;
  };
  EXPECT_NEAR(gapBetween(11, 12), 2.5, 1e-6);
  EXPECT_NEAR(gapBetween(12, 13), -1.2, 1e-6);
  EXPECT_NEAR(gapBetween(14, 15), -0.1, 1e-6);  // a rotated crown still touches its neighbour
  const ToothModel& t15 = tooth(15);
  EXPECT_NEAR(std::acos(std::clamp(dot(t15.placement.distal, Parabola::normalized2(c.parameters.curve.tangent(t15.placement.centre.x)) * -1.0), -1.0, 1.0)) * 180 / M_PI,
              25, 1e-6);
}

TEST(CastFamily, TheBoxTurnedOverPutsTheMaxillaryBelowWithItsCrownsUp) {
  ExamOptions o;
  o.mode = ExamMode::Pair;
  o.variation.maxillaryBelow = true;
  const ExamLayout l = layoutExam(o);
  const PlacedCast &up = castOf(l, Jaw::Maxillary), &low = castOf(l, Jaw::Mandible);
  EXPECT_LT(toPatient(up, up.cast.mark.tip).z, toPatient(low, low.cast.mark.tip).z);
  // The maxillary's crowns (towards its tips) now point to +z.
  const ToothModel& t = up.cast.teeth.front();
  EXPECT_GT(toPatient(up, t.tip).z, toPatient(up, t.centre).z);
}

TEST(CastFamily, NeedlesHeldInAirHaveBothEndsInAirAndLeanAboutTheirTips) {
  ExamOptions o;
  o.mode = ExamMode::Pair;
  o.variation.needleMount = NeedleMount::InAir;
  o.variation.needleLeanDeg[0] = 8;
  o.variation.needleLeanAzimuth[0] = 45;
  o.variation.extraMetal = true;
  const ExamLayout l = layoutExam(o);
  const CastModel &up = castOf(l, Jaw::Maxillary).cast, &low = castOf(l, Jaw::Mandible).cast;
  for (const CastModel* c : {&up, &low}) {
    const Cylinder& n = c->mark.needle;
    // Just beyond each end, and along the whole needle just outside it: no plaster.
    for (double t = -0.5; t <= n.length + 0.5; t += 0.25) {
      const Vec3 onAxis = n.base + n.axis * t;
      const Vec3 helper = std::fabs(n.axis.z) < 0.9 ? Vec3{0, 0, 1} : Vec3{1, 0, 0};
      const Vec3 side = normalized(cross(n.axis, helper)) * (n.radius + 0.3);
      EXPECT_NE(c->materialAt(onAxis + side), Material::Plaster) << t;
    }
    EXPECT_EQ(c->otherMetal.size(), 1u);
  }
  // The tips coincide in occlusion (both on the occlusal plane at the same place).
  EXPECT_LT(norm(up.mark.tip - low.mark.tip), 1e-12);
  EXPECT_NEAR(std::acos(std::fabs(up.mark.toTip.z)) * 180 / M_PI, 8, 1e-9);
}

TEST(CastFamily, AnisotropicSlicesAreVoxelisedAtTheirOwnSpacing) {
  ExamOptions o;
  o.jaw = Jaw::Mandible;
  o.spacing = 0.4, o.sliceSpacing = 1.0;
  const ExamLayout l = layoutExam(o);
  const VoxelGrid& g = l.series[0].grid;
  EXPECT_DOUBLE_EQ(g.dz(), 1.0);
  VoxeliseOptions v;
  v.noiseSigma = 0;
  const Volume vol = voxelise(g, l.casts, v);
  EXPECT_DOUBLE_EQ(vol.spacing.z, 1.0);
  EXPECT_DOUBLE_EQ(vol.spacing.x, 0.4);
  // The base's back face, 12 mm from the crowns' face: the slice 1 mm inside it is wholly
  // plaster, the first slice wholly beyond it (its 1 mm thickness) wholly air.
  const PlacedCast& c = l.casts[0];
  const Vec2 foot = c.cast.teeth[5].placement.centre;
  const Vec3 face = c.toPatient.apply({foot.x, foot.y, c.cast.backFaceZ()});
  const int i = static_cast<int>(std::lround((face.x - g.origin.x) / g.spacing));
  const int j = static_cast<int>(std::lround((face.y - g.origin.y) / g.spacing));
  const int inside = static_cast<int>(std::lround((face.z + 1.0 - g.origin.z) / g.dz()));
  const int beyond = static_cast<int>(std::floor((face.z - g.dz() / 2 - g.origin.z) / g.dz()));
  ASSERT_GE(beyond, 0);
  ASSERT_LT(inside, g.size[2]);
  EXPECT_GT(vol.at(i, j, inside), 1500);
  EXPECT_LT(vol.at(i, j, beyond), -900);
}

TEST(CastFamily, VariationsOutOfRangeAreUsageErrors) {
  auto refused = [](auto change) {
    ExamOptions o;
    change(o);
    try {
      o.validate();
    } catch (const Error& e) {
      return e.kind() == ErrorKind::Usage;
    }
    return false;
  };
  EXPECT_TRUE(refused([](ExamOptions& o) { o.variation.ridgeHeight = 13; }));
  EXPECT_TRUE(refused([](ExamOptions& o) { o.variation.baseThickness = 7; }));
  EXPECT_TRUE(refused([](ExamOptions& o) { o.variation.needleLeanDeg[1] = 11; }));
  EXPECT_TRUE(refused([](ExamOptions& o) { o.variation.missing = {19}; }));
  EXPECT_TRUE(refused([](ExamOptions& o) { o.sliceSpacing = 2.5; }));
  EXPECT_TRUE(refused([](ExamOptions& o) { o.variation.teeth[21].tipBuccolingualDeg = -10.5; }));
  EXPECT_TRUE(refused([](ExamOptions& o) { o.variation.thirdMolars = {17}; }));
  EXPECT_TRUE(refused([](ExamOptions& o) { o.variation.deciduous = {56}; }));
  EXPECT_TRUE(refused([](ExamOptions& o) { o.variation.baseForm = BaseForm::Trimmed, o.variation.baseEdge = 7; }));
  EXPECT_TRUE(refused([](ExamOptions& o) { o.variation.baseForm = BaseForm::Rounded, o.variation.baseEdge = 0; }));
  EXPECT_TRUE(refused([](ExamOptions& o) { o.variation.metalStreakHu = 2000; }));
  EXPECT_FALSE(refused([](ExamOptions& o) { o.variation.missing = {18, 54}; }));
}

}  // namespace
}  // namespace divitor::phantom
