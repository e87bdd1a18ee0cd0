#pragma once
// ../shared/data/real-crowns-case0 for the tests that build casts from real crowns: absent,
// the test skips with a message, except in CI (CI=true), where it fails.
#include <cstdlib>
#include <filesystem>
#include <string>

#include "tests/testing/testing.h"

#define DIVITOR_REQUIRE_REAL_CROWNS(var)                                                                    \
  const auto var##_data = ::divitor::testing::sharedDataDir();                                              \
  if (!var##_data || !std::filesystem::is_directory(*var##_data / "real-crowns-case0")) {                   \
    const char* var##_ci = std::getenv("CI");                                                               \
    if (var##_ci && std::string(var##_ci) == "true") FAIL() << "../shared/data/real-crowns-case0 is absent"; \
    GTEST_SKIP() << "../shared/data/real-crowns-case0 is absent: real-crown tests not run";                 \
  }                                                                                                         \
  const std::filesystem::path var = *var##_data / "real-crowns-case0"
