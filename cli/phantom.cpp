// divitor phantom: a synthetic plaster CT exam with its ground truth (core/phantom).
#include <algorithm>
#include <cstdio>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "core/dicom/instance_writer.h"
#include "core/error/error.h"
#include "core/phantom/cast_variation.h"
#include "core/phantom/phantom_writer.h"

namespace divitor::cli {

int runCrownsPhantom(const std::vector<std::string>& argv);  // cli/phantom_crowns.cpp

// The options both phantoms share for what they write: --surface-spacing, --threads,
// --transfer-syntax or --acr-nema.
void parseSeriesOutput(const Args& args, double& surfaceSpacing, int& threads, dicom::WriteSyntax& syntax, bool& acrNema) {
  surfaceSpacing = args.number("surface-spacing", 0.2);
  threads = args.integer("threads", 0);
  if (threads < 0) throwUsage("option --threads: must not be negative");
  acrNema = args.has("acr-nema");
  if (auto name = args.value("transfer-syntax")) {
    if (acrNema) throwUsage("option --transfer-syntax does not go with --acr-nema");
    syntax = dicom::writeSyntaxFromName(*name);
  }
}

namespace {

constexpr const char* kHelp = R"(usage: divitor phantom --jaw maxillary|mandible --out DIR [options]
       divitor phantom --pair [--single-series] --out DIR [options]
       divitor phantom --crowns DIR ... (real tooth crowns: divitor phantom --crowns x --help)

Writes a synthetic CT series of a plaster cast (horseshoe base, 14 teeth touching,
trapped air bubbles, a metal needle mark, noise), ground-truth.json and the true
surface as binary PLY. --pair writes both casts of one exam as the lab scans them.

  --jaw maxillary|mandible   the cast (single-jaw mode)
  --pair                     maxillary and mandible series of one study
  --single-series            both casts in one series (implies --pair)
  --out DIR                  output folder (created)
  --size 256|512             rows and columns (default 256)
  --slices N                 slices per series (default: enough to cover the cast)
  --spacing MM               isotropic voxel size (default 0.4 for 256, 0.2 for 512)
  --tilt-x DEG, --tilt-y DEG bed slope of the box (default 0, |DEG| <= 10)
  --shift-x MM, --shift-y MM box off the field-of-view centre (default 0)
  --gap MM                   distance the casts are pulled apart (default 15)
  --seed N                   deterministic variation (default 1)
  --noise HU                 Gaussian noise sigma (default 25)
  --surface-spacing MM       true-surface sample spacing (default 0.2)
  --threads N                worker threads (default: all cores)
  --transfer-syntax NAME     implicit-le, explicit-le (default), explicit-be, deflate, rle,
                             jpeg-lossless, jpeg-lossless-57, jpeg-ls, jpeg2000
  --acr-nema                 bare datasets (no meta header, implicit LE, retired geometry tags)

The cast family (docs/algorithms.md, "Cast family"); --variety draws all of them from one seed:
  --variety SEED             every cast, box and scan parameter below drawn at random from SEED
                             (printed; SEED is also the --seed); options given beside it
                             override what it drew
  --slice-spacing MM         distance between slices (default: the in-plane spacing)
  --ridge MM                 alveolar ridge between base and crowns (0..12, default 0)
  --base MM                  base thickness (8..25, default 12)
  --missing FDI,FDI,...      teeth left out (their place stays empty)
  --maxillary-below          the box the other way round: maxillary at the lower z
  --needles in-base|in-air   needles set into the base (default) or held by the box in air
  --needle-lean DEG          both needles lean from the box axis (0..10)
  --extra-metal              a metal screw of the box beside each cast (not a mark)
  --tip FDI:MD:BL,...        crowns tipped distally (MD > 0) and buccally (BL > 0), degrees (|..| <= 10)
  --third-molars FDI,...     third molars present (18, 28, 38, 48)
  --deciduous FDI,...        deciduous teeth (51..55, 61..65, 71..75, 81..85) in place of the permanent ones
  --base-form NAME           flat (default), trimmed (back and heel cuts), rounded or chamfered back edges
  --base-edge MM             heel cut legs (trimmed, 1..6) or edge radius / chamfer legs (0.5..3)
  --metal-streaks HU         peak of the metal streak artefacts (0..1500, default 0: none)
  --streak-count N           streak lines through each metal cross-section (0..16, default 4)
)";

// A comma-separated list of two-digit FDI numbers (the option named in the error).
std::set<int> parseFdiList(const std::string& option, const std::string& list) {
  std::set<int> out;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t comma = std::min(list.find(',', start), list.size());
    const std::string item = list.substr(start, comma - start);
    if (item.empty() || item.find_first_not_of("0123456789") != std::string::npos || item.size() != 2)
      throwUsage("option --" + option + ": '" + item + "' is not an FDI number");
    out.insert(std::stoi(item));
    start = comma + 1;
  }
  return out;
}

