// End to end: phantom CT series → segmentTeeth (tooth_segmentation.h) → measureArch,
// judged by ground-truth.json: the segmentation's error and the measurements' together.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <tuple>
#include <nlohmann/json.hpp>

#include "core/dicom/series.h"
#include "core/ortho/measurements.h"
#include "core/ortho/tooth_segmentation.h"
#include "core/phantom/phantom_writer.h"
#include "tests/testing/testing.h"

namespace divitor::ortho {
namespace {

using nlohmann::json;

Vec3 vec(const json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

struct Worst {
  double md = 0, vl = 0, height = 0;
};

struct Segmented {
  json cast;  // the ground truth's cast
  ArchMeasurements measurements;
};

Segmented segmentPhantom(phantom::Jaw jaw, double tiltX, double tiltY, uint64_t seed = 1) {
  testing::TempDir dir("divitor-measure-e2e");
  phantom::PhantomRequest request;
  request.exam.jaw = jaw;
  request.exam.seed = seed;
  request.exam.tiltX = tiltX;
  request.exam.tiltY = tiltY;
  request.surfaceSpacing = 2;  // the true surface is not used here
  request.out = dir.path();
  phantom::writePhantom(request);
  const Volume volume =
      dicom::loadVolume(dicom::assembleSeries(dicom::collectFiles({dir.path() / phantom::jawName(jaw)})));
  std::ifstream in(dir.path() / "ground-truth.json");
  Segmented out;
  out.cast = json::parse(in)["casts"][0];
  const batch::Arch arch = jaw == phantom::Jaw::Maxillary ? batch::Arch::Maxillary : batch::Arch::Mandible;
  const TeethResult teeth = segmentTeeth(volume, arch, {});
  EXPECT_EQ(teeth.teeth.size(), 14u);
  MeasureOptions options;
  options.frame = MeasureFrame::GumLine;  // the analytic truth is parallel to the phantom's base
  out.measurements = measureArch(teeth.teeth, arch, options);
  return out;
}

// Every tooth's widths and crown height within `tolerance` of the truth (the goal
// is 0.3 mm), the cross-arch widths within 0.3 mm, the right canine's cusp tip within
// tipTolerance of its true place.
void endToEnd(phantom::Jaw jaw, double tiltX, double tiltY, double tolerance, double tipTolerance = 0.3,
              uint64_t seed = 1) {
  const Segmented seg = segmentPhantom(jaw, tiltX, tiltY, seed);
  const json& cast = seg.cast;
  const ArchMeasurements& m = seg.measurements;
  Worst w;
  for (const json& t : cast["teeth"]) {
    const int fdi = t["fdi"].get<int>();
    SCOPED_TRACE("tooth " + std::to_string(fdi));
    const Measurement* md = m.find("mesiodistal-width", fdi);
    const Measurement* vl = m.find("vestibulolingual-width", fdi);
    const Measurement* ch = m.find("crown-height", fdi);
    ASSERT_TRUE(md && vl && ch && md->value && vl->value && ch->value);
    EXPECT_NEAR(*md->value, t["mesiodistalWidth"].get<double>(), tolerance);
    EXPECT_NEAR(*vl->value, t["vestibulolingualWidth"].get<double>(), tolerance);
    EXPECT_NEAR(*ch->value, t["crownHeight"].get<double>(), tolerance);
    w.md = std::max(w.md, std::fabs(*md->value - t["mesiodistalWidth"].get<double>()));
    w.vl = std::max(w.vl, std::fabs(*vl->value - t["vestibulolingualWidth"].get<double>()));
    w.height = std::max(w.height, std::fabs(*ch->value - t["crownHeight"].get<double>()));
  }
  const json& lm = cast["landmarks"];
  const Measurement* icw = m.find("inter-canine-width");
  const Measurement* imw = m.find("inter-molar-width");
  ASSERT_TRUE(icw && imw && icw->value && imw->value);
  EXPECT_NEAR(*icw->value, lm["interCanineWidth"].get<double>(), 0.3);
  EXPECT_NEAR(*imw->value, lm["interMolarWidth"].get<double>(), 0.3);
  const std::string right = jaw == phantom::Jaw::Maxillary ? "13" : "43";
  const double tipError = norm(icw->landmarks[0].position - vec(lm["canineCuspTips"][right]));
  EXPECT_LT(tipError, tipTolerance);
  std::printf("seed %d %s tilt (%g, %g) segmented: max error MD %.3f, VL %.3f, crown height %.3f mm; inter-canine %.3f (truth "
              "%.3f), inter-molar %.3f (truth %.3f); canine tip off by %.3f\n",
              static_cast<int>(seed), phantom::jawName(jaw), tiltX, tiltY, w.md, w.vl, w.height, *icw->value, lm["interCanineWidth"].get<double>(),
              *imw->value, lm["interMolarWidth"].get<double>(), tipError);
}

// The crowns of a tilted cast keep their width down to the gum: neither the base fused to
// the lowest crown slices nor the face slice's pixel outline widens them (each did by
// 0.13-0.2 mm, well inside the 0.3 mm goal, so the goal alone would not notice).
TEST(MeasurementsOfSegmentedTeeth, TiltedCrownsDoNotFlareAtTheGum) {
  const Segmented seg = segmentPhantom(phantom::Jaw::Maxillary, 2, -1);
  for (const json& t : seg.cast["teeth"]) {
    const int fdi = t["fdi"].get<int>();
    const Measurement* vl = seg.measurements.find("vestibulolingual-width", fdi);
    ASSERT_TRUE(vl && vl->value) << fdi;
    EXPECT_NEAR(*vl->value, t["vestibulolingualWidth"].get<double>(), 0.1) << "tooth " << fdi;
  }
}

// The worst |error(truth tooth, its landmarks)| over the arch, each within tolerance.
double worstToothError(const Segmented& seg, const std::function<double(const json&, const ToothLandmarks&)>& error,
                       double tolerance) {
  double worst = 0;
  for (const json& t : seg.cast["teeth"]) {
    const int fdi = t["fdi"].get<int>();
    const ToothLandmarks* l = seg.measurements.tooth(fdi);
    if (!l) {
      ADD_FAILURE() << "tooth " << fdi << " not measured";
      continue;
    }
    const double e = error(t, *l);
    EXPECT_NEAR(e, 0, tolerance) << "tooth " << fdi;
    worst = std::max(worst, std::fabs(e));
  }
  return worst;
}

// The gingival cut lies at the gum line (the base's face beside the tooth), not half a
// slice into the base where the crown's own grey values would put it.
TEST(MeasurementsOfSegmentedTeeth, TheCervicalCutIsAtTheGumLine) {
  // Measured 0.021 mm worst on the tilted maxillary, 0.033 on the mandible; 0.17 with the
  // face read as the median of the ring around the tooth (taken where the ring is
  // fullest, not at the tooth, on a sloping face), 0.39 with the cut placed from the
  // crown's own grey values.
  for (const auto& [jaw, tiltX, tiltY] : {std::tuple{phantom::Jaw::Maxillary, 2.0, -1.0}, std::tuple{phantom::Jaw::Mandible, 0.0, 0.0},
                                         std::tuple{phantom::Jaw::Mandible, -3.0, 2.0}}) {
    SCOPED_TRACE(phantom::jawName(jaw));
    const double worst = worstToothError(
        segmentPhantom(jaw, tiltX, tiltY),
        [](const json& t, const ToothLandmarks& l) {
          const Vec3 crown = vec(t["crownDirection"]);
          return dot(l.cervicalPoint, crown) - (dot(vec(t["tip"]), crown) - t["crownHeight"].get<double>());
        },
        0.08);
    std::printf("%s tilt (%g, %g): cervical cut within %.3f mm of the gum line\n", phantom::jawName(jaw), tiltX, tiltY, worst);
  }
}

// The crowns reach their tips: a cusp ends in a dome between two slices, which a flat cap
// cut off by up to 0.22 mm (face_offset.h's summit), and the slice beyond the tip must
// keep its grey values for the summit to be seen.
TEST(MeasurementsOfSegmentedTeeth, CrownsReachTheirTips) {
  for (const auto& [jaw, tiltX, tiltY] : {std::tuple{phantom::Jaw::Maxillary, 2.0, -1.0}, std::tuple{phantom::Jaw::Mandible, 0.0, 0.0}}) {
    SCOPED_TRACE(phantom::jawName(jaw));
    const double worst = worstToothError(
        segmentPhantom(jaw, tiltX, tiltY),
        [](const json& t, const ToothLandmarks& l) { return dot(l.highestPoint - vec(t["tip"]), vec(t["crownDirection"])); },
        0.08);
    std::printf("%s tilt (%g, %g): crown tips within %.3f mm of the true tips\n", phantom::jawName(jaw), tiltX, tiltY, worst);
  }
}

// Tilted casts: the contact planes tilt with the teeth (square to the gum plane, not to the
// slices); square to the slices the tilted maxillary's worst mesiodistal error was 0.30 mm.
TEST(MeasurementsOfSegmentedTeeth, TiltedMaxillaryPhantomMatchesGroundTruth) { endToEnd(phantom::Jaw::Maxillary, 2, -1, 0.25); }
// A known limit: a cusp tip's place on a dome is ill-conditioned (0.35 mm beside the apex
// of a canine's dome, radius about 2.6 mm, the surface is 0.024 mm lower), and through 0.4 mm
// slices tilted by 3.6° the canine's tip lands up to 0.36 mm off (seeds 1-5; at most 0.26 at
// 2.2°); the inter-canine width stays within 0.25 mm.
TEST(MeasurementsOfSegmentedTeeth, TiltedMandiblePhantomMatchesGroundTruth) { endToEnd(phantom::Jaw::Mandible, -3, 2, 0.3, 0.45); }
TEST(MeasurementsOfSegmentedTeeth, MandiblePhantomMatchesGroundTruth) { endToEnd(phantom::Jaw::Mandible, 0, 0, 0.3); }
// Other casts (tooth sizes, bubbles, noise): the goal holds on each (worst 0.25 mm measured).
TEST(MeasurementsOfSegmentedTeeth, OtherSeedsMatchGroundTruth) {
  for (uint64_t seed = 2; seed <= 5; ++seed) {
    endToEnd(phantom::Jaw::Mandible, 0, 0, 0.3, 0.3, seed);
    endToEnd(phantom::Jaw::Maxillary, 2, -1, 0.3, 0.3, seed);
    endToEnd(phantom::Jaw::Mandible, -3, 2, 0.3, 0.45, seed);
  }
}

}  // namespace
}  // namespace divitor::ortho
