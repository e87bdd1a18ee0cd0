#pragma once
// Plain text: what a name or value read from outside (a batch file, a clinic's field, the
// lab's clinic names) must be before it goes into a path, a log line or the index: no
// control character (C0 or DEL), at most a given number of bytes. Whether it may be empty
// is the caller's rule, written where it is stated.
#include <cstddef>
#include <string_view>

namespace divitor::vocabulary {

bool isPlainText(std::string_view text, std::size_t maxSize);

}  // namespace divitor::vocabulary
