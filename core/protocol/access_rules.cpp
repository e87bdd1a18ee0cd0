#include "core/protocol/access_rules.h"

#include <algorithm>
#include <cctype>

namespace divitor::protocol {

bool maySeeExam(const Caller& caller, const archive::ExamRecord& exam) {
  if (caller.role == archive::ClinicRole::Lab) return true;
  return exam.clinic.has_value() && !caller.clinic.empty() && *exam.clinic == caller.clinic;
}

bool mayChangeExams(const Caller& caller) { return caller.role == archive::ClinicRole::Lab; }

std::optional<archive::ExamQuery> scopeQuery(const Caller& caller, archive::ExamQuery query) {
  if (caller.role == archive::ClinicRole::Lab) return query;
  if (caller.clinic.empty()) return std::nullopt;
  if (query.clinic && *query.clinic != caller.clinic) return std::nullopt;
  query.clinic = caller.clinic;
  return query;
}

std::optional<std::string> bearerKey(std::string_view authorization) {
  static constexpr std::string_view scheme = "bearer ";
  if (authorization.size() <= scheme.size()) return std::nullopt;
  for (std::size_t i = 0; i < scheme.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(authorization[i])) != scheme[i]) return std::nullopt;
  std::string_view key = authorization.substr(scheme.size());
  while (!key.empty() && key.front() == ' ') key.remove_prefix(1);
  while (!key.empty() && key.back() == ' ') key.remove_suffix(1);
  if (key.empty() || key.size() > 256) return std::nullopt;
  const bool token68 = std::all_of(key.begin(), key.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '~' || c == '+' || c == '/' ||
           c == '=' || c == '-';
  });
  if (!token68) return std::nullopt;
  return std::string(key);
}

}  // namespace divitor::protocol
