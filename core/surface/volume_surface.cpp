#include "core/surface/volume_surface.h"

#include <algorithm>
#include <chrono>

#include "core/contour/automatic_threshold.h"
#include "core/error/error.h"

namespace divitor::surface {

VolumeSurface surfaceFromVolume(const Volume& volume, const VolumeSurfaceOptions& options) {
  using Clock = std::chrono::steady_clock;
  VolumeSurface out;
  contour::SliceContourOptions co = options.contours;
  StackSurfaceOptions so = options.surface;
  if (options.threads > 0) co.threads = so.threads = options.threads;
  const double px = std::min(volume.spacing.x, volume.spacing.y);
  const DivisionOptions defaults;
  if (so.division.chordSpacing == defaults.chordSpacing) so.division.chordSpacing = px;
  if (so.division.lineSpacing == defaults.lineSpacing) so.division.lineSpacing = px;

  const auto t0 = Clock::now();
  const contour::SliceContours sc = contour::sliceContours(volume, co);
  if (!so.faceOffset) {
    // The grey levels of air and material for the face heights: the histogram's peaks
    // around the iso value; without two such peaks the faces stay on the layers.
    try {
      const contour::HistogramPeaks peaks = contour::histogramPeaks(volume);
      const GreyLevels levels{peaks.air, peaks.material, sc.isoValue};
      if (levels.air < levels.iso && levels.iso < levels.material)
        so.faceOffset = [&volume, levels](const contour::Region& region, double z, int direction) {
          return faceEstimate(volume, levels, region, z, direction);
        };
    } catch (const Error&) {
    }
  }
  const auto t1 = Clock::now();
  StackSurface s = surfaceFromContours(sc.container, so);
  const auto t2 = Clock::now();
  out.isoValue = sc.isoValue;
  out.faceSlices = sc.faceSlices.size();
  out.stats = s.stats;
  out.contourSeconds = std::chrono::duration<double>(t1 - t0).count();
  out.surfaceSeconds = std::chrono::duration<double>(t2 - t1).count();
  // Container frame (i·sx, j·sy, k·sz) to patient space.
  for (Vec3& v : s.mesh.vertices)
    v = volume.origin + volume.axes[0] * v.x + volume.axes[1] * v.y + volume.axes[2] * v.z;
  // A left-handed voxel frame mirrors the surface: turn the faces back outward.
  const Mat3 frame{{volume.axes[0].x, volume.axes[1].x, volume.axes[2].x, volume.axes[0].y, volume.axes[1].y,
                    volume.axes[2].y, volume.axes[0].z, volume.axes[1].z, volume.axes[2].z}};
  if (frame.determinant() < 0)
    for (Triangle& t : s.mesh.triangles) std::swap(t[1], t[2]);
  out.mesh = std::move(s.mesh);
  return out;
}

}  // namespace divitor::surface
