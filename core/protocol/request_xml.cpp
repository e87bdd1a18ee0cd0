#include "core/protocol/request_xml.h"

#include <sstream>

#include "core/batch/exam_code.h"
#include "core/batch/strict_xml.h"
#include "core/error/error.h"
#include "core/protocol/xml_attributes.h"

namespace divitor::protocol {

namespace {

bool isNameCharacter(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
         c == '-';
}

bool isAlnum(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9'); }

bool isSafeName(std::string_view name) {
  if (name.empty() || name.size() > 64 || !isAlnum(name.front())) return false;
  for (char c : name)
    if (!isNameCharacter(c)) return false;
  return true;
}

// Reads one short text attribute: length-limited, no control characters (except in notes).
std::optional<std::string> shortText(const batch::StrictXml& xml, pugi::xml_node node, const char* name,
                                     std::size_t maxBytes = kMaxTextBytes, bool allowLineBreaks = false) {
  auto value = xml.text(node, name);
  if (!value) return std::nullopt;
  if (value->size() > maxBytes)
    xml.failAttribute(node, name, "longer than " + std::to_string(maxBytes) + " bytes");
  for (char c : *value) {
    const auto u = static_cast<unsigned char>(c);
    const bool lineBreak = c == '\n' || c == '\r' || c == '\t';
    if ((u < 0x20 && !(allowLineBreaks && lineBreak)) || u == 0x7f)
      xml.failAttribute(node, name, "control characters are not allowed");
  }
  return value;
}

std::string requiredExamCode(const batch::StrictXml& xml, pugi::xml_node node, const char* name) {
  const std::string code = xml.requiredText(node, name);
  if (!batch::isValidExamCode(code))
    xml.failAttribute(node, name, "not a valid exam code (1..64 of A-Z a-z 0-9 . _ -, not starting with . or -)");
  return code;
}

std::optional<std::string> optionalDate(const batch::StrictXml& xml, pugi::xml_node node, const char* name) {
  auto value = xml.text(node, name);
  if (value && !isValidDate(*value)) xml.failAttribute(node, name, "not a date YYYYMMDD");
  return value;
}

QueryExamsRequest readQuery(const batch::StrictXml& xml, pugi::xml_node node) {
  xml.allowOnly(node, {"code", "patient-id", "patient-name", "date-from", "date-to", "state", "clinic", "offset",
                       "limit"});
  QueryExamsRequest q;
  if (auto code = xml.text(node, "code")) q.code = requiredExamCode(xml, node, "code");
  q.patientId = shortText(xml, node, "patient-id");
  q.patientName = shortText(xml, node, "patient-name");
  q.dateFrom = optionalDate(xml, node, "date-from");
  q.dateTo = optionalDate(xml, node, "date-to");
  if (q.dateFrom && q.dateTo && *q.dateFrom > *q.dateTo)
    xml.failAttribute(node, "date-to", "before date-from");
  if (auto state = xml.text(node, "state")) {
    q.state = archive::examStateFromName(*state);
    if (!q.state) xml.failAttribute(node, "state", "unknown exam state");
  }
  if (auto clinic = xml.text(node, "clinic")) {
    if (!isValidClinicName(*clinic)) xml.failAttribute(node, "clinic", "not a valid clinic name");
    q.clinic = clinic;
  }
  q.offset = static_cast<int>(xml.integer(node, "offset", 0, 1000000000).value_or(0));
  if (auto limit = xml.integer(node, "limit", 1, 100000)) q.limit = static_cast<int>(*limit);
  return q;
}

RegisterReceiptRequest readReceipt(const batch::StrictXml& xml, pugi::xml_node node) {
  xml.allowOnly(node, {"exam", "clinic", "patient-id", "patient-name", "received-date", "due-date", "notes"});
  RegisterReceiptRequest r;
  r.exam = requiredExamCode(xml, node, "exam");
  r.receipt.clinic = xml.requiredText(node, "clinic");
  if (!isValidClinicName(r.receipt.clinic)) xml.failAttribute(node, "clinic", "not a valid clinic name");
  r.receipt.patientId = shortText(xml, node, "patient-id").value_or("");
  r.receipt.patientName = shortText(xml, node, "patient-name").value_or("");
  r.receipt.receivedDate = optionalDate(xml, node, "received-date").value_or("");
  r.receipt.dueDate = optionalDate(xml, node, "due-date").value_or("");
  r.receipt.notes = shortText(xml, node, "notes", kMaxNotesBytes, true).value_or("");
  return r;
}

SetFieldsRequest readSetFields(const batch::StrictXml& xml, pugi::xml_node node) {
  xml.allowOnly(node, {"exam"}, {"field"});
  SetFieldsRequest s;
  s.exam = requiredExamCode(xml, node, "exam");
  for (pugi::xml_node f = node.child("field"); f; f = f.next_sibling("field")) {
    xml.allowOnly(f, {"name", "value"});
    if (s.fields.size() == kMaxRequestFields)
      xml.fail(f, "more than " + std::to_string(kMaxRequestFields) + " fields");
    const std::string name = xml.requiredText(f, "name");
    if (!isValidFieldName(name)) xml.failAttribute(f, "name", "not a valid field name (1..64 of A-Z a-z 0-9 . _ -)");
    const std::string value = shortText(xml, f, "value", kMaxFieldValueBytes, true).value_or("");
    if (!s.fields.emplace(name, value).second) xml.failAttribute(f, "name", "field given more than once");
  }
  if (s.fields.empty()) xml.fail(node, "needs at least one <field>");
  return s;
}

void setIf(pugi::xml_node node, const char* name, const std::optional<std::string>& value) {
  if (value) node.append_attribute(name) = value->c_str();
}

struct RequestWriter {
  mutable pugi::xml_node root;
  void operator()(const QueryExamsRequest& q) const {
    pugi::xml_node n = root.append_child("query-exams");
    setIf(n, "code", q.code);
    setIf(n, "patient-id", q.patientId);
    setIf(n, "patient-name", q.patientName);
    setIf(n, "date-from", q.dateFrom);
    setIf(n, "date-to", q.dateTo);
    if (q.state) n.append_attribute("state") = archive::examStateName(*q.state);
    setIf(n, "clinic", q.clinic);
    if (q.offset != 0) n.append_attribute("offset") = q.offset;
    if (q.limit) n.append_attribute("limit") = *q.limit;
  }
  void operator()(const ExamManifestRequest& m) const {
    root.append_child("exam-manifest").append_attribute("exam") = m.exam.c_str();
  }
  void operator()(const RegisterReceiptRequest& r) const {
    pugi::xml_node n = root.append_child("register-receipt");
    n.append_attribute("exam") = r.exam.c_str();
    n.append_attribute("clinic") = r.receipt.clinic.c_str();
    setIfNotEmpty(n, "patient-id", r.receipt.patientId);
    setIfNotEmpty(n, "patient-name", r.receipt.patientName);
    setIfNotEmpty(n, "received-date", r.receipt.receivedDate);
    setIfNotEmpty(n, "due-date", r.receipt.dueDate);
    setIfNotEmpty(n, "notes", r.receipt.notes);
  }
  void operator()(const SetFieldsRequest& s) const {
    pugi::xml_node n = root.append_child("set-fields");
    n.append_attribute("exam") = s.exam.c_str();
    for (const auto& [name, value] : s.fields) {
      pugi::xml_node f = n.append_child("field");
      f.append_attribute("name") = name.c_str();
      f.append_attribute("value") = value.c_str();
    }
  }
};

}  // namespace

bool isValidFieldName(std::string_view name) { return isSafeName(name); }
bool isValidClinicName(std::string_view name) { return isSafeName(name); }

bool isValidDate(std::string_view d) {
  if (d.size() != 8) return false;
  for (char c : d)
    if (c < '0' || c > '9') return false;
  const int year = std::stoi(std::string(d.substr(0, 4)));
  const int month = std::stoi(std::string(d.substr(4, 2)));
  const int day = std::stoi(std::string(d.substr(6, 2)));
  if (year < 1900 || month < 1 || month > 12 || day < 1) return false;
  static constexpr int days[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  return day <= days[month - 1] + (month == 2 && leap ? 1 : 0);
}

Request parseRequest(std::string_view text, const std::string& where, std::size_t maxBytes) {
  const batch::StrictXml xml(text, where, "divitor-request", batch::XmlLimits{maxBytes, 4});
  const pugi::xml_node root = xml.root();
  xml.allowOnly(root, {"version"}, {"query-exams", "exam-manifest", "register-receipt", "set-fields"});
  const std::string version = xml.requiredText(root, "version");
  if (version != kProtocolVersion)
    throwUnsupported(where + ":" + std::to_string(xml.line(root)),
                     "protocol version " + version + " (this server speaks " + kProtocolVersion + ")");
  pugi::xml_node body;
  for (pugi::xml_node child = root.first_child(); child; child = child.next_sibling()) {
    if (child.type() != pugi::node_element) continue;
    if (body) xml.fail(child, "a request holds exactly one request element");
    body = child;
  }
  if (!body) xml.fail(root, "no request element");
  const std::string_view name = body.name();
  if (name == "query-exams") return readQuery(xml, body);
  if (name == "exam-manifest") {
    xml.allowOnly(body, {"exam"});
    return ExamManifestRequest{requiredExamCode(xml, body, "exam")};
  }
  if (name == "register-receipt") return readReceipt(xml, body);
  return readSetFields(xml, body);
}

std::string requestXml(const Request& request) {
  pugi::xml_document doc;
  pugi::xml_node decl = doc.append_child(pugi::node_declaration);
  decl.append_attribute("version") = "1.0";
  decl.append_attribute("encoding") = "UTF-8";
  pugi::xml_node root = doc.append_child("divitor-request");
  root.append_attribute("version") = kProtocolVersion;
  std::visit(RequestWriter{root}, request);
  std::ostringstream out;
  doc.save(out, "  ", pugi::format_indent | pugi::format_no_declaration);
  return out.str();
}

}  // namespace divitor::protocol
