#include "core/vocabulary/uid.h"

namespace divitor::vocabulary {

bool isValidUid(std::string_view uid) {
  if (uid.empty() || uid.size() > 64) return false;
  bool componentEmpty = true;
  for (char c : uid) {
    if (c == '.') {
      if (componentEmpty) return false;
      componentEmpty = true;
    } else if (c >= '0' && c <= '9') {
      componentEmpty = false;
    } else {
      return false;
    }
  }
  return !componentEmpty;
}

}  // namespace divitor::vocabulary
