#pragma once
// ../shared/data/real-crowns-case0 for the tests that build casts from real crowns: absent,
// the test skips with a message, except in CI (CI=true), where it fails (testing.h).

#include "tests/testing/testing.h"

#define DIVITOR_REQUIRE_REAL_CROWNS(var) DIVITOR_REQUIRE_SHARED(var, "real-crowns-case0")
