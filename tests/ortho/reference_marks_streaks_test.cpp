// Reference marks and occlusion under strong metal streaks (core/phantom/metal_streaks.h):
// cast-family exams voxelised in memory with their streaks raised to 300-1000 HU, the
// strengths of a steel needle in CT. Bright lines over plaster pass the metal threshold and
// dark ones cut the needle below it, so these exams test the streak-aware segmentation
// (metal standing in air, grown to the needle's edge level) and the symmetric section
// centres (docs/algorithms.md, "Occlusion correction").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/ortho/occlusion.h"
#include "core/ortho/reference_marks.h"
#include "core/phantom/exam_layout.h"
#include "core/phantom/voxeliser.h"

namespace divitor::ortho {
namespace {

struct StreakCase {
  uint64_t seed;
  double hu;
  int count;
};

// Seeds 3 (needles in the base, 7 lines), 4 (in air, a box screw, 6 lines: the dark line
// between screw and needle) and 9 (in the base, a screw, 1.2 mm slices), each at three
// strengths.
TEST(MarksUnderStreaks, FoundAndWithinTheirTipsAcrossStrengthsAndSeeds) {
  double worstTip = 0, worstMm = 0, worstDeg = 0;
  std::string worstCase;
  for (const uint64_t seed : {3u, 4u, 9u})
    for (const double hu : {300.0, 600.0, 1000.0}) {
      const phantom::Variety v = phantom::drawVariety(seed);
      phantom::ExamOptions e = phantom::varietyExam(v);
      e.variation.metalStreakHu = hu;
      e.variation.metalStreakCount = v.cast.metalStreakCount > 0 ? v.cast.metalStreakCount : 4;
      const std::string name = "variety " + std::to_string(seed) + " at " + std::to_string(static_cast<int>(hu)) + " HU x " +
                               std::to_string(e.variation.metalStreakCount);
      SCOPED_TRACE(name);
      const phantom::ExamLayout layout = phantom::layoutExam(e);
      phantom::VoxeliseOptions vox;
      vox.noiseSigma = v.scan.noiseHu, vox.seed = v.seed, vox.threads = 2;
      std::vector<NeedleMark> marks;
      std::vector<Vec3> truth;
      for (const phantom::SeriesPlan& plan : layout.series) {
        vox.noiseLabel = plan.folder;
        const Volume volume = phantom::voxelise(plan.grid, layout.casts, vox);
        const bool upper = plan.folder == "maxillary";
        const phantom::PlacedCast* cast = layout.cast(upper ? phantom::Jaw::Maxillary : phantom::Jaw::Mandible);
        truth.push_back(cast->toPatient.apply(cast->cast.mark.tip));
        ASSERT_NO_THROW(marks.push_back(
            detectReferenceMarks(volume, upper ? batch::Arch::Maxillary : batch::Arch::Mandible, plan.folder)[0]));
      }
      for (size_t m = 0; m < 2; ++m) {
        const double tip = norm(marks[m].tip - truth[m]);
        EXPECT_LT(tip, 0.25) << (m == 0 ? "maxillary" : "mandible");
        worstTip = std::max(worstTip, tip);
      }
      const OcclusionCorrection o = computeOcclusion(marks[0], marks[1], "exam");
      const Vec3 trueVector = truth[0] - truth[1];
      const double mm = norm(o.errorVector - trueVector);
      const double deg = std::acos(std::min(1.0, dot(normalized(o.errorVector), normalized(trueVector)))) * 180 / M_PI;
      std::printf("%s: mark vector %.3f mm, %.3f deg from the truth\n", name.c_str(), mm, deg);
      if (deg > worstDeg) worstDeg = deg, worstCase = name;
      worstMm = std::max(worstMm, mm);
    }
  std::printf("streak sweep worst: tip %.3f mm; mark vector %.3f mm, %.3f deg (%s)\n", worstTip, worstMm, worstDeg,
              worstCase.c_str());
}

}  // namespace
}  // namespace divitor::ortho
