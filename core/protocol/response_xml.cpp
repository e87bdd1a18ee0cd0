#include "core/protocol/response_xml.h"

#include <charconv>
#include <sstream>

#include "core/batch/strict_xml.h"
#include "core/error/error.h"
#include "core/protocol/exam_manifest.h"
#include "core/protocol/exam_xml.h"
#include "core/protocol/xml_attributes.h"

namespace divitor::protocol {

namespace {

std::string formatDouble(double v) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

void appendSeries(pugi::xml_node parent, const SeriesSummary& s) {
  pugi::xml_node n = parent.append_child("series");
  n.append_attribute("uid") = s.uid.c_str();
  if (s.number) n.append_attribute("number") = *s.number;
  setIfNotEmpty(n, "modality", s.modality);
  setIfNotEmpty(n, "description", s.description);
  setIfNotEmpty(n, "arch", s.arch);
  n.append_attribute("state") = s.state.c_str();
  n.append_attribute("instances") = static_cast<long long>(s.instances);
  if (!s.header) return;
  const HeaderSummary& h = *s.header;
  pugi::xml_node header = n.append_child("header");
  setIfNotEmpty(header, "manufacturer", h.manufacturer);
  setIfNotEmpty(header, "model", h.model);
  setIfNotEmpty(header, "station", h.stationName);
  header.append_attribute("rows") = h.rows;
  header.append_attribute("columns") = h.columns;
  header.append_attribute("slices") = h.slices;
  if (h.spacing)
    header.append_attribute("spacing") =
        (formatDouble((*h.spacing)[0]) + " " + formatDouble((*h.spacing)[1]) + " " + formatDouble((*h.spacing)[2]))
            .c_str();
}

struct ResponseWriter {
  mutable pugi::xml_node root;
  void operator()(const ExamListResponse& r) const {
    pugi::xml_node n = root.append_child("exams");
    n.append_attribute("total") = static_cast<long long>(r.total);
    n.append_attribute("offset") = r.offset;
    n.append_attribute("limit") = r.limit;
    for (const archive::ExamRecord& e : r.exams) appendExam(n, e);
  }
  void operator()(const ManifestResponse& r) const {
    pugi::xml_node n = root.append_child("manifest");
    appendExam(n, r.exam);
    for (const SeriesSummary& s : r.series) appendSeries(n, s);
    for (const Measurement& m : r.measurements) appendMeasurement(n, m);
    for (const Artifact& a : r.files) appendArtifact(n, a);
    for (const MissingOutput& m : r.missing) appendMissing(n, m);
  }
  void operator()(const ExamUpdatedResponse& r) const {
    pugi::xml_node n =
        root.append_child(r.action == ExamUpdatedResponse::ReceiptRegistered ? "receipt-registered" : "fields-set");
    appendExam(n, r.exam);
  }
  void operator()(const ErrorResponse& r) const {
    pugi::xml_node n = root.append_child("error");
    n.append_attribute("code") = errorCodeName(r.code);
    n.append_attribute("message") = r.message.c_str();
  }
};

std::optional<std::array<double, 3>> parseSpacing(const batch::StrictXml& xml, pugi::xml_node node) {
  const auto text = xml.text(node, "spacing");
  if (!text) return std::nullopt;
  std::array<double, 3> v{};
  const char* p = text->data();
  const char* end = p + text->size();
  for (int i = 0; i < 3; ++i) {
    while (p < end && *p == ' ') ++p;
    const auto [next, ec] = std::from_chars(p, end, v[static_cast<std::size_t>(i)]);
    if (ec != std::errc()) xml.failAttribute(node, "spacing", "expected three numbers");
    p = next;
  }
  if (p != end) xml.failAttribute(node, "spacing", "expected three numbers");
  return v;
}

SeriesSummary readSeries(const batch::StrictXml& xml, pugi::xml_node n) {
  xml.allowOnly(n, {"uid", "number", "modality", "description", "arch", "state", "instances"}, {"header"});
  SeriesSummary s;
  s.uid = xml.requiredText(n, "uid");
  if (auto number = xml.integer(n, "number", -2147483648LL, 2147483647LL)) s.number = static_cast<int>(*number);
  s.modality = xml.text(n, "modality").value_or("");
  s.description = xml.text(n, "description").value_or("");
  s.arch = xml.text(n, "arch").value_or("");
  s.state = xml.requiredText(n, "state");
  s.instances = xml.integer(n, "instances", 0, 1LL << 40).value_or(0);
  if (const pugi::xml_node h = xml.optionalChild(n, "header")) {
    xml.allowOnly(h, {"manufacturer", "model", "station", "rows", "columns", "slices", "spacing"});
    HeaderSummary header;
    header.manufacturer = xml.text(h, "manufacturer").value_or("");
    header.model = xml.text(h, "model").value_or("");
    header.stationName = xml.text(h, "station").value_or("");
    header.rows = static_cast<int>(xml.integer(h, "rows", 0, 1 << 20).value_or(0));
    header.columns = static_cast<int>(xml.integer(h, "columns", 0, 1 << 20).value_or(0));
    header.slices = static_cast<int>(xml.integer(h, "slices", 0, 1 << 24).value_or(0));
    header.spacing = parseSpacing(xml, h);
    s.header = header;
  }
  return s;
}

ExamListResponse readExams(const batch::StrictXml& xml, pugi::xml_node n) {
  xml.allowOnly(n, {"total", "offset", "limit"}, {"exam"});
  ExamListResponse r;
  r.total = xml.integer(n, "total", 0, 1LL << 50).value_or(0);
  r.offset = static_cast<int>(xml.integer(n, "offset", 0, 1000000000).value_or(0));
  r.limit = static_cast<int>(xml.integer(n, "limit", 0, 100000).value_or(0));
  for (pugi::xml_node e = n.child("exam"); e; e = e.next_sibling("exam")) r.exams.push_back(readExam(xml, e));
  return r;
}

ManifestResponse readManifest(const batch::StrictXml& xml, pugi::xml_node n) {
  xml.allowOnly(n, {}, {"exam", "series", "measurement", "file", "missing"});
  ManifestResponse r;
  const pugi::xml_node exam = xml.optionalChild(n, "exam");
  if (!exam) xml.fail(n, "no <exam>");
  r.exam = readExam(xml, exam);
  for (pugi::xml_node c = n.first_child(); c; c = c.next_sibling()) {
    const std::string_view name = c.name();
    if (name == "series") r.series.push_back(readSeries(xml, c));
    if (name == "measurement") r.measurements.push_back(readMeasurement(xml, c));
    if (name == "file") r.files.push_back(readArtifact(xml, c));
    if (name == "missing") r.missing.push_back(readMissing(xml, c));
  }
  return r;
}

ExamUpdatedResponse readUpdated(const batch::StrictXml& xml, pugi::xml_node n, ExamUpdatedResponse::Action action) {
  xml.allowOnly(n, {}, {"exam"});
  const pugi::xml_node exam = xml.optionalChild(n, "exam");
  if (!exam) xml.fail(n, "no <exam>");
  return ExamUpdatedResponse{action, readExam(xml, exam)};
}

ErrorResponse readError(const batch::StrictXml& xml, pugi::xml_node n) {
  xml.allowOnly(n, {"code", "message"});
  const auto code = errorCodeFromName(xml.requiredText(n, "code"));
  if (!code) xml.failAttribute(n, "code", "unknown error code");
  return ErrorResponse{*code, xml.text(n, "message").value_or("")};
}

}  // namespace

std::string responseXml(const Response& response) {
  pugi::xml_document doc;
  pugi::xml_node decl = doc.append_child(pugi::node_declaration);
  decl.append_attribute("version") = "1.0";
  decl.append_attribute("encoding") = "UTF-8";
  pugi::xml_node root = doc.append_child("divitor-response");
  root.append_attribute("version") = kProtocolVersion;
  std::visit(ResponseWriter{root}, response);
  std::ostringstream out;
  doc.save(out, "  ", pugi::format_indent | pugi::format_no_declaration);
  return out.str();
}

Response parseResponse(std::string_view text, const std::string& where, std::size_t maxBytes) {
  const batch::StrictXml xml(text, where, "divitor-response", batch::XmlLimits{maxBytes, 8});
  const pugi::xml_node root = xml.root();
  xml.allowOnly(root, {"version"}, {"exams", "manifest", "receipt-registered", "fields-set", "error"});
  const std::string version = xml.requiredText(root, "version");
  if (version != kProtocolVersion) xml.failAttribute(root, "version", "not protocol version 1");
  pugi::xml_node body;
  for (pugi::xml_node child = root.first_child(); child; child = child.next_sibling()) {
    if (child.type() != pugi::node_element) continue;
    if (body) xml.fail(child, "a response holds exactly one response element");
    body = child;
  }
  if (!body) xml.fail(root, "no response element");
  const std::string_view name = body.name();
  if (name == "exams") return readExams(xml, body);
  if (name == "manifest") return readManifest(xml, body);
  if (name == "receipt-registered") return readUpdated(xml, body, ExamUpdatedResponse::ReceiptRegistered);
  if (name == "fields-set") return readUpdated(xml, body, ExamUpdatedResponse::FieldsSet);
  return readError(xml, body);
}

}  // namespace divitor::protocol
