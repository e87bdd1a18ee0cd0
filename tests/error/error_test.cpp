#include "core/error/error.h"

#include <gtest/gtest.h>

namespace divitor {

TEST(Error, MessageNamesWhereAndWhat) {
  try {
    throwBadInput("a.dcm", "(0028,0010) Rows: missing");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_STREQ(e.what(), "a.dcm: (0028,0010) Rows: missing");
    EXPECT_EQ(e.where(), "a.dcm");
    EXPECT_EQ(exitCode(e.kind()), 1);
  }
}

TEST(Error, UsageExitsTwo) {
  try {
    throwUsage("option --out is required");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(exitCode(e.kind()), 2);
    EXPECT_STREQ(e.what(), "option --out is required");
  }
}

TEST(Error, IoAppendsSystemReason) {
  errno = ENOSPC;
  try {
    throwIo("/x/y", "write failed");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos);
  }
}

}  // namespace divitor
