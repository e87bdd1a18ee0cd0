#include "core/ortho/measurements_xml.h"

#include <cstdio>
#include <sstream>

#include <pugixml.hpp>

#include "core/batch/atomic_file.h"

namespace divitor::ortho {

namespace {

std::string fixed(double v, int decimals = 3) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string decimalsFor(const Measurement& m, double v) { return fixed(v, m.unit == "%" ? 2 : 3); }

void appendMeasurement(pugi::xml_node parent, const Measurement& m) {
  pugi::xml_node e = parent.append_child("measurement");
  e.append_attribute("name") = m.name.c_str();
  if (m.fdi) e.append_attribute("tooth") = m.fdi;
  e.append_attribute("unit") = m.unit.c_str();
  if (m.value) e.append_attribute("value") = decimalsFor(m, *m.value).c_str();
  else e.append_attribute("absent") = m.absentReason.c_str();
  for (const Landmark& l : m.landmarks) {
    pugi::xml_node p = e.append_child("landmark");
    p.append_attribute("name") = l.name.c_str();
    p.append_attribute("tooth") = l.fdi;
    if (l.otherFdi) p.append_attribute("other-tooth") = l.otherFdi;
    p.append_attribute("x") = fixed(l.position.x).c_str();
    p.append_attribute("y") = fixed(l.position.y).c_str();
    p.append_attribute("z") = fixed(l.position.z).c_str();
  }
}

void appendArch(pugi::xml_node root, const ArchMeasurements& a) {
  pugi::xml_node e = root.append_child("arch");
  e.append_attribute("name") = batch::archName(a.arch);
  std::string teeth;
  for (const ToothLandmarks& t : a.teeth) teeth += (teeth.empty() ? "" : " ") + std::to_string(t.fdi);
  e.append_attribute("teeth") = teeth.c_str();
  auto appendAxis = [&](const char* name, const OcclusalAxis& axis) {
    pugi::xml_node n = e.append_child(name);
    n.append_attribute("x") = fixed(axis.crown.x, 6).c_str();
    n.append_attribute("y") = fixed(axis.crown.y, 6).c_str();
    n.append_attribute("z") = fixed(axis.crown.z, 6).c_str();
    n.append_attribute("source") = axis.source.c_str();
    return n;
  };
  appendAxis("occlusal-axis", a.axis);
  if (a.alternative) appendAxis("alternative-axis", *a.alternative).append_attribute("lean-deg") = fixed(a.alternativeLeanDeg, 3).c_str();
  for (const Measurement& m : a.values) appendMeasurement(e, m);
}

// RFC 4180: quoted when it holds a comma, quote or line break.
std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string landmarkText(const std::vector<Landmark>& ls) {
  std::string s;
  for (const Landmark& l : ls) {
    if (!s.empty()) s += "; ";
    s += l.name + " " + std::to_string(l.fdi) + (l.otherFdi ? "/" + std::to_string(l.otherFdi) : "") + " (" +
         fixed(l.position.x) + " " + fixed(l.position.y) + " " + fixed(l.position.z) + ")";
  }
  return s;
}

void appendCsvRow(std::ostringstream& out, const Measurement& m) {
  out << csvField(m.arch) << ',' << (m.fdi ? std::to_string(m.fdi) : "") << ',' << csvField(m.name) << ','
      << (m.value ? decimalsFor(m, *m.value) : "") << ',' << csvField(m.unit) << ',' << csvField(m.absentReason) << ','
      << csvField(landmarkText(m.landmarks)) << "\r\n";
}

}  // namespace

std::string measurementsXml(const ExamMeasurements& exam) {
  pugi::xml_document doc;
  pugi::xml_node decl = doc.append_child(pugi::node_declaration);
  decl.append_attribute("version") = "1.0";
  decl.append_attribute("encoding") = "UTF-8";
  pugi::xml_node root = doc.append_child("measurements");
  root.append_attribute("format") = "divitor-measurements";
  root.append_attribute("version") = 1;
  root.append_attribute("length-unit") = "mm";
  for (const std::optional<ArchMeasurements>* a : {&exam.maxillary, &exam.mandible})
    if (*a) appendArch(root, **a);
  pugi::xml_node e = root.append_child("exam");
  for (const Measurement& m : exam.bolton) appendMeasurement(e, m);
  std::ostringstream out;
  doc.save(out, "  ");
  return out.str();
}

std::string measurementsCsv(const ExamMeasurements& exam) {
  std::ostringstream out;
  out << "arch,tooth,measurement,value,unit,absent_reason,landmarks\r\n";
  for (const std::optional<ArchMeasurements>* a : {&exam.maxillary, &exam.mandible})
    if (*a)
      for (const Measurement& m : (*a)->values) appendCsvRow(out, m);
  for (const Measurement& m : exam.bolton) appendCsvRow(out, m);
  return out.str();
}

void writeMeasurementsXml(const ExamMeasurements& exam, const std::filesystem::path& path) {
  batch::writeFileAtomically(path, measurementsXml(exam));
}

void writeMeasurementsCsv(const ExamMeasurements& exam, const std::filesystem::path& path) {
  batch::writeFileAtomically(path, measurementsCsv(exam));
}

}  // namespace divitor::ortho