// --tip FDI:MD:BL,...
void parseTips(const std::string& list, phantom::CastVariation& cv) {
  size_t start = 0;
  while (start <= list.size()) {
    const size_t comma = std::min(list.find(',', start), list.size());
    const std::string item = list.substr(start, comma - start);
    int fdi = 0;
    double md = 0, bl = 0;
    char tail = 0;
    if (std::sscanf(item.c_str(), "%d:%lf:%lf%c", &fdi, &md, &bl, &tail) != 3 || item.find(':') != 2)
      throwUsage("option --tip: '" + item + "' is not FDI:MD:BL");
    cv.teeth[fdi].tipMesiodistalDeg = md;
    cv.teeth[fdi].tipBuccolingualDeg = bl;
    start = comma + 1;
  }
}

phantom::Jaw parseJaw(const std::string& v) {
  if (v == "maxillary") return phantom::Jaw::Maxillary;
  if (v == "mandible") return phantom::Jaw::Mandible;
  throwUsage("option --jaw: '" + v + "' is not maxillary or mandible");
}

int runPhantom(const std::vector<std::string>& argv) {
  if (std::find(argv.begin(), argv.end(), "--crowns") != argv.end()) return runCrownsPhantom(argv);
  const Args args(argv,
                  {"jaw", "out", "size", "slices", "spacing", "tilt-x", "tilt-y", "shift-x", "shift-y", "gap", "seed",
                   "noise", "surface-spacing", "threads", "transfer-syntax", "variety", "slice-spacing", "ridge", "base",
                   "missing", "needles", "needle-lean", "tip", "third-molars", "deciduous", "base-form", "base-edge",
                   "metal-streaks", "streak-count"},
                  {"pair", "single-series", "acr-nema", "help", "maxillary-below", "extra-metal"});
  if (args.has("help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (!args.positionals().empty()) throwUsage("unexpected argument '" + args.positionals().front() + "'");
  phantom::PhantomRequest r;
  phantom::ExamOptions& e = r.exam;
  if (args.has("single-series")) e.mode = phantom::ExamMode::SingleSeries;
  else if (args.has("pair")) e.mode = phantom::ExamMode::Pair;
  if (e.mode == phantom::ExamMode::SingleJaw) {
    if (!args.value("jaw")) throwUsage("option --jaw is required (or --pair)");
    e.jaw = parseJaw(*args.value("jaw"));
  } else if (args.value("jaw")) {
    throwUsage("option --jaw does not go with --pair / --single-series");
  }
  r.out = args.required("out");
  // A variety draws the cast, box and scan; explicit options then override it.
  std::optional<phantom::Variety> variety;
  if (args.value("variety")) {
    const int v = args.integer("variety", 0);
    if (v < 0) throwUsage("option --variety: must not be negative");
    variety = phantom::drawVariety(static_cast<uint64_t>(v));
    e.variation = variety->cast;
  }
  const phantom::ScanVariation scan = variety ? variety->scan : phantom::ScanVariation{};
  e.size = args.integer("size", variety ? scan.size : 256);
  e.slices = args.integer("slices", 0);
  if (args.value("slices") && e.slices <= 0) throwUsage("option --slices: must be at least 1");
  e.spacing = args.number("spacing", variety ? scan.inPlane : 0);
  if (args.value("spacing") && !(e.spacing > 0)) throwUsage("option --spacing: must be greater than 0");
  e.sliceSpacing = args.number("slice-spacing", variety ? scan.sliceSpacing : 0);
  if (args.value("slice-spacing") && !(e.sliceSpacing > 0)) throwUsage("option --slice-spacing: must be greater than 0");
  e.tiltX = args.number("tilt-x", variety ? scan.tiltX : 0);
  e.tiltY = args.number("tilt-y", variety ? scan.tiltY : 0);
  phantom::CastVariation& cv = e.variation;
  cv.ridgeHeight = args.number("ridge", cv.ridgeHeight);
  cv.baseThickness = args.number("base", cv.baseThickness);
  if (auto list = args.value("missing")) cv.missing = parseFdiList("missing", *list);
  if (auto list = args.value("third-molars")) cv.thirdMolars = parseFdiList("third-molars", *list);
  if (auto list = args.value("deciduous")) cv.deciduous = parseFdiList("deciduous", *list);
  if (auto list = args.value("tip")) parseTips(*list, cv);
  if (auto form = args.value("base-form")) {  // a form given alone takes its default edge
    cv.baseForm = phantom::baseFormFromName(*form);
    cv.baseEdge = cv.baseForm == phantom::BaseForm::Flat ? 0.0 : cv.baseForm == phantom::BaseForm::Trimmed ? 4.0 : 2.0;
  }
  cv.baseEdge = args.number("base-edge", cv.baseEdge);
  if (args.value("metal-streaks")) {
    cv.metalStreakHu = args.number("metal-streaks", 0);
    if (cv.metalStreakCount == 0) cv.metalStreakCount = 4;
  }
  cv.metalStreakCount = args.integer("streak-count", cv.metalStreakCount);
  if (args.has("maxillary-below")) cv.maxillaryBelow = true;
  if (auto m = args.value("needles")) {
    if (*m == "in-base") cv.needleMount = phantom::NeedleMount::InBase;
    else if (*m == "in-air") cv.needleMount = phantom::NeedleMount::InAir;
    else throwUsage("option --needles: '" + *m + "' is not in-base or in-air");
  }
  if (args.value("needle-lean")) cv.needleLeanDeg[0] = cv.needleLeanDeg[1] = args.number("needle-lean", 0);
  if (args.has("extra-metal")) cv.extraMetal = true;
  e.shiftX = args.number("shift-x", 0);
  e.shiftY = args.number("shift-y", 0);
  e.gap = args.number("gap", 15);
  // A variety is one number: it seeds the exam too (tooth jitter, bubbles, noise, UIDs).
  const int seed = args.integer("seed", variety ? static_cast<int>(variety->seed) : 1);
  if (seed < 0) throwUsage("option --seed: must not be negative");
  e.seed = static_cast<uint64_t>(seed);
  r.noiseSigma = args.number("noise", variety ? scan.noiseHu : 25);
  parseSeriesOutput(args, r.surfaceSpacing, r.threads, r.syntax, r.acrNema);

  if (variety) {
    std::printf("variety %llu: scan %dx%d, %.3g mm in-plane, %.3g mm slices, noise %.3g HU, tilt %.3g/%.3g deg\n",
                static_cast<unsigned long long>(variety->seed), e.size, e.size, e.effectiveSpacing(),
                e.effectiveSliceSpacing(), r.noiseSigma, e.tiltX, e.tiltY);
    for (const std::string& line : e.variation.describe()) std::printf("variety %llu: %s\n", static_cast<unsigned long long>(variety->seed), line.c_str());
  }
  const phantom::PhantomReport report = phantom::writePhantom(r);
  for (const auto& w : report.warnings) std::fprintf(stderr, "divitor phantom: warning: %s\n", w.c_str());
  for (const auto& f : report.seriesFolders) std::printf("series %s\n", f.string().c_str());
  std::printf("files %zu, voxelise %.2f s (%.2f s CPU), write %.2f s, true surface %.2f s\n", report.files,
              report.voxeliseSeconds, report.voxeliseCpuSeconds, report.writeSeconds, report.surfaceSeconds);
  return 0;
}

const Registration reg{"phantom", "write a synthetic plaster CT exam with its ground truth", runPhantom};

}  // namespace

}  // namespace divitor::cli
