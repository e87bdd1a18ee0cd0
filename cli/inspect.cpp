// divitor inspect FILE|DIR... [--xml]: the generic header of a file, or of the series
// assembled from a directory, as readable text or as series.xml.
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <dcmtk/oflog/oflog.h>

#include "cli/args.h"
#include "cli/command.h"
#include "core/dicom/instance_file.h"
#include "core/dicom/series.h"
#include "core/dicom/series_xml.h"
#include "core/dicom/transfer_syntax.h"
#include "core/error/error.h"

namespace divitor::cli {

namespace {

namespace fs = std::filesystem;

const char* kUsage =
    "usage: divitor inspect FILE|DIR... [--xml] [--series UID] [--dcmtk-warnings]\n"
    "\n"
    "Prints the generic header of each FILE (one DICOM instance; Enhanced CT: one entry per\n"
    "frame), or of the series assembled from the files under each DIR, with the issues found\n"
    "(missing slices, uneven spacing, ...). Exit status 1 when a file cannot be read or a\n"
    "series has errors.\n"
    "\n"
    "  --xml              print series.xml instead of text (one document per argument)\n"
    "  --series UID       the SeriesInstanceUID to assemble when a directory holds several\n"
    "  --dcmtk-warnings   let DCMTK print its own parser warnings\n";

// Shortest text that reads back to the same double: exact, and readable for round values.
std::string num(double v) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

template <size_t N>
std::string nums(const std::array<double, N>& values) {
  std::string out;
  for (size_t i = 0; i < N; ++i) out += (i ? " " : "") + num(values[i]);
  return out;
}
std::string vec(const Vec3& v) { return num(v.x) + " " + num(v.y) + " " + num(v.z); }
std::string opt(const std::optional<double>& v) { return v ? num(*v) : "-"; }
std::string opt(const std::optional<int>& v) { return v ? std::to_string(*v) : "-"; }
std::string text(const std::string& s) { return s.empty() ? "-" : s; }

void printIdentity(const dicom::GenericHeader& h) {
  std::printf("character set: %s\n", text(h.specificCharacterSet).c_str());
  std::printf("patient: id %s, name %s, birth date %s, sex %s\n", text(h.patient.id).c_str(), text(h.patient.name).c_str(),
              text(h.patient.birthDate).c_str(), text(h.patient.sex).c_str());
  std::printf("study: uid %s, id %s, date %s, time %s, accession %s, referring %s\n", text(h.study.instanceUid).c_str(),
              text(h.study.id).c_str(), text(h.study.date).c_str(), text(h.study.time).c_str(),
              text(h.study.accessionNumber).c_str(), text(h.study.referringPhysician).c_str());
  std::printf("  description: %s\n", text(h.study.description).c_str());
  std::printf("series: uid %s, number %s, modality %s, date %s, time %s, body part %s\n", text(h.series.instanceUid).c_str(),
              opt(h.series.number).c_str(), text(h.series.modality).c_str(), text(h.series.date).c_str(),
              text(h.series.time).c_str(), text(h.series.bodyPartExamined).c_str());
  std::printf("  description: %s\n  protocol: %s\n", text(h.series.description).c_str(), text(h.series.protocolName).c_str());
  std::printf("equipment: manufacturer %s, model %s, station %s, software %s, institution %s\n",
              text(h.equipment.manufacturer).c_str(), text(h.equipment.model).c_str(), text(h.equipment.stationName).c_str(),
              text(h.equipment.softwareVersions).c_str(), text(h.equipment.institutionName).c_str());
}

void printInstance(size_t index, const dicom::InstanceHeader& in) {
  using dicom::geometrySourceName;
  std::printf("instance %zu: file %s, frame %d, instance number %s, sop %s\n", index, text(in.fileName).c_str(), in.frame,
              opt(in.instanceNumber).c_str(), text(in.sopInstanceUid).c_str());
  std::printf("  sop class: %s\n", text(in.sopClassUid).c_str());
  std::printf("  transfer syntax: %s\n",
              dicom::transferSyntaxLabel(dicom::describeTransferSyntax(in.transferSyntaxUid)).c_str());
  std::printf("  acquired: %s %s, content: %s %s\n", text(in.acquisitionDate).c_str(), text(in.acquisitionTime).c_str(),
              text(in.contentDate).c_str(), text(in.contentTime).c_str());
  std::printf("  position (%s): %s\n", geometrySourceName(in.positionSource), in.position ? vec(*in.position).c_str() : "-");
  std::printf("  orientation (%s): %s\n", geometrySourceName(in.orientationSource),
              in.orientation ? nums(*in.orientation).c_str() : "-");
  std::printf("  pixel spacing (%s): %s\n", geometrySourceName(in.pixelSpacingSource),
              in.pixelSpacing ? nums(*in.pixelSpacing).c_str() : "-");
  std::printf("  slice: location %s, thickness %s, gantry tilt %s\n", opt(in.sliceLocation).c_str(),
              opt(in.sliceThickness).c_str(), opt(in.gantryTilt).c_str());
  const auto& p = in.pixel;
  std::printf("  pixel: rows %d, columns %d, bits allocated %d, bits stored %d, high bit %d, %s, samples %d, photometric %s\n",
              p.rows, p.columns, p.bitsAllocated, p.bitsStored, p.highBit, p.isSigned ? "signed" : "unsigned",
              p.samplesPerPixel, text(p.photometric).c_str());
  std::printf("  rescale: slope %s, intercept %s, type %s%s\n", num(in.rescale.slope).c_str(), num(in.rescale.intercept).c_str(),
              text(in.rescale.type).c_str(), in.rescale.present ? "" : " (absent in the file: identity)");
  std::printf("  window: center %s, width %s\n", opt(in.window.center).c_str(), opt(in.window.width).c_str());
}

void printTail(const dicom::GenericHeader& h) {
  std::printf("private elements: %zu\n", h.privateElements.size());
  for (const auto& [tag, value] : h.privateElements) std::printf("  %s = %s\n", tag.c_str(), value.c_str());
  std::printf("warnings: %zu\n", h.warnings.size());
  for (const auto& w : h.warnings) std::printf("  %s\n", w.c_str());
}

void printGeometry(const dicom::SeriesGeometry& g) {
  std::printf("volume geometry: %s\n", g.valid ? "valid" : "not valid");
  if (!g.valid) return;
  std::printf("  size: %d x %d x %d (columns, rows, slices)\n", g.size[0], g.size[1], g.size[2]);
  std::printf("  spacing: %s\n  origin: %s\n", vec(g.spacing).c_str(), vec(g.origin).c_str());
  std::printf("  row axis: %s\n  column axis: %s\n  slice axis: %s\n", vec(g.axes[0]).c_str(), vec(g.axes[1]).c_str(),
              vec(g.axes[2]).c_str());
  std::printf("  gantry tilt: %s\n", opt(g.gantryTilt).c_str());
}

void printHeader(const dicom::GenericHeader& h) {
  printIdentity(h);
  std::printf("instances: %zu\n", h.instances.size());
  for (size_t i = 0; i < h.instances.size(); ++i) printInstance(i, h.instances[i]);
  printTail(h);
}

// Returns false when the file is unreadable.
bool inspectFile(const fs::path& path, bool xml) {
  const dicom::InstanceFile file = dicom::InstanceFile::open(path);
  if (xml) {
    std::fputs(dicom::seriesXmlString(file.header()).c_str(), stdout);
    return true;
  }
  std::printf("file: %s\n", path.c_str());
  printHeader(file.header());
  return true;
}

bool inspectDirectory(const fs::path& dir, bool xml, const std::string& seriesUid) {
  dicom::AssembleOptions options;
  options.seriesInstanceUid = seriesUid;
  const dicom::AssembledSeries series = dicom::assembleSeries(dicom::collectFiles({dir}), options);
  if (xml) {
    std::fputs(dicom::seriesXmlString(series.header).c_str(), stdout);
  } else {
    std::printf("directory: %s\n", dir.c_str());
    printHeader(series.header);
    printGeometry(series.header.geometry);
    std::printf("issues: %zu\n", series.issues.size());
    for (const auto& issue : series.issues)
      std::printf("  %s %s: %s\n", issue.severity == dicom::Severity::Error ? "error" : "warning", issue.code.c_str(),
                  issue.message.c_str());
  }
  for (const auto& issue : series.issues)
    if (issue.severity == dicom::Severity::Error)
      std::fprintf(stderr, "divitor inspect: %s: %s: %s\n", dir.c_str(), issue.code.c_str(), issue.message.c_str());
  return series.ok();
}

int runInspect(const std::vector<std::string>& argv) {
  if (!argv.empty() && (argv[0] == "--help" || argv[0] == "-h")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  const Args args(argv, {"series"}, {"xml", "dcmtk-warnings"});
  if (args.positionals().empty()) throwUsage(std::string("no FILE or DIR given\n") + kUsage);
  // DIVITOR reports what is wrong itself; DCMTK's parser chatter only on request.
  OFLog::configure(args.has("dcmtk-warnings") ? OFLogger::WARN_LOG_LEVEL : OFLogger::FATAL_LOG_LEVEL);
  const bool xml = args.has("xml");
  int status = 0;
  bool first = true;
  for (const auto& arg : args.positionals()) {
    if (!xml && !first) std::printf("\n");
    first = false;
    try {
      const fs::path path(arg);
      const bool ok = fs::is_directory(path) ? inspectDirectory(path, xml, args.value("series").value_or(""))
                                             : inspectFile(path, xml);
      if (!ok) status = 1;
    } catch (const Error& e) {
      if (e.kind() == ErrorKind::Usage) throw;
      std::fflush(stdout);
      std::fprintf(stderr, "divitor inspect: %s: %s\n", kindName(e.kind()), e.what());
      status = std::max(status, exitCode(e.kind()));
    }
  }
  return status;
}

const Registration reg{"inspect", "print the generic header of DICOM files or of a series directory", runInspect};

}  // namespace

}  // namespace divitor::cli
