#pragma once
// series.xml: the generic header of a series as XML (format in README "DICOM input").
// Writing then reading gives back an identical GenericHeader (operator==): doubles are
// written in the shortest form that reads back to the same value, optional values
// are omitted when absent, and every field has its own attribute.
#include <filesystem>
#include <string>

#include "core/dicom/generic_header.h"

namespace divitor::dicom {

inline constexpr const char* kSeriesXmlVersion = "1";

std::string seriesXmlString(const GenericHeader& header);
// Written to PATH.tmp then renamed, so a reader never sees half a file. Throws Io.
void writeSeriesXml(const GenericHeader& header, const std::filesystem::path& path);

// Throws BadInput "WHERE:LINE: element <x> attribute y: ..." for malformed XML,
// missing required elements or attributes, and values that do not parse.
GenericHeader parseSeriesXml(const std::string& text, const std::string& where);
GenericHeader readSeriesXml(const std::filesystem::path& path);

}  // namespace divitor::dicom
