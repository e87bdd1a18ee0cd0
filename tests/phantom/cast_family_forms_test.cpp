// The cast family's dentition, base forms and metal streaks (core/phantom/cast_variation.h):
// tipped crowns carry their ground truth with them, third molars and deciduous teeth take
// their places with their tables' sizes, each base form's solid and its true surface agree,
// and the streaks are the documented zero-mean line profiles through the metal.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "core/phantom/cast_variation.h"
#include "core/phantom/exam_layout.h"
#include "core/phantom/metal_streaks.h"
#include "core/phantom/random_stream.h"
#include "core/phantom/true_surface.h"
#include "core/phantom/voxeliser.h"

namespace divitor::phantom {
namespace {

const ToothModel* toothOf(const CastModel& c, int fdi) {
  for (const ToothModel& t : c.teeth)
    if (t.spec.fdi == fdi) return &t;
  return nullptr;
}

CastModel castWith(const CastVariation& v, Jaw jaw = Jaw::Maxillary) {
  ExamOptions o;
  o.mode = ExamMode::Pair;
  o.variation = v;
  o.validate();
  return layoutExam(o).cast(jaw)->cast;
}

TEST(CastFamilyForms, ATippedCrownCarriesItsTruthAboutTheGumLine) {
  for (const auto& [md, bl] : {std::pair{8.0, 0.0}, std::pair{0.0, -7.0}, std::pair{-10.0, 10.0}}) {
    CastVariation v;
    v.teeth[11].tipMesiodistalDeg = md;
    v.teeth[11].tipBuccolingualDeg = bl;
    v.teeth[11].mesialOverlap = 0.1;
    const CastModel upright = castWith({}), tipped = castWith(v);
    const ToothModel &a = *toothOf(upright, 11), &b = *toothOf(tipped, 11);
    const double deg = M_PI / 180;
    // The axis turns by the composed angle; the crown keeps its widths and height.
    EXPECT_NEAR(dot(a.crownDirection, b.crownDirection), std::cos(md * deg) * std::cos(bl * deg), 1e-12);
    EXPECT_NEAR(dot(b.crownDirection, b.distalDirection), 0, 1e-12);
    EXPECT_NEAR(norm(b.distalContact - b.mesialContact), b.spec.mesiodistal, 1e-9);
    EXPECT_DOUBLE_EQ(b.spec.crownHeight, a.spec.crownHeight);
    // A positive mesiodistal tip moves the tip distally, a positive buccolingual one buccally.
    const Vec3 moved = b.tip - a.tip;
    EXPECT_GT(dot(moved, a.distalDirection) * md, -1e-9);
    EXPECT_GT(dot(moved, a.buccalDirection) * bl, -1e-9);
    // The truth's points are on the tipped solid: plaster just inside the tip along the
    // tipped axis, air just beyond it; the gum-line pivot stays where it was.
    EXPECT_EQ(tipped.materialAt(b.tip - b.crownDirection * 0.05), Material::Plaster);
    EXPECT_EQ(tipped.materialAt(b.tip + b.crownDirection * 0.05), Material::Air);
    const Vec3 gum{a.placement.centre.x, a.placement.centre.y, a.faceZ};
    EXPECT_EQ(tipped.materialAt(gum + a.crownDirection * 0.3), Material::Plaster);
    // The column's rim stays in the plaster all round the footprint at the face.
    for (int k = 0; k < 32; ++k) {
      const double t = 2 * M_PI * k / 32;
      const Vec2 rim = b.placement.centre + b.placement.distal * (0.95 * b.spec.mesiodistal / 2 * std::cos(t)) +
                       b.placement.buccal * (0.95 * b.spec.vestibulolingual / 2 * std::sin(t));
      EXPECT_EQ(tipped.materialAt({rim.x, rim.y, b.faceZ + 0.02 * b.up}), Material::Plaster) << k;
    }
  }
}

TEST(CastFamilyForms, ThirdMolarsStandBehindTheSecondMolarsWithTheirTableSizes) {
  CastVariation v;
  v.thirdMolars = {18, 28, 38, 48};
  for (Jaw jaw : {Jaw::Maxillary, Jaw::Mandible}) {
    const CastModel c = castWith(v, jaw);
    EXPECT_EQ(c.teeth.size(), 16u);
    const int q = jaw == Jaw::Maxillary ? 1 : 4;
    for (int quadrant : {q, jaw == Jaw::Maxillary ? 2 : 3}) {
      const ToothModel* third = toothOf(c, quadrant * 10 + 8);
      const ToothModel* second = toothOf(c, quadrant * 10 + 7);
      ASSERT_TRUE(third && second);
      EXPECT_EQ(third->spec.type, ToothType::ThirdMolar);
      EXPECT_STREQ(toothTypeName(third->spec.type), "third-molar");
      EXPECT_NEAR(third->spec.mesiodistal, jaw == Jaw::Maxillary ? 8.5 : 10.0, 0.2 + 1e-12);
      EXPECT_NEAR(third->spec.vestibulolingual, jaw == Jaw::Maxillary ? 10.0 : 9.5, 0.2 + 1e-12);
      EXPECT_TRUE(third->mesiobuccalCuspTip.has_value());
      // Distal of the second molar along the arch, touching it (the contacts meet).
      EXPECT_GT(std::fabs(third->placement.centre.x), std::fabs(second->placement.centre.x));
      EXPECT_LT(norm(third->mesialContact - second->distalContact), 1.0);
    }
    // The reference mark stands behind every crown, the base reaches behind it.
    for (const ToothModel& t : c.teeth) EXPECT_LT(t.placement.centre.y, c.mark.tip.y);
  }
}

TEST(CastFamilyForms, DeciduousTeethTakeTheirSuccessorsPlacesWithBlacksSizes) {
  CastVariation v;
  v.deciduous = {53, 54, 55, 63, 64, 65, 71, 72};
  v.missing = {14};  // an empty place stays empty whatever the dentition
  const CastModel upper = castWith(v, Jaw::Maxillary), lower = castWith(v, Jaw::Mandible);
  EXPECT_EQ(toothOf(upper, 13), nullptr);
  EXPECT_EQ(toothOf(upper, 54), nullptr);
  EXPECT_EQ(toothOf(upper, 14), nullptr);
  const ToothModel* c53 = toothOf(upper, 53);
  ASSERT_NE(c53, nullptr);
  EXPECT_TRUE(c53->spec.deciduous);
  EXPECT_STREQ(toothTypeName(c53->spec.type, c53->spec.deciduous), "deciduous-canine");
  EXPECT_NEAR(c53->spec.mesiodistal, 7.0, 0.2 + 1e-12);
  const ToothModel* m65 = toothOf(upper, 65);
  ASSERT_NE(m65, nullptr);
  EXPECT_STREQ(toothTypeName(m65->spec.type, true), "deciduous-second-molar");
  EXPECT_NEAR(m65->spec.vestibulolingual, 10.0, 0.2 + 1e-12);
  EXPECT_TRUE(m65->mesiobuccalCuspTip.has_value());
  const ToothModel* i71 = toothOf(lower, 71);
  ASSERT_NE(i71, nullptr);
  EXPECT_NEAR(i71->spec.mesiodistal, 4.2, 0.2 + 1e-12);
  EXPECT_EQ(toothOf(lower, 31), nullptr);
  EXPECT_NE(toothOf(lower, 33), nullptr);  // not listed: permanent
  EXPECT_EQ(upper.teeth.size(), 13u);
  EXPECT_TRUE(isMaxillaryFdi(65) && !isMaxillaryFdi(71) && isDeciduousFdi(85) && !isDeciduousFdi(48));
}

// The base of each form: its true-surface samples lie on its solid's boundary, its bound
// never exceeds the distance to them, and the form took plaster where it says.
TEST(CastFamilyForms, EachBaseFormsSolidAndSurfaceAgree) {
  for (BaseForm form : {BaseForm::Flat, BaseForm::Trimmed, BaseForm::Rounded, BaseForm::Chamfered}) {
    CastVariation v;
    v.baseForm = form;
    v.baseEdge = form == BaseForm::Trimmed ? 5.0 : form == BaseForm::Flat ? 0.0 : 2.5;
    for (Jaw jaw : {Jaw::Maxillary, Jaw::Mandible}) {
      const CastModel c = castWith(v, jaw);
      const ArchBand& base = c.base;
      std::vector<SurfacePoint> samples;
      sampleSurface(Solid{base}, 0.4, samples);
      ASSERT_GT(samples.size(), 1000u);
      double worst = 0;
      for (const SurfacePoint& s : samples) worst = std::max(worst, std::fabs(bound(base, s.position)));
      EXPECT_LT(worst, 1e-5) << baseFormName(form);  // the offset outlines' own rounding
      // Points near the base: |bound| <= the distance to the nearest sample (+ the
      // samples' spacing, within which the true surface lies), and its sign is the side.
      RandomStream r(7, "forms");
      const Box3 b = box(Solid{base});
      for (int n = 0; n < 300; ++n) {
        const Vec3 p{r.uniform(b.lo.x - 2, b.hi.x + 2), r.uniform(b.lo.y - 2, b.hi.y + 2), r.uniform(b.lo.z - 2, b.hi.z + 2)};
        double nearest = std::numeric_limits<double>::infinity();
        for (const SurfacePoint& s : samples) nearest = std::min(nearest, norm(s.position - p));
        EXPECT_LE(std::fabs(bound(base, p)), nearest + 1e-6) << baseFormName(form) << " at " << p.x << "," << p.y << "," << p.z;
      }
      // Where the form cut: the back edge's corner (rounded, chamfered) or the back
      // corner of the outline (trimmed) is air, as it is plaster on the flat base.
      const double back = c.backFaceZ(), in = c.parameters.up > 0 ? 0.2 : -0.2;
      const Parabola& curve = base.curve;
      const Vec2 end = curve.at(curve.xEnd);
      const Vec2 edge = curve.at(0) + Vec2{0, -1} * (base.halfWidth - 0.2);  // the front's rim
      const bool cutEdge = form == BaseForm::Rounded || form == BaseForm::Chamfered;
      EXPECT_EQ(bound(base, {edge.x, edge.y, back + in}) < 0, !cutEdge) << baseFormName(form);
      const Vec2 corner{end.x + base.halfWidth - 0.5, end.y - 0.2};
      EXPECT_EQ(bound(base, {corner.x, corner.y, (base.zLow + base.zHigh) / 2}) < 0, form != BaseForm::Trimmed)
          << baseFormName(form);
    }
  }
}

TEST(CastFamilyForms, MetalStreaksAreZeroMeanLinesThroughTheMetal) {
  CastVariation v;
  v.metalStreakHu = 500;
  v.metalStreakCount = 3;
  v.extraMetal = true;
  ExamOptions o;
  o.jaw = Jaw::Maxillary;
  o.variation = v;
  const ExamLayout l = layoutExam(o);
  const VoxelGrid& g = l.series[0].grid;
  // A slice through the needle and the screw: three lines through each, and the dark one
  // joining them.
  const PlacedCast& pc = l.casts[0];
  const Vec3 screw = pc.toPatient.apply((box(pc.cast.otherMetal[0]).lo + box(pc.cast.otherMetal[0]).hi) * 0.5);
  // 1 mm from the screw's middle towards the face: the needle's end is at the middle.
  const int k = static_cast<int>(std::lround((screw.z - 1.0 - g.origin.z) / g.dz()));
  const std::vector<StreakLine> lines = metalStreakLines(g, k, l.casts, o.seed);
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_DOUBLE_EQ(lines[0].amplitude, 500);
  EXPECT_DOUBLE_EQ(lines[1].amplitude, -500);
  EXPECT_DOUBLE_EQ(lines[6].amplitude, -500);
  EXPECT_NEAR(norm(lines[3].point - Vec2{screw.x, screw.y}), 0, 1e-6);
  // One line alone: its peak on the line, nothing 4 widths away, zero sum across it.
  std::vector<float> slice(static_cast<size_t>(g.size[0]) * static_cast<size_t>(g.size[1]), 0.f);
  const StreakLine line{{g.origin.x + 100.3 * g.spacing, g.origin.y}, {0, 1}, 400, 0.6};
  addMetalStreaks(slice, g, {line});
  const size_t row = 50 * static_cast<size_t>(g.size[0]);
  double sum = 0, peak = 0;
  for (int i = 0; i < g.size[0]; ++i) {
    sum += slice[row + static_cast<size_t>(i)];
    peak = std::max(peak, static_cast<double>(slice[row + static_cast<size_t>(i)]));
  }
  EXPECT_GT(peak, 400 * std::exp(-0.25));  // the nearest pixel centre is 0.3 px off the line
  EXPECT_NEAR(sum * g.spacing, 0, 0.02 * 400 * line.width);
  EXPECT_EQ(slice[row + 90], 0.f);
  // The default scan has none: the classic phantom's voxels are unchanged.
  EXPECT_TRUE(metalStreakLines(g, k, layoutExam(ExamOptions{}).casts, 1).empty());
}

TEST(CastFamilyForms, EveryVarietyFitsItsFieldOfViewAndDrawsTheNewParametersInRange) {
  size_t tipped = 0, third = 0, mixed = 0, streaks = 0;
  std::set<BaseForm> forms;
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    const Variety v = drawVariety(seed);
    ExamOptions o = varietyExam(v);
    EXPECT_NO_THROW(layoutExam(o)) << "seed " << seed;
    for (const auto& [fdi, t] : v.cast.teeth) tipped += t.tipMesiodistalDeg != 0;
    third += !v.cast.thirdMolars.empty();
    mixed += !v.cast.deciduous.empty();
    EXPECT_FALSE(!v.cast.thirdMolars.empty() && !v.cast.deciduous.empty()) << seed;
    streaks += v.cast.metalStreakHu > 0;
    forms.insert(v.cast.baseForm);
  }
  EXPECT_EQ(forms.size(), 4u);
  EXPECT_GT(third, 20u);
  EXPECT_GT(mixed, 10u);
  EXPECT_GT(streaks, 50u);
  EXPECT_GT(tipped, 1000u);
}

}  // namespace
}  // namespace divitor::phantom
