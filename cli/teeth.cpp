// divitor teeth SERIES_DIR -o OUT_DIR [--grid BATCH.xml]: one closed mesh per FDI tooth of
// an arch by the numbered grid (core/ortho/tooth_segmentation.h), the labelled model and
// the grid used.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "core/batch/exam_code.h"
#include "core/batch/render_batch.h"
#include "core/dicom/series.h"
#include "core/error/error.h"
#include "core/mesh/ply.h"
#include "core/mesh/stl.h"
#include "core/ortho/tooth_segmentation.h"

namespace divitor::cli {

namespace {

const char* kUsage =
    "usage: divitor teeth SERIES_DIR -o OUT_DIR [options]\n"
    "\n"
    "Segments the arch's teeth by a numbered grid (FDI ISO 3950 cells on key images, predicted\n"
    "for every slice and following each tooth's plaster) and reconstructs each tooth as its\n"
    "own closed mesh in place. Without --grid the grid is proposed from the arch's shape.\n"
    "Writes OUT_DIR/tooth-<FDI>.stl per tooth, OUT_DIR/teeth.ply (all teeth, vertex property\n"
    "\"label\" = FDI) and OUT_DIR/tooth-grid.render.xml (a render batch file holding the grid\n"
    "used: edit its cells and pass it back with --grid).\n"
    "\n"
    "  -o, --out OUT_DIR        output folder (created)\n"
    "  --grid BATCH.xml         render batch file whose <tooth-grid> to use (its key images\n"
    "                           of this jaw; none: the proposal)\n"
    "  --jaw maxillary|mandible the arch (default: from the series' management record or\n"
    "                           its SeriesDescription, else from the batch file's series)\n"
    "  --threshold HU           plaster is HU >= this (default: from the histogram)\n"
    "  --threads N              threads (default: all cores)\n";

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::optional<batch::Arch> jawFromHeader(const dicom::GenericHeader& h) {
  if (const auto a = batch::archFromName(h.management.arch); a && *a != batch::Arch::Both) return a;
  const std::string d = lower(h.series.description);
  const bool upper = d.find("maxill") != std::string::npos || d.find("upper") != std::string::npos;
  const bool lowerJaw = d.find("mandib") != std::string::npos || d.find("lower") != std::string::npos;
  if (upper != lowerJaw) return upper ? batch::Arch::Maxillary : batch::Arch::Mandible;
  return std::nullopt;
}

batch::Arch chooseJaw(const Args& args, const dicom::GenericHeader& header, const batch::RenderBatch* grid) {
  if (const auto name = args.value("jaw")) {
    const auto a = batch::archFromName(*name);
    if (!a || *a == batch::Arch::Both) throwUsage("option --jaw must be maxillary or mandible, not " + *name);
    return *a;
  }
  if (const auto a = jawFromHeader(header)) return *a;
  if (grid && grid->series.size() == 1 && grid->series[0].role != batch::Arch::Both) return grid->series[0].role;
  throwUsage("teeth: cannot tell the arch from the series; give --jaw maxillary|mandible");
}

// The grid used, as a render batch file naming this series, so it can be edited and reused.
batch::RenderBatch gridBatch(const dicom::GenericHeader& h, const std::string& dir, batch::Arch jaw,
                             const std::vector<batch::KeyImage>& grid) {
  batch::RenderBatch b;
  b.examCode = batch::isValidExamCode(h.management.examCode)    ? h.management.examCode
               : batch::isValidExamCode(h.study.accessionNumber) ? h.study.accessionNumber
                                                                : "TEETH";
  b.series.push_back({jaw, h.series.instanceUid, h.study.instanceUid, std::filesystem::absolute(dir).string(), "", {}});
  b.toothGrid = grid;
  b.outputs = {batch::Output::ToothMeshes};
  return b;
}

int runTeeth(const std::vector<std::string>& argv) {
  const Args args(argv, {"out", "grid", "jaw", "threshold", "threads"}, {"help"});
  if (args.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (args.positionals().size() != 1) throwUsage(std::string("teeth: give one SERIES_DIR\n") + kUsage);
  const std::string dir = args.positionals()[0];
  const std::filesystem::path out = args.required("out");
  ortho::TeethOptions options;
  options.threads = args.integer("threads", 0);
  if (options.threads < 0 || options.threads > 256) throwUsage("option --threads must be 0..256");
  if (args.value("threshold")) options.thresholdHu = args.number("threshold", 0);

  std::optional<batch::RenderBatch> batchFile;
  if (const auto g = args.value("grid")) batchFile = batch::readRenderBatchFile(*g);
  const auto series = dicom::assembleSeries(dicom::collectFiles({dir}));
  if (!series.ok()) throwBadInput(dir, "the series cannot be assembled:\n" + series.errorSummary());
  const Volume volume = dicom::loadVolume(series, options.threads > 0 ? options.threads : 2);
  const batch::Arch jaw = chooseJaw(args, series.header, batchFile ? &*batchFile : nullptr);

  const auto t0 = std::chrono::steady_clock::now();
  const ortho::TeethResult r =
      ortho::segmentTeeth(volume, jaw, batchFile ? batchFile->toothGrid : std::vector<batch::KeyImage>{}, options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::printf("arch: %s; plaster >= %.0f HU; base edge slice %d, crowns towards %s k up to slice %d\n",
              batch::archName(jaw), r.plasterHu, r.levels.baseEdge, r.levels.crownStep > 0 ? "increasing" : "decreasing",
              r.levels.crownEnd);
  for (const batch::KeyImage& key : r.grid)
    std::printf("grid: key image slice %d, %zu cells%s\n", key.slice, key.cells.size(), r.proposed ? " (proposed)" : "");
  std::printf("%-5s %10s %9s %7s %s\n", "fdi", "triangles", "voxels", "closed", "slices (face)");
  for (const ortho::ToothSummary& s : r.summary)
    std::printf("%-5d %10zu %9zu %7s %d..%d (%d)%s\n", s.fdi, s.triangles, s.voxels, s.closed ? "yes" : "NO",
                s.firstSlice, s.lastSlice, s.faceSlice, s.reanchored ? " re-anchored" : "");
  for (int fdi : r.missing) std::printf("missing: %d (no plaster in its cells)\n", fdi);
  std::printf("teeth: %zu found, %zu missing; %.2f s (labels %.2f s, meshes %.2f s)\n", r.teeth.size(),
              r.missing.size(), seconds, r.labelSeconds, r.meshSeconds);

  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throwIo(out.string(), "cannot create the output folder: " + ec.message());
  for (const ortho::ToothMesh& t : r.teeth) writeStl(t.mesh, out / ("tooth-" + std::to_string(t.fdi) + ".stl"));
  writePly(r.model, out / "teeth.ply");
  batch::writeRenderBatchFile(gridBatch(series.header, dir, jaw, r.grid), out / "tooth-grid.render.xml");
  std::printf("wrote: %s (%zu tooth STL, teeth.ply, tooth-grid.render.xml)\n", out.c_str(), r.teeth.size());
  return 0;
}

}  // namespace

const Registration reg{"teeth", "one mesh per FDI tooth by the numbered grid, the labelled model and the grid", runTeeth};

}  // namespace divitor::cli
