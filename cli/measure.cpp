// divitor measure [TEETH_DIR] [--maxillary DIR] [--mandible DIR] -o OUT_DIR: measures the
// teeth meshes of one or both arches (core/ortho/measurements.h) and writes
// OUT_DIR/measurements.xml and OUT_DIR/measurements.csv, printing the table.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "core/error/error.h"
#include "core/ortho/measurements.h"
#include "core/ortho/measurements_xml.h"
#include "core/ortho/tooth_folder.h"

namespace divitor::cli {

namespace {

const char* kUsage =
    "usage: divitor measure [TEETH_DIR] [--maxillary DIR] [--mandible DIR] -o OUT_DIR [--axis X,Y,Z]\n"
    "                      [--frame cusps|gum-line]\n"
    "\n"
    "Measures the teeth of one or both arches: per tooth the mesiodistal and vestibulolingual\n"
    "widths and the crown height, per arch the inter-canine and inter-molar widths and the\n"
    "arch length, with both arches the Bolton overall and anterior ratios. A teeth folder holds\n"
    "one mesh per tooth named tooth-<FDI>.stl (.ply and .obj are read too), in the arch's\n"
    "patient frame. TEETH_DIR's jaw is taken from its FDI numbers; with --mandible it must be\n"
    "the maxillary's. Writes OUT_DIR/measurements.xml and OUT_DIR/measurements.csv.\n"
    "\n"
    "  TEETH_DIR               a teeth folder, maxillary or mandibular by its FDI numbers\n"
    "  --maxillary DIR         the maxillary teeth folder\n"
    "  --mandible DIR          the mandibular teeth folder\n"
    "  -o, --out OUT_DIR       where measurements.xml and measurements.csv go (created)\n"
    "  --axis X,Y,Z            the occlusal axis in the meshes' frame, either sign (default:\n"
    "                          fitted to the teeth, see --frame)\n"
    "  --frame cusps|gum-line  measure parallel to the occlusal plane through the cusp tips\n"
    "                          (default) or to the plane of the crowns' cervical cuts; the\n"
    "                          other one is reported beside it\n";

Vec3 parseAxis(const std::string& text) {
  Vec3 v;
  std::istringstream in(text);
  char comma1 = 0, comma2 = 0;
  if (!(in >> v.x >> comma1 >> v.y >> comma2 >> v.z) || comma1 != ',' || comma2 != ',' || !in.eof() ||
      !std::isfinite(norm(v)) || norm(v) == 0)
    throwUsage("option --axis: '" + text + "' is not a non-zero vector X,Y,Z");
  return v;
}

std::string valueText(const ortho::Measurement& m) {
  if (!m.value) return "absent: " + m.absentReason;
  char buf[64];
  std::snprintf(buf, sizeof buf, m.unit == "%" ? "%.2f %s" : "%.3f %s", *m.value, m.unit.c_str());
  return buf;
}

void printTable(const ortho::ExamMeasurements& e) {
  std::printf("%-10s %-5s %-24s %s\n", "arch", "tooth", "measurement", "value");
  auto row = [](const ortho::Measurement& m) {
    std::printf("%-10s %-5s %-24s %s\n", m.arch.c_str(), m.fdi ? std::to_string(m.fdi).c_str() : "", m.name.c_str(),
                valueText(m).c_str());
  };
  for (const std::optional<ortho::ArchMeasurements>* a : {&e.maxillary, &e.mandible})
    if (*a) {
      std::printf("# %s: %zu teeth, occlusal axis (%.4f, %.4f, %.4f) %s\n", batch::archName((*a)->arch), (*a)->teeth.size(),
                  (*a)->axis.crown.x, (*a)->axis.crown.y, (*a)->axis.crown.z, (*a)->axis.source.c_str());
      if (const auto& alt = (*a)->alternative)
        std::printf("#   alternative axis (%.4f, %.4f, %.4f) %s, %.2f deg from it\n", alt->crown.x, alt->crown.y, alt->crown.z,
                    alt->source.c_str(), (*a)->alternativeLeanDeg);
      for (const ortho::Measurement& m : (*a)->values) row(m);
    }
  for (const ortho::Measurement& m : e.bolton) row(m);
}

int runMeasure(const std::vector<std::string>& argv) {
  const Args args(argv, {"maxillary", "mandible", "out", "axis", "frame"}, {"help"});
  if (args.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (args.positionals().size() > 1) throwUsage("measure: unexpected argument " + args.positionals()[1] + "\n" + kUsage);
  const std::optional<std::string> out = args.value("out");
  if (!out) throwUsage(std::string("measure: -o OUT_DIR is required\n") + kUsage);

  std::optional<std::string> upperDir = args.value("maxillary"), lowerDir = args.value("mandible");
  std::optional<ortho::ToothFolder> positional;
  if (!args.positionals().empty()) {
    if (upperDir && lowerDir) throwUsage("measure: TEETH_DIR besides both --maxillary and --mandible");
    const std::string dir = args.positionals()[0];
    // Beside --mandible the positional folder is the maxillary's; beside --maxillary, the mandible's.
    std::optional<batch::Arch> jaw;
    if (lowerDir) jaw = batch::Arch::Maxillary;
    if (upperDir) jaw = batch::Arch::Mandible;
    positional = ortho::readToothFolder(dir, jaw);
    (positional->arch == batch::Arch::Maxillary ? upperDir : lowerDir) = dir;
  }
  if (!upperDir && !lowerDir) throwUsage(std::string("measure: no teeth folder given\n") + kUsage);

  ortho::MeasureOptions options;
  if (const auto axis = args.value("axis")) options.occlusalAxis = parseAxis(*axis);
  if (const auto frame = args.value("frame")) {
    if (*frame == "gum-line") options.frame = ortho::MeasureFrame::GumLine;
    else if (*frame != "cusps") throwUsage("option --frame: '" + *frame + "' is not cusps or gum-line");
  }
  auto measure = [&](const std::optional<std::string>& dir, batch::Arch arch) -> std::optional<ortho::ArchMeasurements> {
    if (!dir) return std::nullopt;
    const ortho::ToothFolder folder = positional && positional->arch == arch ? *positional : ortho::readToothFolder(*dir, arch);
    ortho::MeasureOptions o = options;
    o.where = *dir;
    return ortho::measureArch(folder.teeth, arch, o);
  };
  const ortho::ExamMeasurements exam =
      ortho::measureExam(measure(upperDir, batch::Arch::Maxillary), measure(lowerDir, batch::Arch::Mandible));

  std::error_code ec;
  std::filesystem::create_directories(*out, ec);
  if (ec || !std::filesystem::is_directory(*out)) throwIo(*out, "cannot create the output folder");
  ortho::writeMeasurementsXml(exam, std::filesystem::path(*out) / "measurements.xml");
  ortho::writeMeasurementsCsv(exam, std::filesystem::path(*out) / "measurements.csv");
  printTable(exam);
  return 0;
}

const Registration reg{"measure", "orthodontic measurements of teeth meshes (measurements.xml, .csv)", runMeasure};

}  // namespace

}  // namespace divitor::cli
