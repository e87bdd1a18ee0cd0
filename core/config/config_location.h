#pragma once
// Where a daemon or verb finds its config when no --config is given.
#include <filesystem>
#include <string>

namespace divitor::config {

// The installed config: SYSCONFDIR/divitor/divitor.xml (/etc/divitor/divitor.xml for the
// package), fixed at configure time.
std::filesystem::path installedConfigFile();

// `given` when not empty (--config FILE), else $DIVITOR_CONFIG when set and not empty
// (tests and second instances), else installedConfigFile().
std::filesystem::path configFileOrDefault(const std::string& given);

}  // namespace divitor::config
