#include "core/config/config_location.h"

#include <cstdlib>

namespace divitor::config {

std::filesystem::path installedConfigFile() { return DIVITOR_INSTALLED_CONFIG; }

std::filesystem::path configFileOrDefault(const std::string& given) {
  if (!given.empty()) return given;
  if (const char* env = std::getenv("DIVITOR_CONFIG"); env && *env) return env;
  return installedConfigFile();
}

}  // namespace divitor::config
