#include "core/protocol/exam_xml.h"

#include <cstdio>
#include <ctime>

#include "core/batch/exam_code.h"
#include "core/error/error.h"
#include "core/protocol/xml_attributes.h"

namespace divitor::protocol {

std::string isoTimestamp(archive::Timestamp t) {
  const std::time_t seconds = static_cast<std::time_t>(t >= 0 ? t / 1000 : (t - 999) / 1000);
  const int millis = static_cast<int>(t - static_cast<archive::Timestamp>(seconds) * 1000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char out[96];
  std::snprintf(out, sizeof out, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, millis);
  return out;
}

std::optional<archive::Timestamp> parseIsoTimestamp(std::string_view text) {
  // Exactly YYYY-MM-DDTHH:MM:SS.mmmZ (24 characters).
  if (text.size() != 24) return std::nullopt;
  static constexpr std::string_view pattern = "dddd-dd-ddTdd:dd:dd.dddZ";
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    const bool digit = text[i] >= '0' && text[i] <= '9';
    if (pattern[i] == 'd' ? !digit : text[i] != pattern[i]) return std::nullopt;
  }
  auto number = [&](std::size_t at, std::size_t n) {
    int v = 0;
    for (std::size_t i = at; i < at + n; ++i) v = v * 10 + (text[i] - '0');
    return v;
  };
  std::tm tm{};
  tm.tm_year = number(0, 4) - 1900;
  tm.tm_mon = number(5, 2) - 1;
  tm.tm_mday = number(8, 2);
  tm.tm_hour = number(11, 2);
  tm.tm_min = number(14, 2);
  tm.tm_sec = number(17, 2);
  const int millis = number(20, 3);
  if (tm.tm_mon > 11 || tm.tm_mday < 1 || tm.tm_mday > 31 || tm.tm_hour > 23 || tm.tm_min > 59 || tm.tm_sec > 60)
    return std::nullopt;
  const std::time_t seconds = timegm(&tm);
  return static_cast<archive::Timestamp>(seconds) * 1000 + millis;
}

namespace {

std::string optionalText(const batch::StrictXml& xml, pugi::xml_node node, const char* name) {
  return xml.text(node, name).value_or("");
}

archive::Timestamp timestampAttribute(const batch::StrictXml& xml, pugi::xml_node node, const char* name) {
  const auto text = xml.text(node, name);
  if (!text) return 0;
  const auto t = parseIsoTimestamp(*text);
  if (!t) xml.failAttribute(node, name, "not a timestamp YYYY-MM-DDTHH:MM:SS.mmmZ");
  return *t;
}

}  // namespace

void appendExam(pugi::xml_node parent, const archive::ExamRecord& exam) {
  pugi::xml_node node = parent.append_child("exam");
  node.append_attribute("code") = exam.code.c_str();
  node.append_attribute("state") = archive::examStateName(exam.state);
  setIfNotEmpty(node, "attention", exam.attention);
  if (exam.clinic) node.append_attribute("clinic") = exam.clinic->c_str();
  setIfNotEmpty(node, "patient-id", exam.patientId);
  setIfNotEmpty(node, "patient-name", exam.patientName);
  setIfNotEmpty(node, "study-date", exam.studyDate);
  setIfNotEmpty(node, "study-uid", exam.studyUid);
  setIfNotEmpty(node, "accession", exam.accessionNumber);
  node.append_attribute("created") = isoTimestamp(exam.createdAt).c_str();
  node.append_attribute("updated") = isoTimestamp(exam.updatedAt).c_str();
  if (exam.receipt) {
    const archive::Receipt& r = *exam.receipt;
    pugi::xml_node receipt = node.append_child("receipt");
    receipt.append_attribute("clinic") = r.clinic.c_str();
    setIfNotEmpty(receipt, "patient-id", r.patientId);
    setIfNotEmpty(receipt, "patient-name", r.patientName);
    setIfNotEmpty(receipt, "received-date", r.receivedDate);
    setIfNotEmpty(receipt, "due-date", r.dueDate);
    setIfNotEmpty(receipt, "notes", r.notes);
    receipt.append_attribute("registered") = isoTimestamp(exam.receiptAt).c_str();
  }
  for (const auto& [name, value] : exam.supplementary) {
    pugi::xml_node field = node.append_child("field");
    field.append_attribute("name") = name.c_str();
    field.append_attribute("value") = value.c_str();
  }
}

archive::ExamRecord readExam(const batch::StrictXml& xml, pugi::xml_node node) {
  xml.allowOnly(node,
                {"code", "state", "attention", "clinic", "patient-id", "patient-name", "study-date", "study-uid",
                 "accession", "created", "updated"},
                {"receipt", "field"});
  archive::ExamRecord exam;
  exam.code = xml.requiredText(node, "code");
  if (!batch::isValidExamCode(exam.code)) xml.failAttribute(node, "code", "not a valid exam code");
  const auto state = archive::examStateFromName(xml.requiredText(node, "state"));
  if (!state) xml.failAttribute(node, "state", "unknown exam state");
  exam.state = *state;
  exam.attention = optionalText(xml, node, "attention");
  exam.clinic = xml.text(node, "clinic");
  exam.patientId = optionalText(xml, node, "patient-id");
  exam.patientName = optionalText(xml, node, "patient-name");
  exam.studyDate = optionalText(xml, node, "study-date");
  exam.studyUid = optionalText(xml, node, "study-uid");
  exam.accessionNumber = optionalText(xml, node, "accession");
  exam.createdAt = timestampAttribute(xml, node, "created");
  exam.updatedAt = timestampAttribute(xml, node, "updated");
  if (const pugi::xml_node r = xml.optionalChild(node, "receipt")) {
    xml.allowOnly(r, {"clinic", "patient-id", "patient-name", "received-date", "due-date", "notes", "registered"});
    archive::Receipt receipt;
    receipt.clinic = xml.requiredText(r, "clinic");
    receipt.patientId = optionalText(xml, r, "patient-id");
    receipt.patientName = optionalText(xml, r, "patient-name");
    receipt.receivedDate = optionalText(xml, r, "received-date");
    receipt.dueDate = optionalText(xml, r, "due-date");
    receipt.notes = optionalText(xml, r, "notes");
    exam.receiptAt = timestampAttribute(xml, r, "registered");
    exam.receipt = receipt;
  }
  for (pugi::xml_node f = node.child("field"); f; f = f.next_sibling("field")) {
    xml.allowOnly(f, {"name", "value"});
    const std::string name = xml.requiredText(f, "name");
    if (!exam.supplementary.emplace(name, xml.text(f, "value").value_or("")).second)
      xml.failAttribute(f, "name", "field given more than once");
  }
  return exam;
}

}  // namespace divitor::protocol
