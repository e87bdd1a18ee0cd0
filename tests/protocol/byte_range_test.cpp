#include "core/protocol/byte_range.h"

#include <gtest/gtest.h>

namespace divitor::protocol {
namespace {

TEST(ByteRange, TheFormsOfOneRange) {
  EXPECT_EQ(parseByteRange("bytes=0-", 100), (ByteRange{0, 99}));
  EXPECT_EQ(parseByteRange("bytes=10-19", 100), (ByteRange{10, 19}));
  EXPECT_EQ(parseByteRange("bytes=90-500", 100), (ByteRange{90, 99}));
  EXPECT_EQ(parseByteRange("bytes=-10", 100), (ByteRange{90, 99}));
  EXPECT_EQ(parseByteRange("bytes=-1000", 100), (ByteRange{0, 99}));
  EXPECT_EQ(parseByteRange("bytes=99-", 100)->length(), 1u);
  EXPECT_EQ(contentRange(ByteRange{10, 19}, 100), "bytes 10-19/100");
}

TEST(ByteRange, UnsatisfiableOrMalformed) {
  for (const char* h : {"bytes=100-", "bytes=200-300", "bytes=20-10", "bytes=-0", "bytes=0-1,5-6", "bytes=a-",
                        "bytes=", "items=0-1", "bytes=1", "bytes=99999999999999999999-", "bytes= 1-2", "bytes=+1-2"})
    EXPECT_FALSE(parseByteRange(h, 100)) << h;
  EXPECT_FALSE(parseByteRange("bytes=0-", 0));
}

}  // namespace
}  // namespace divitor::protocol
