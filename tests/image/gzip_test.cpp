// Parallel gzip: one member that zlib, gzip(1) and our reader accept; corrupt data refused.
#include "core/image/gzip.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdio>
#include <random>

#include "core/error/error.h"
#include "tests/testing/testing.h"

namespace divitor {
namespace {

// CT-like bytes: a smooth pattern with noise, so that it compresses but not to nothing.
std::vector<uint8_t> sample(size_t n, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::vector<uint8_t> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = static_cast<uint8_t>((i / 97) % 200 + rng() % 8);
  return v;
}

std::vector<uint8_t> compress(const std::vector<uint8_t>& data, const GzipOptions& options) {
  testing::TempDir dir;
  const auto path = dir / "x.gz";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  writeGzip(data, f, path.string(), options);
  std::fclose(f);
  const std::string bytes = testing::readFile(path);
  return {bytes.begin(), bytes.end()};
}

// Inflates without ever resetting: succeeds only for a single gzip member.
std::vector<uint8_t> inflateSingleMember(const std::vector<uint8_t>& gz, size_t expected) {
  std::vector<uint8_t> out(expected + 1);
  z_stream z{};
  EXPECT_EQ(inflateInit2(&z, 15 + 16), Z_OK);
  z.next_in = const_cast<Bytef*>(gz.data());
  z.avail_in = static_cast<uInt>(gz.size());
  z.next_out = out.data();
  z.avail_out = static_cast<uInt>(out.size());
  EXPECT_EQ(inflate(&z, Z_FINISH), Z_STREAM_END);
  EXPECT_EQ(z.avail_in, 0u) << "bytes after the first gzip member";
  out.resize(out.size() - z.avail_out);
  inflateEnd(&z);
  return out;
}

TEST(Gzip, RoundTripsAtChunkBoundariesAndThreadCounts) {
  constexpr size_t chunk = 64 * 1024;
  for (size_t n : {size_t{0}, size_t{1}, chunk - 1, chunk, chunk + 1, 5 * chunk + 123}) {
    for (int threads : {1, 2, 3}) {
      const auto data = sample(n, static_cast<unsigned>(n));
      const auto gz = compress(data, {1, threads, chunk});
      EXPECT_EQ(inflateSingleMember(gz, n), data) << n << " bytes, " << threads << " threads";
      std::vector<uint8_t> back(n);
      gunzipInto(gz, back, "x.gz");
      EXPECT_EQ(back, data);
    }
  }
}

TEST(Gzip, Gzip1AcceptsTheStream) {
  const auto data = sample(300 * 1024, 5);
  testing::TempDir dir;
  const auto gz = compress(data, {6, 2, 64 * 1024});
  testing::writeFile(dir / "x.gz", std::string(gz.begin(), gz.end()));
  const auto r = testing::run({"gzip", "-dc", (dir / "x.gz").string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.out, std::string(data.begin(), data.end()));
}

TEST(Gzip, ReadsConcatenatedMembers) {
  const auto a = sample(1000, 1), b = sample(2000, 2);
  auto gz = compress(a, {});
  const auto gzb = compress(b, {});
  gz.insert(gz.end(), gzb.begin(), gzb.end());
  std::vector<uint8_t> back(3000);
  gunzipInto(gz, back, "x.gz");
  EXPECT_TRUE(std::equal(a.begin(), a.end(), back.begin()));
  EXPECT_TRUE(std::equal(b.begin(), b.end(), back.begin() + 1000));
}

void expectBadInput(const std::vector<uint8_t>& gz, size_t outSize, const std::string& fragment) {
  std::vector<uint8_t> out(outSize);
  try {
    gunzipInto(gz, out, "vol.raw.gz");
    ADD_FAILURE() << "accepted; expected: " << fragment;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_EQ(e.where(), "vol.raw.gz");
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(Gzip, RefusesTruncatedCorruptAndMisSizedData) {
  const auto data = sample(200 * 1024, 3);
  const auto gz = compress(data, {1, 2, 64 * 1024});
  for (size_t cut = 0; cut < gz.size(); cut += 997)
    expectBadInput(std::vector<uint8_t>(gz.begin(), gz.begin() + static_cast<long>(cut)), data.size(), "");
  auto flipped = gz;
  flipped[gz.size() - 6] ^= 0x55;  // inside the CRC
  expectBadInput(flipped, data.size(), "corrupt");
  expectBadInput(gz, data.size() - 1, "more than");
  expectBadInput(gz, data.size() + 1, "the header declares");
  auto garbage = gz;
  garbage.insert(garbage.end(), {'j', 'u', 'n', 'k'});
  expectBadInput(garbage, data.size(), "corrupt");
  expectBadInput({'n', 'o', 't', ' ', 'g', 'z'}, 10, "corrupt");
}

}  // namespace
}  // namespace divitor
