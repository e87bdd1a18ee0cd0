#include "core/config/arch_rules.h"

#include <algorithm>
// GCC 12 reports a false maybe-uninitialized inside <regex> when built with sanitizers.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <regex>
#pragma GCC diagnostic pop

namespace divitor::config {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool matches(const ArchRule& rule, const std::string& value) {
  if (value.empty()) return false;
  if (rule.isRegex)
    return std::regex_search(value, std::regex(rule.pattern, std::regex::ECMAScript | std::regex::icase));
  return lower(value).find(lower(rule.pattern)) != std::string::npos;
}

}  // namespace

std::optional<std::string> archRegexError(const std::string& pattern) {
  try {
    std::regex(pattern, std::regex::ECMAScript | std::regex::icase);
  } catch (const std::regex_error& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}

const char* archFieldName(ArchField field) {
  switch (field) {
    case ArchField::Any: return "any";
    case ArchField::SeriesDescription: return "series-description";
    case ArchField::ProtocolName: return "protocol-name";
    case ArchField::BodyPartExamined: return "body-part";
  }
  return "?";
}

std::vector<ArchRule> defaultArchRules() {
  using batch::Arch;
  auto sub = [](const char* p, Arch a) { return ArchRule{ArchField::Any, false, p, a}; };
  auto re = [](const char* p, Arch a) { return ArchRule{ArchField::Any, true, p, a}; };
  // Both jaws first: a description naming both must not fall to the first jaw it names.
  return {re("maxill.*mandib|mandib.*maxill", Arch::Both),
          sub("both", Arch::Both),
          sub("jaws", Arch::Both),
          sub("maxill", Arch::Maxillary),
          sub("upper", Arch::Maxillary),
          sub("superior", Arch::Maxillary),
          re("\\bmax\\b", Arch::Maxillary),
          sub("mandib", Arch::Mandible),
          sub("lower", Arch::Mandible),
          sub("inferior", Arch::Mandible)};
}

std::optional<batch::Arch> classifyArch(const std::vector<ArchRule>& rules, const ArchFields& fields) {
  for (const ArchRule& rule : rules) {
    const bool any = rule.field == ArchField::Any;
    if ((any || rule.field == ArchField::SeriesDescription) && matches(rule, fields.seriesDescription)) return rule.arch;
    if ((any || rule.field == ArchField::ProtocolName) && matches(rule, fields.protocolName)) return rule.arch;
    if ((any || rule.field == ArchField::BodyPartExamined) && matches(rule, fields.bodyPartExamined)) return rule.arch;
  }
  return std::nullopt;
}

}  // namespace divitor::config
