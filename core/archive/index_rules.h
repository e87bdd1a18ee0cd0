#pragma once
// Rules both index backends apply the same way: what a name or key hash may be, how long
// a stored error text is, when a lease ends, how long a retry waits.
#include <chrono>
#include <cstddef>
#include <string>
#include <string_view>

#include "core/archive/records.h"

namespace divitor::archive {

inline constexpr std::size_t kMaxErrorText = 4000;

bool isHexDigest(std::string_view text);                      // 64 lower-case hex digits
void requireExamCode(const std::string& code);                // BadInput unless isValidExamCode
inline Timestamp leaseEnd(Timestamp now, std::chrono::milliseconds lease) { return now + lease.count(); }
// now + backoff * 2^(attempts-1), saturating instead of overflowing.
Timestamp backoffUntil(Timestamp now, std::chrono::milliseconds backoff, int attempts);
std::string clip(const std::string& text);  // at most kMaxErrorText bytes
// "%text%" for LIKE ... ESCAPE '\': %, _ and \ in the text match only themselves.
std::string likeSubstringPattern(const std::string& text);

}  // namespace divitor::archive
