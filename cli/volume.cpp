// divitor volume DIR... -o OUT.nrrd: assemble one CT series into a volume and write it
// as NRRD (gzip by default), with an optional PNG preview of the middle slice.
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "core/dicom/series.h"
#include "core/error/error.h"
#include "core/image/nrrd.h"
#include "core/image/png_preview.h"

namespace divitor::cli {

namespace {

const char* kUsage =
    "usage: divitor volume DIR|FILE... -o OUT.nrrd [options]\n"
    "\n"
    "Assembles the CT series found in the files (directories are searched recursively)\n"
    "into one volume in HU and writes it as NRRD (LPS space, gzip).\n"
    "\n"
    "  -o, --out OUT.nrrd        output file (.nhdr with --detached)\n"
    "  --preview OUT.png         also write the middle slice as an 8-bit grey PNG\n"
    "  --window CENTER,WIDTH     preview window in HU (default: the series' window, else 500,3000)\n"
    "  --raw                     raw encoding instead of gzip\n"
    "  --detached                header in OUT, data beside it (.raw or .raw.gz)\n"
    "  --series UID              the SeriesInstanceUID to assemble when the files hold several\n"
    "  --allow-missing-slices    fill missing slices by interpolation instead of failing\n"
    "  --uneven-tolerance F      accepted slice position error, fraction of a step (default 0.1)\n"
    "  --threads N               decoding and compressing threads (default 2)\n";

std::string fixed(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string triple(Vec3 v) { return "(" + fixed(v.x) + ", " + fixed(v.y) + ", " + fixed(v.z) + ")"; }

std::optional<DisplayWindow> windowOption(const Args& args) {
  const auto w = args.value("window");
  if (!w) return std::nullopt;
  const auto comma = w->find(',');
  try {
    size_t used1 = 0, used2 = 0;
    if (comma == std::string::npos) throw std::invalid_argument("");
    const double center = std::stod(w->substr(0, comma), &used1);
    const double width = std::stod(w->substr(comma + 1), &used2);
    if (used1 != comma || used2 != w->size() - comma - 1 || !(width > 0)) throw std::invalid_argument("");
    return DisplayWindow{center, width};
  } catch (const std::exception&) {
    throwUsage("option --window: '" + *w + "' is not CENTER,WIDTH with WIDTH > 0");
  }
}

// The operator's window, else the series' own (middle slice), else one for plaster.
DisplayWindow previewWindow(const std::optional<DisplayWindow>& chosen, const dicom::AssembledSeries& series) {
  if (chosen) return *chosen;
  const auto& instances = series.header.instances;
  if (!instances.empty()) {
    const auto& middle = instances[instances.size() / 2].window;
    if (middle.center && middle.width && *middle.width > 0) return {*middle.center, *middle.width};
  }
  return kPlasterWindow;
}

void printIssues(const dicom::AssembledSeries& series) {
  for (const auto& issue : series.issues)
    std::fprintf(issue.severity == dicom::Severity::Error ? stderr : stdout, "%s: %s: %s\n",
                 issue.severity == dicom::Severity::Error ? "error" : "warning", issue.code.c_str(), issue.message.c_str());
}

void printGeometry(const dicom::AssembledSeries& series, const Volume& v) {
  const auto& s = series.header.series;
  std::string label = s.instanceUid;
  if (s.number) label += " #" + std::to_string(*s.number);
  if (!s.description.empty()) label += " '" + s.description + "'";
  std::printf("series: %s\n", label.c_str());
  std::printf("slices: %zu images from %s\n", series.slices.size(), series.source.c_str());
  std::printf("size: %d x %d x %d voxels\n", v.size[0], v.size[1], v.size[2]);
  std::printf("spacing: %s x %s x %s mm\n", fixed(v.spacing.x).c_str(), fixed(v.spacing.y).c_str(), fixed(v.spacing.z).c_str());
  std::printf("origin: %s mm (LPS)\n", triple(v.origin).c_str());
  std::printf("axes: i %s  j %s  k %s\n", triple(v.axes[0]).c_str(), triple(v.axes[1]).c_str(), triple(v.axes[2]).c_str());
  if (series.header.geometry.gantryTilt && *series.header.geometry.gantryTilt > 0)
    std::printf("gantry tilt: %s degrees\n", fixed(*series.header.geometry.gantryTilt).c_str());
}

int runVolume(const std::vector<std::string>& argv) {
  const Args args(argv, {"out", "preview", "window", "series", "uneven-tolerance", "threads"},
                  {"raw", "detached", "allow-missing-slices", "help"});
  if (args.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (args.positionals().empty()) throwUsage("volume: give the DICOM files or directories of one series\n" + std::string(kUsage));
  const std::string out = args.required("out");
  const int threads = args.integer("threads", 2);
  if (threads < 1 || threads > 64) throwUsage("option --threads must be 1..64");
  const auto window = windowOption(args);

  dicom::AssembleOptions options;
  options.seriesInstanceUid = args.value("series").value_or("");
  options.ordering.allowMissingSlices = args.has("allow-missing-slices");
  options.ordering.unevenTolerance = args.number("uneven-tolerance", options.ordering.unevenTolerance);
  if (!(options.ordering.unevenTolerance > 0 && options.ordering.unevenTolerance < 0.5))
    throwUsage("option --uneven-tolerance must be between 0 and 0.5");

  std::vector<std::filesystem::path> inputs(args.positionals().begin(), args.positionals().end());
  const auto series = dicom::assembleSeries(dicom::collectFiles(inputs), options);
  printIssues(series);
  if (!series.ok()) {
    std::fprintf(stderr, "divitor volume: %s: the series cannot be assembled\n", series.source.c_str());
    return 1;
  }
  const Volume volume = dicom::loadVolume(series, threads);
  printGeometry(series, volume);

  NrrdWriteOptions nrrd;
  nrrd.encoding = args.has("raw") ? NrrdEncoding::Raw : NrrdEncoding::Gzip;
  nrrd.detached = args.has("detached");
  nrrd.threads = threads;
  nrrd.keyValues["divitor_series_instance_uid"] = series.header.series.instanceUid;
  nrrd.keyValues["divitor_study_instance_uid"] = series.header.study.instanceUid;
  if (series.header.geometry.gantryTilt) nrrd.keyValues["divitor_gantry_tilt_degrees"] = fixed(*series.header.geometry.gantryTilt);
  writeNrrd(volume, out, nrrd);
  std::printf("wrote: %s (%s)\n", out.c_str(), nrrd.encoding == NrrdEncoding::Raw ? "raw" : "gzip");
  if (const auto preview = args.value("preview")) {
    writePngPreview(volume, *preview, previewWindow(window, series));
    std::printf("wrote: %s (slice %d)\n", preview->c_str(), volume.size[2] / 2);
  }
  return 0;
}

const Registration reg{"volume", "assemble a CT series into a NRRD volume (+ PNG preview)", runVolume};

}  // namespace

}  // namespace divitor::cli
