#pragma once
// Which arch a series shows, from its description fields: ordered rules, first match wins.
#include <optional>
#include <string>
#include <vector>

#include "core/batch/arch.h"

namespace divitor::config {

enum class ArchField { Any, SeriesDescription, ProtocolName, BodyPartExamined };
const char* archFieldName(ArchField field);  // "any", "series-description", "protocol-name", "body-part"

struct ArchRule {
  ArchField field = ArchField::Any;
  bool isRegex = false;  // false: case-insensitive substring; true: ECMAScript regex, case-insensitive, searched
  std::string pattern;   // non-empty; a regex must compile
  batch::Arch arch = batch::Arch::Maxillary;
  friend bool operator==(const ArchRule&, const ArchRule&) = default;
};

// both/jaws → both; maxill, upper, superior, \bmax\b → maxillary; mandib, lower, inferior → mandible.
std::vector<ArchRule> defaultArchRules();

struct ArchFields {
  std::string seriesDescription, protocolName, bodyPartExamined;
};

// nullopt when the pattern compiles as an arch-rule regex, else the compiler's message.
std::optional<std::string> archRegexError(const std::string& pattern);

// Precondition: every regex rule compiles (loadConfig checks). nullopt when no rule matches.
std::optional<batch::Arch> classifyArch(const std::vector<ArchRule>& rules, const ArchFields& fields);

}  // namespace divitor::config
