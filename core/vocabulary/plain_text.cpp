#include "core/vocabulary/plain_text.h"

#include <algorithm>

namespace divitor::vocabulary {

bool isPlainText(std::string_view text, std::size_t maxSize) {
  return text.size() <= maxSize &&
         std::none_of(text.begin(), text.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; });
}

}  // namespace divitor::vocabulary
