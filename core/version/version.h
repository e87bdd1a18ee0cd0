#pragma once
// The version of this build: the project version and the git revision it was configured
// from (CMake writes both at configure time, cmake/Version.cmake).
#include <string>
#include <string_view>

namespace divitor {

std::string_view versionNumber();  // e.g. "0.1.0"
std::string_view gitRevision();    // e.g. "e1c8bd2a91f0" or "e1c8bd2a91f0-dirty"; "unknown" outside git
// What `PROGRAM --version` prints: "divitor-scp 0.1.0 (git e1c8bd2a91f0)".
std::string versionLine(std::string_view program);

}  // namespace divitor
