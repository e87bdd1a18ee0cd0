// divitor phantom --crowns DIR: a CT exam of plaster casts built from real tooth crowns
// (core/phantom/crown_phantom.h). Reached through `divitor phantom` (cli/phantom.cpp).
#include <cstdio>
#include <string>
#include <vector>

#include "cli/args.h"
#include "core/dicom/instance_writer.h"
#include "core/error/error.h"
#include "core/phantom/crown_phantom.h"

namespace divitor::cli {

// cli/phantom.cpp: the options both phantoms share for what they write.
void parseSeriesOutput(const Args& args, double& surfaceSpacing, int& threads, dicom::WriteSyntax& syntax, bool& acrNema);

namespace {

constexpr const char* kHelp = R"(usage: divitor phantom --crowns DIR --jaw maxillary|mandible --out DIR [options]
       divitor phantom --crowns DIR --pair --out DIR [options]

Stands real tooth crowns (closed meshes ...FDI=NN.obj|stl|ply, mm, +y occlusal) on a
plaster alveolar ridge and horseshoe base, voxelises the cast like a CT scanner
(partial volume, optional blur, noise) and writes the series, ground-truth.json (measured
on the crown meshes) and the true surface as binary PLY.

  --crowns DIR               the crown meshes
  --jaw maxillary|mandible   one cast, or
  --pair                     both casts, one series each
  --out DIR                  output folder (created)
  --base-thickness MM        horseshoe base (default 12)
  --ridge-height MM          alveolar ridge, base face to the mean gum level (default 5)
  --sink MM                  crowns' cervical ends inside the ridge (default 1)
  --size N                   rows and columns (default 256)
  --pixel-spacing MM         in-plane (default 0.4); --spacing is the same
  --slice-spacing MM         between slices (default: the pixel spacing)
  --slices N                 slices per series (default: enough to cover the cast)
  --tilt-x DEG, --tilt-y DEG, --shift-x MM, --shift-y MM, --gap MM (default 15)
  --seed N                   noise and UIDs (default 1)
  --noise HU                 Gaussian noise sigma (default 25)
  --blur MM                  Gaussian point spread sigma (default 0)
  --rays N                   partial-volume rays per voxel (default 16)
  --surface-spacing MM       true-surface sample spacing (default 0.2)
  --threads N                worker threads (default: all cores)
  --transfer-syntax NAME, --acr-nema   as the analytic phantom
)";

phantom::Jaw parseJaw(const std::string& v) {
  if (v == "maxillary") return phantom::Jaw::Maxillary;
  if (v == "mandible") return phantom::Jaw::Mandible;
  throwUsage("option --jaw: '" + v + "' is not maxillary or mandible");
}

}  // namespace

int runCrownsPhantom(const std::vector<std::string>& argv) {
  const Args args(argv,
                  {"crowns", "jaw", "out", "base-thickness", "ridge-height", "sink", "size", "spacing", "pixel-spacing",
                   "slice-spacing", "slices", "tilt-x", "tilt-y", "shift-x", "shift-y", "gap", "seed", "noise", "blur",
                   "rays", "surface-spacing", "threads", "transfer-syntax"},
                  {"pair", "acr-nema", "help"});
  if (args.has("help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (!args.positionals().empty()) throwUsage("unexpected argument '" + args.positionals().front() + "'");
  phantom::CrownPhantomRequest r;
  r.crowns = args.required("crowns");
  r.pair = args.has("pair");
  if (!r.pair) {
    if (!args.value("jaw")) throwUsage("option --jaw is required (or --pair)");
    r.jaw = parseJaw(*args.value("jaw"));
  } else if (args.value("jaw")) {
    throwUsage("option --jaw does not go with --pair");
  }
  r.out = args.required("out");
  r.cast.baseThickness = args.number("base-thickness", r.cast.baseThickness);
  r.cast.ridgeHeight = args.number("ridge-height", r.cast.ridgeHeight);
  r.cast.sink = args.number("sink", r.cast.sink);
  r.size = args.integer("size", 256);
  if (args.value("spacing") && args.value("pixel-spacing")) throwUsage("give --spacing or --pixel-spacing, not both");
  r.pixelSpacing = args.number(args.value("spacing") ? "spacing" : "pixel-spacing", 0.4);
  r.sliceSpacing = args.number("slice-spacing", 0);
  if (args.value("slice-spacing") && !(r.sliceSpacing > 0)) throwUsage("option --slice-spacing: must be greater than 0");
  r.slices = args.integer("slices", 0);
  if (args.value("slices") && r.slices <= 0) throwUsage("option --slices: must be at least 1");
  r.tiltX = args.number("tilt-x", 0);
  r.tiltY = args.number("tilt-y", 0);
  r.shiftX = args.number("shift-x", 0);
  r.shiftY = args.number("shift-y", 0);
  r.gap = args.number("gap", 15);
  const int seed = args.integer("seed", 1);
  if (seed < 0) throwUsage("option --seed: must not be negative");
  r.seed = static_cast<uint64_t>(seed);
  r.noiseSigma = args.number("noise", 25);
  r.blurSigma = args.number("blur", 0);
  r.rays = args.integer("rays", 16);
  parseSeriesOutput(args, r.surfaceSpacing, r.threads, r.syntax, r.acrNema);

  const phantom::CrownPhantomReport report = phantom::writeCrownPhantom(r);
  for (const auto& w : report.warnings) std::fprintf(stderr, "divitor phantom: warning: %s\n", w.c_str());
  for (const auto& f : report.seriesFolders) std::printf("series %s\n", f.string().c_str());
  std::printf("files %zu, build %.2f s, voxelise %.2f s, write %.2f s, true surface %.2f s\n", report.files,
              report.buildSeconds, report.voxeliseSeconds, report.writeSeconds, report.surfaceSeconds);
  return 0;
}

}  // namespace divitor::cli
