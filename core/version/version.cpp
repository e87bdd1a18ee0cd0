#include "core/version/version.h"

namespace divitor {

std::string_view versionNumber() { return DIVITOR_VERSION; }
std::string_view gitRevision() { return DIVITOR_GIT_REVISION; }

std::string versionLine(std::string_view program) {
  return std::string(program) + " " + std::string(versionNumber()) + " (git " + std::string(gitRevision()) + ")";
}

}  // namespace divitor
