#pragma once
// The <exam> element shared by several responses, and UTC timestamps as ISO 8601.
#include <string>
#include <string_view>

#include <pugixml.hpp>

#include "core/archive/records.h"
#include "core/batch/strict_xml.h"

namespace divitor::protocol {

// "2026-12-13T07:17:31.123Z".
std::string isoTimestamp(archive::Timestamp t);
// Inverse of isoTimestamp (exactly that form); nullopt when malformed.
std::optional<archive::Timestamp> parseIsoTimestamp(std::string_view text);

void appendExam(pugi::xml_node parent, const archive::ExamRecord& exam);
// Reads an <exam> written by appendExam; throws BadInput through xml naming the line.
archive::ExamRecord readExam(const batch::StrictXml& xml, pugi::xml_node node);

}  // namespace divitor::protocol
