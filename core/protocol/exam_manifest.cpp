#include "core/protocol/exam_manifest.h"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "core/archive/sha256.h"
#include "core/batch/atomic_file.h"
#include "core/batch/exam_code.h"
#include "core/error/error.h"

namespace divitor::protocol {

namespace {

bool isSegmentCharacter(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
         c == '-';
}

bool isValidSegment(std::string_view s) {
  if (s.empty() || s.size() > 64 || s.front() == '.' || s.front() == '-') return false;
  return std::all_of(s.begin(), s.end(), isSegmentCharacter);
}

}  // namespace

bool isValidArtifactName(std::string_view name) {
  if (name.empty() || name.size() > 200) return false;
  std::size_t start = 0;
  while (true) {
    const std::size_t slash = name.find('/', start);
    const std::string_view segment = name.substr(start, slash == std::string_view::npos ? name.npos : slash - start);
    if (!isValidSegment(segment)) return false;
    if (slash == std::string_view::npos) return true;
    start = slash + 1;
  }
}

bool isValidSha256Hex(std::string_view hex) {
  return hex.size() == 64 &&
         std::all_of(hex.begin(), hex.end(), [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

void appendMeasurement(pugi::xml_node parent, const Measurement& m) {
  pugi::xml_node n = parent.append_child("measurement");
  n.append_attribute("name") = m.name.c_str();
  if (!m.arch.empty()) n.append_attribute("arch") = m.arch.c_str();
  if (m.tooth) n.append_attribute("tooth") = m.tooth;
  if (m.absent.empty()) n.append_attribute("value") = m.value.c_str();
  else n.append_attribute("absent") = m.absent.c_str();
  if (!m.unit.empty()) n.append_attribute("unit") = m.unit.c_str();
}

void appendArtifact(pugi::xml_node parent, const Artifact& a) {
  pugi::xml_node n = parent.append_child("file");
  n.append_attribute("name") = a.name.c_str();
  n.append_attribute("size") = static_cast<long long>(a.size);
  n.append_attribute("sha256") = a.sha256.c_str();
}

Measurement readMeasurement(const batch::StrictXml& xml, pugi::xml_node node) {
  xml.allowOnly(node, {"name", "arch", "tooth", "value", "absent", "unit"});
  Measurement m;
  m.name = xml.requiredText(node, "name");
  m.arch = xml.text(node, "arch").value_or("");
  if (!m.arch.empty() && m.arch != "maxillary" && m.arch != "mandible" && m.arch != "both")
    xml.failAttribute(node, "arch", "not maxillary, mandible or both");
  m.tooth = static_cast<int>(xml.integer(node, "tooth", 11, 48).value_or(0));
  const auto value = xml.text(node, "value");
  const auto absent = xml.text(node, "absent");
  if (value.has_value() == absent.has_value()) xml.failAttribute(node, "value", "give either a value or absent=\"reason\"");
  if (value && value->empty()) xml.failAttribute(node, "value", "empty");
  if (absent && absent->empty()) xml.failAttribute(node, "absent", "empty reason");
  m.value = value.value_or("");
  m.absent = absent.value_or("");
  m.unit = xml.text(node, "unit").value_or("");
  return m;
}

void appendMissing(pugi::xml_node parent, const MissingOutput& m) {
  pugi::xml_node n = parent.append_child("missing");
  n.append_attribute("output") = m.output.c_str();
  if (!m.arch.empty()) n.append_attribute("arch") = m.arch.c_str();
  n.append_attribute("stage") = m.stage.c_str();
  n.append_attribute("reason") = m.reason.c_str();
}

MissingOutput readMissing(const batch::StrictXml& xml, pugi::xml_node node) {
  xml.allowOnly(node, {"output", "arch", "stage", "reason"});
  MissingOutput m{xml.requiredText(node, "output"), xml.text(node, "arch").value_or(""), xml.requiredText(node, "stage"),
                  xml.requiredText(node, "reason")};
  if (!m.arch.empty() && m.arch != "maxillary" && m.arch != "mandible")
    xml.failAttribute(node, "arch", "not maxillary or mandible");
  return m;
}

Artifact readArtifact(const batch::StrictXml& xml, pugi::xml_node node) {
  xml.allowOnly(node, {"name", "size", "sha256"});
  Artifact a;
  a.name = xml.requiredText(node, "name");
  if (!isValidArtifactName(a.name) || a.name == kExamManifestFile)
    xml.failAttribute(node, "name", "not a valid artifact name");
  const auto size = xml.integer(node, "size", 0, 1LL << 50);
  if (!size) xml.failAttribute(node, "size", "missing");
  a.size = *size;
  a.sha256 = xml.requiredText(node, "sha256");
  if (!isValidSha256Hex(a.sha256)) xml.failAttribute(node, "sha256", "not 64 lower-case hex digits");
  return a;
}

std::string examManifestXml(const ExamManifest& manifest) {
  pugi::xml_document doc;
  pugi::xml_node decl = doc.append_child(pugi::node_declaration);
  decl.append_attribute("version") = "1.0";
  decl.append_attribute("encoding") = "UTF-8";
  pugi::xml_node root = doc.append_child("exam-manifest");
  root.append_attribute("version") = kExamManifestVersion;
  root.append_attribute("exam") = manifest.exam.c_str();
  for (const Measurement& m : manifest.measurements) appendMeasurement(root, m);
  for (const Artifact& a : manifest.files) appendArtifact(root, a);
  for (const MissingOutput& m : manifest.missing) appendMissing(root, m);
  std::ostringstream out;
  doc.save(out, "  ", pugi::format_indent | pugi::format_no_declaration);
  return out.str();
}

ExamManifest parseExamManifest(std::string_view text, const std::string& where) {
  const batch::StrictXml xml(text, where, "exam-manifest", batch::XmlLimits{kMaxManifestBytes, 2});
  const pugi::xml_node root = xml.root();
  xml.allowOnly(root, {"version", "exam"}, {"measurement", "file", "missing"});
  if (xml.requiredText(root, "version") != kExamManifestVersion)
    xml.failAttribute(root, "version", std::string("unsupported manifest version (expected ") + kExamManifestVersion + ")");
  ExamManifest manifest;
  manifest.exam = xml.requiredText(root, "exam");
  if (!batch::isValidExamCode(manifest.exam)) xml.failAttribute(root, "exam", "not a valid exam code");
  std::set<std::string> names;
  for (pugi::xml_node c = root.first_child(); c; c = c.next_sibling()) {
    const std::string_view name = c.name();
    if (name == "measurement") manifest.measurements.push_back(readMeasurement(xml, c));
    if (name == "missing") manifest.missing.push_back(readMissing(xml, c));
    if (name != "file") continue;
    manifest.files.push_back(readArtifact(xml, c));
    if (!names.insert(manifest.files.back().name).second) xml.failAttribute(c, "name", "listed more than once");
  }
  return manifest;
}

ExamManifest readExamManifest(const std::filesystem::path& examDir) {
  const std::filesystem::path file = examDir / kExamManifestFile;
  std::ifstream in(file, std::ios::binary);
  if (!in) throwIo(file.string(), "cannot open");
  std::string text;
  char buffer[65536];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxManifestBytes) throwBadInput(file.string(), "larger than the manifest limit");
  }
  return parseExamManifest(text, file.string());
}

void writeExamManifest(const std::filesystem::path& examDir, const ExamManifest& manifest) {
  batch::writeFileAtomically(examDir / kExamManifestFile, examManifestXml(manifest));
}

ExamManifest scanExamFolder(const std::filesystem::path& examDir, const std::string& exam,
                            std::vector<Measurement> measurements) {
  ExamManifest manifest{exam, std::move(measurements), {}, {}};
  for (const auto& entry : std::filesystem::recursive_directory_iterator(examDir)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = std::filesystem::relative(entry.path(), examDir).generic_string();
    if (name == kExamManifestFile) continue;
    if (!isValidArtifactName(name)) throwBadInput(entry.path().string(), "file name not allowed in an exam folder");
    manifest.files.push_back(Artifact{name, static_cast<std::int64_t>(entry.file_size()),
                                      archive::sha256FileHex(entry.path())});
  }
  std::sort(manifest.files.begin(), manifest.files.end(),
            [](const Artifact& a, const Artifact& b) { return a.name < b.name; });
  return manifest;
}

const Artifact* findArtifact(const ExamManifest& manifest, std::string_view name) {
  for (const Artifact& a : manifest.files)
    if (a.name == name) return &a;
  return nullptr;
}

}  // namespace divitor::protocol
