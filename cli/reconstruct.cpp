// divitor reconstruct SERIES_DIR -o OUT.stl: the closed surface of a CT series by
// adaptive triangulation between slice contours (core/contour, core/surface).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "core/dicom/series.h"
#include "core/error/error.h"
#include "core/mesh/ply.h"
#include "core/mesh/stl.h"
#include "core/mesh/validation.h"
#include "core/surface/volume_surface.h"

namespace divitor::cli {

namespace {

const char* kUsage =
    "usage: divitor reconstruct SERIES_DIR -o OUT.stl [options]\n"
    "\n"
    "Segments every slice at the threshold into sub-pixel contours and joins the contours\n"
    "of consecutive slices into one closed, outward-oriented mesh (binary STL).\n"
    "\n"
    "  -o, --out OUT.stl        output mesh\n"
    "  --threshold HU           material is HU >= this (default: between the air and plaster\n"
    "                           peaks of the histogram)\n"
    "  --ply                    also write binary PLY beside it (OUT with extension .ply)\n"
    "  --min-hole-area MM2      trapped air below this area is filled (default 4)\n"
    "  --smooth SIGMA           Gaussian smoothing of each slice, pixels (default 0)\n"
    "  --series UID             the SeriesInstanceUID when the files hold several\n"
    "  --self-intersections     also check the mesh for self-intersections\n"
    "  --threads N              threads (default: all cores)\n";

int runReconstruct(const std::vector<std::string>& argv) {
  using Clock = std::chrono::steady_clock;
  const Args args(argv, {"out", "threshold", "min-hole-area", "smooth", "series", "threads"},
                  {"ply", "self-intersections", "help"});
  if (args.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (args.positionals().size() != 1) throwUsage("reconstruct: give one series directory\n" + std::string(kUsage));
  const std::filesystem::path out = args.required("out");
  surface::VolumeSurfaceOptions options;
  if (args.value("threshold")) options.contours.thresholdHu = args.number("threshold", 0);
  options.contours.minHoleArea = args.number("min-hole-area", options.contours.minHoleArea);
  if (!(options.contours.minHoleArea >= 0)) throwUsage("option --min-hole-area must be >= 0");
  options.contours.preprocessing.smoothingSigma = args.number("smooth", 0);
  if (!(options.contours.preprocessing.smoothingSigma >= 0)) throwUsage("option --smooth must be >= 0");
  const int threads = args.integer("threads", 0);
  if (threads < 0 || threads > 256) throwUsage("option --threads must be 0..256");
  options.threads = threads;

  const auto t0 = Clock::now();
  dicom::AssembleOptions assemble;
  assemble.seriesInstanceUid = args.value("series").value_or("");
  const auto series = dicom::assembleSeries(dicom::collectFiles({args.positionals()[0]}), assemble);
  for (const auto& issue : series.issues)
    if (issue.severity == dicom::Severity::Error) std::fprintf(stderr, "error: %s: %s\n", issue.code.c_str(), issue.message.c_str());
  if (!series.ok()) throwBadInput(args.positionals()[0], "the series cannot be assembled:\n" + series.errorSummary());
  const Volume volume = dicom::loadVolume(series, threads > 0 ? threads : 2);
  const auto t1 = Clock::now();
  const surface::VolumeSurface s = surface::surfaceFromVolume(volume, options);
  const auto t2 = Clock::now();
  writeStl(s.mesh, out);
  if (args.has("ply")) {
    std::filesystem::path ply = out;
    ply.replace_extension(".ply");
    writePly(s.mesh, ply);
    std::printf("wrote: %s\n", ply.string().c_str());
  }
  const auto t3 = Clock::now();
  ValidationOptions vo;
  vo.checkSelfIntersections = args.has("self-intersections");
  const MeshReport r = validateMesh(s.mesh, vo);
  auto sec = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
  std::printf("wrote: %s\n", out.string().c_str());
  std::printf("volume: %d x %d x %d, spacing %.4g x %.4g x %.4g mm\n", volume.size[0], volume.size[1], volume.size[2],
              volume.spacing.x, volume.spacing.y, volume.spacing.z);
  std::printf("iso value: %.1f HU\n", s.isoValue);
  std::printf("triangles: %zu\n", s.mesh.triangles.size());
  std::printf("vertices: %zu\n", s.mesh.vertices.size());
  std::printf("components: %zu\n", r.components);
  std::printf("closed: %s\n", r.closed() && r.manifold() && r.consistentlyOriented() ? "yes" : "no");
  if (r.selfIntersectingPairs) std::printf("self-intersecting pairs: %zu\n", *r.selfIntersectingPairs);
  std::printf("face slices: %zu\n", s.faceSlices);
  std::printf("fallbacks: %zu\n", s.stats.fallbacks);
  std::printf("unresolved: %zu\n", s.stats.unresolved);
  std::printf("events: %s\n", s.stats.summary().c_str());
  std::printf("time: %.3f s (read %.3f, contours %.3f, surface %.3f, write %.3f)\n", sec(t0, t3), sec(t0, t1),
              s.contourSeconds, s.surfaceSeconds, sec(t2, t3));
  return 0;
}

}  // namespace

const Registration reg{"reconstruct", "closed mesh of a CT series by adaptive contour triangulation", runReconstruct};

}  // namespace divitor::cli
