#include "core/ingest/dataset_fingerprint.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "core/error/error.h"
#include "tests/testing/testing.h"

namespace divitor::ingest {
namespace {

namespace fs = std::filesystem;

std::string bytes(std::size_t n, unsigned seed) {
  std::string s(n, '\0');
  for (std::size_t i = 0; i < n; ++i) s[i] = static_cast<char>((i * 2654435761u + seed) >> 13);
  return s;
}

std::string fingerprintOf(const std::string& data) {
  DatasetFingerprint f;
  f.update(data.data(), data.size());
  return f.value();
}

TEST(DatasetFingerprint, KnownValuesAndFormat) {
  // XXH3-128 of the empty input and of "abc", as xxhsum -H2 prints them.
  EXPECT_EQ(fingerprintOf(""), "xxh3-128:99aa06d3014798d86001c324468d497f");
  EXPECT_EQ(fingerprintOf("abc"), "xxh3-128:06b05ab6733a618578af5f94892f3950");
}

TEST(DatasetFingerprint, StreamingInAnyChunksGivesTheWholeValue) {
  const std::string data = bytes(300'001, 7);
  DatasetFingerprint f;
  for (std::size_t at = 0, step = 1; at < data.size(); at += step, step = step * 3 + 1)
    f.update(data.data() + at, std::min(step, data.size() - at));
  EXPECT_EQ(f.value(), fingerprintOf(data));
  EXPECT_NE(fingerprintOf(data), fingerprintOf(data.substr(0, data.size() - 1)));
  std::string flipped = data;
  flipped[150'000] ^= 1;
  EXPECT_NE(fingerprintOf(flipped), fingerprintOf(data));
}

TEST(DatasetFingerprint, OfAFileFromTheDatasetOffset) {
  divitor::testing::TempDir dir;
  const std::string header = bytes(132, 1), dataset = bytes(200'000, 2);
  divitor::testing::writeFile(dir / "a.dcm", header + dataset);
  EXPECT_EQ(datasetFingerprint(dir / "a.dcm", header.size()), fingerprintOf(dataset));
  EXPECT_EQ(datasetFingerprint(dir / "a.dcm", 0), fingerprintOf(header + dataset));
  EXPECT_THROW(datasetFingerprint(dir / "missing.dcm", 0), Error);
}

TEST(DatasetFingerprint, SameDatasetBytesIgnoresTheHeaderAndComparesEveryByte) {
  divitor::testing::TempDir dir;
  const std::string dataset = bytes(150'000, 3);
  divitor::testing::writeFile(dir / "a", bytes(10, 4) + dataset);
  divitor::testing::writeFile(dir / "b", bytes(300, 5) + dataset);
  std::string last = dataset;
  last.back() ^= 1;
  divitor::testing::writeFile(dir / "c", bytes(10, 4) + last);
  divitor::testing::writeFile(dir / "d", bytes(10, 4) + dataset + "x");
  EXPECT_TRUE(sameDatasetBytes(dir / "a", 10, dir / "b", 300));
  EXPECT_FALSE(sameDatasetBytes(dir / "a", 10, dir / "c", 10));
  EXPECT_FALSE(sameDatasetBytes(dir / "a", 10, dir / "d", 10));
  EXPECT_FALSE(sameDatasetBytes(dir / "a", 10, dir / "b", 10'000'000));  // offset past the end
  EXPECT_THROW(sameDatasetBytes(dir / "a", 10, dir / "missing", 0), Error);
}

TEST(DatasetFingerprint, OnlyValuesOfOneAlgorithmAreComparable) {
  EXPECT_TRUE(comparableFingerprints("xxh3-128:00", "xxh3-128:11"));
  EXPECT_FALSE(comparableFingerprints("sha256:00", "xxh3-128:00"));
  EXPECT_FALSE(comparableFingerprints("", "xxh3-128:00"));
  EXPECT_FALSE(comparableFingerprints("", ""));
}

}  // namespace
}  // namespace divitor::ingest
