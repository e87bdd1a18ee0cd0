// divitor occlude --maxillary DIR --mandible DIR [-o OUT.stl]: finds the needle marks of
// both series, computes the occlusion correction (core/ortho) and, with -o, reconstructs
// both arches and writes them in occlusion as one model.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "core/dicom/series.h"
#include "core/error/error.h"
#include "core/mesh/stl.h"
#include "core/ortho/occlusion.h"
#include "core/ortho/reference_marks.h"
#include "core/surface/volume_surface.h"

namespace divitor::cli {

namespace {

const char* kUsage =
    "usage: divitor occlude --maxillary DIR --mandible DIR [-o OUT.stl] [options]\n"
    "\n"
    "Finds the metal needle mark of each series (the maxillary's tip pointing down, the\n"
    "mandible's up), prints the marks, the occlusal distance dist_Z, the error vector\n"
    "V_err = tip_maxillary - tip_mandible, the rotation R and the bed slope; with -o it\n"
    "reconstructs both arches and writes them in occlusion (the maxillary's patient frame\n"
    "with the bed slope removed) as one binary STL.\n"
    "\n"
    "  -o, --out OUT.stl        the occluded combined model\n"
    "  --threshold HU           surface threshold (default: from the histogram)\n"
    "  --metal HU               metal threshold for the marks (default 2500)\n"
    "  --threads N              threads (default: all cores)\n";

Volume loadSeries(const std::string& dir, int threads) {
  const auto series = dicom::assembleSeries(dicom::collectFiles({dir}));
  if (!series.ok()) throwBadInput(dir, "the series cannot be assembled:\n" + series.errorSummary());
  return dicom::loadVolume(series, threads > 0 ? threads : 2);
}

void printMark(const char* name, const ortho::NeedleMark& m) {
  std::printf("%s mark: slice %d (%.3f), column %.3f, row %.3f; tip (%.3f, %.3f, %.3f) mm; length %.2f mm\n", name,
              m.tipSlice(), m.sliceIndex, m.column, m.row, m.tip.x, m.tip.y, m.tip.z, m.lengthMm);
}

int runOcclude(const std::vector<std::string>& argv) {
  const Args args(argv, {"maxillary", "mandible", "out", "threshold", "metal", "threads"}, {"help"});
  if (args.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (!args.positionals().empty()) throwUsage("occlude: unexpected argument " + args.positionals()[0] + "\n" + kUsage);
  const std::string upperDir = args.required("maxillary"), lowerDir = args.required("mandible");
  const int threads = args.integer("threads", 0);
  if (threads < 0 || threads > 256) throwUsage("option --threads must be 0..256");
  ortho::MarkDetectionOptions marks;
  marks.metalThresholdHu = args.number("metal", marks.metalThresholdHu);

  const Volume upper = loadSeries(upperDir, threads), lower = loadSeries(lowerDir, threads);
  const ortho::NeedleMark mu = ortho::detectReferenceMarks(upper, batch::Arch::Maxillary, upperDir, marks).at(0);
  const ortho::NeedleMark ml = ortho::detectReferenceMarks(lower, batch::Arch::Mandible, lowerDir, marks).at(0);
  printMark("maxillary", mu);
  printMark("mandible", ml);
  const ortho::OcclusionCorrection c = ortho::computeOcclusion(mu, ml, upperDir + " + " + lowerDir);
  std::printf("dist_Z: %.3f mm\n", c.distZ);
  std::printf("V_err: (%.4f, %.4f, %.4f) mm, |V_err| %.3f mm\n", c.errorVector.x, c.errorVector.y, c.errorVector.z,
              norm(c.errorVector));
  for (int r = 0; r < 3; ++r)
    std::printf("R row %c: %+.6f %+.6f %+.6f\n", "XYZ"[r], c.rotation(r, 0), c.rotation(r, 1), c.rotation(r, 2));
  std::printf("det R: %.9f\n", c.rotation.determinant());
  std::printf("bed slope: %.4f deg (tilt x %.4f, tilt y %.4f)\n", c.slopeDeg, c.tiltXDeg, c.tiltYDeg);
  std::printf("T_mand translation: (0, 0, %.4f) mm\n", c.mandible.translationPart().z);

  if (const auto out = args.value("out")) {
    surface::VolumeSurfaceOptions options;
    if (args.value("threshold")) options.contours.thresholdHu = args.number("threshold", 0);
    options.threads = threads;
    const Mesh upperMesh = surface::surfaceFromVolume(upper, options).mesh;
    const Mesh lowerMesh = surface::surfaceFromVolume(lower, options).mesh;
    const Mesh model = ortho::occludedModel(upperMesh, lowerMesh, c);
    writeStl(model, *out);
    std::printf("wrote: %s (%zu triangles)\n", out->c_str(), model.triangles.size());
  }
  return 0;
}

}  // namespace

const Registration reg{"occlude", "needle marks, occlusion correction and the occluded model of a pair", runOcclude};

}  // namespace divitor::cli
