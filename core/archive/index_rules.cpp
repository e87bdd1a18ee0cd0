#include "core/archive/index_rules.h"

#include <algorithm>
#include <limits>

#include "core/batch/exam_code.h"
#include "core/error/error.h"

namespace divitor::archive {

bool isHexDigest(std::string_view text) {
  return text.size() == 64 &&
         std::all_of(text.begin(), text.end(), [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

void requireExamCode(const std::string& code) {
  if (!batch::isValidExamCode(code)) throwBadInput("exam " + code, "not a valid exam code");
}

Timestamp backoffUntil(Timestamp now, std::chrono::milliseconds backoff, int attempts) {
  const int doublings = std::clamp(attempts - 1, 0, 40);
  const long double delay = static_cast<long double>(backoff.count()) * static_cast<long double>(1ull << doublings);
  const long double limit = static_cast<long double>(std::numeric_limits<Timestamp>::max() - now);
  return delay >= limit ? std::numeric_limits<Timestamp>::max() : now + static_cast<Timestamp>(delay);
}

std::string clip(const std::string& text) { return text.size() <= kMaxErrorText ? text : text.substr(0, kMaxErrorText); }

std::string likeSubstringPattern(const std::string& text) {
  std::string pattern = "%";
  for (char c : text) {
    if (c == '%' || c == '_' || c == '\\') pattern += '\\';
    pattern += c;
  }
  return pattern + "%";
}

}  // namespace divitor::archive
