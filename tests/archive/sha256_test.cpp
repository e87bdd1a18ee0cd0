#include "core/archive/sha256.h"

#include <gtest/gtest.h>

#include "core/archive/api_key.h"
#include "core/error/error.h"
#include "tests/testing/testing.h"

namespace divitor::archive {
namespace {

TEST(Sha256, KnownVectors) {
  // FIPS 180-2 test vectors.
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256, StreamingEqualsOneShotAndFile) {
  std::string data;
  for (int i = 0; i < 200000; ++i) data += static_cast<char>(i * 31);
  Sha256 h;
  h.update(data.substr(0, 7));
  h.update(data.substr(7));
  const std::string streamed = h.hexDigest();
  EXPECT_EQ(streamed, sha256Hex(data));
  testing::TempDir dir;
  testing::writeFile(dir / "f.bin", data);
  EXPECT_EQ(sha256FileHex(dir / "f.bin"), streamed);
  EXPECT_THROW(sha256FileHex(dir / "missing"), Error);
}

TEST(ApiKey, RandomHexAndHashed) {
  const std::string a = newApiKey(), b = newApiKey();
  EXPECT_EQ(a.size(), 64u);
  EXPECT_NE(a, b);
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_EQ(apiKeyHash(a), sha256Hex(a));
  EXPECT_NE(apiKeyHash(a), a);
}

}  // namespace
}  // namespace divitor::archive
