#include "core/batch/exam_code.h"

#include <algorithm>

namespace divitor::batch {

bool isValidExamCode(std::string_view code) {
  if (code.empty() || code.size() > 64 || code.front() == '.' || code.front() == '-') return false;
  return std::all_of(code.begin(), code.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
           c == '-';
  });
}

}  // namespace divitor::batch
