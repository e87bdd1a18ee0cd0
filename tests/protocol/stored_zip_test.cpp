// The stored ZIP's layout: read back by Python's zipfile (small and forced-ZIP64 archives),
// and the 32-bit overflow of a large entry written as ZIP64 records.
#include <gtest/gtest.h>

#include <zlib.h>

#include "core/error/error.h"
#include "core/protocol/stored_zip.h"
#include "tests/testing/testing.h"

namespace divitor::testing {
namespace {

using protocol::layoutStoredZip;
using protocol::ZipEntry;

std::uint32_t crcOf(const std::string& s) {
  return static_cast<std::uint32_t>(crc32(0L, reinterpret_cast<const Bytef*>(s.data()), static_cast<uInt>(s.size())));
}

// The archive's bytes, its file segments read.
std::string materialize(const protocol::StoredZip& zip) {
  std::string out;
  for (const auto& s : zip.segments) out += s.file.empty() ? s.bytes : readFile(s.file);
  return out;
}

std::uint64_t le(const std::string& b, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(b[at + i]);
  return v;
}

std::vector<ZipEntry> entriesIn(const TempDir& dir, const std::map<std::string, std::string>& files) {
  std::vector<ZipEntry> entries;
  for (const auto& [name, bytes] : files) {
    const auto path = dir / ("f" + std::to_string(entries.size()));
    writeFile(path, bytes);
    entries.push_back({name, path, bytes.size(), protocol::fileCrc32(path)});
    EXPECT_EQ(entries.back().crc32, crcOf(bytes)) << name;
  }
  return entries;
}

TEST(StoredZip, PythonReadsBackEveryEntryPlainAndForcedZip64) {
  TempDir dir("divitor-zip");
  const std::map<std::string, std::string> files{
      {"E1/maxillary.ply", std::string(70000, 'p') + "x"}, {"E1/empty.csv", ""}, {"E1/teeth/16.stl", "tooth"}};
  for (bool zip64 : {false, true}) {
    const auto zip = layoutStoredZip(entriesIn(dir, files), zip64);
    const std::string bytes = materialize(zip);
    EXPECT_EQ(bytes.size(), zip.size);
    const auto path = dir / (zip64 ? "z64.zip" : "z.zip");
    writeFile(path, bytes);
    const RunResult r = run({"/usr/bin/python3", "-c",
                             "import sys, zipfile\n"
                             "z = zipfile.ZipFile(sys.argv[1])\n"
                             "assert z.testzip() is None\n"
                             "for i in z.infolist(): print(i.filename, i.file_size, i.compress_type, z.read(i)[-1:].decode() if i.file_size else '-')\n",
                             path.string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.out, "E1/empty.csv 0 0 -\nE1/maxillary.ply 70001 0 x\nE1/teeth/16.stl 5 0 h\n") << "zip64 " << zip64;
    EXPECT_EQ(run({"unzip", "-tq", path.string()}).exitCode, 0) << "zip64 " << zip64;
    // The same entries make the same bytes (a resumed Range continues the same archive).
    EXPECT_EQ(materialize(layoutStoredZip(entriesIn(dir, files), zip64)), bytes);
  }
}

TEST(StoredZip, AnEntryOf5GiBGetsZip64SizesAndTheEndOfArchiveZip64Records) {
  const std::uint64_t big = 5ull << 30;
  const auto zip = layoutStoredZip({{"E1/volume.nrrd", "/nonexistent/volume.nrrd", big, 0x12345678u},
                                    {"E1/after.xml", "/nonexistent/after.xml", 10, 1u}});
  // local header, data, local header, data, central directory + end records
  ASSERT_EQ(zip.segments.size(), 5u);
  const std::string& local = zip.segments[0].bytes;
  EXPECT_EQ(le(local, 0, 4), 0x04034b50u);
  EXPECT_EQ(le(local, 4, 2), 45u);           // version needed: ZIP64
  EXPECT_EQ(le(local, 18, 4), 0xFFFFFFFFu);  // sizes in the extra field
  EXPECT_EQ(le(local, 22, 4), 0xFFFFFFFFu);
  const std::size_t extra = 30 + le(local, 26, 2);
  EXPECT_EQ(le(local, extra, 2), 1u);
  EXPECT_EQ(le(local, extra + 4, 8), big);
  EXPECT_EQ(zip.segments[1].size, big);
  // The second entry starts beyond 4 GiB: its central offset is in a ZIP64 extra field.
  const std::uint64_t secondOffset = local.size() + big;
  const std::string& end = zip.segments[4].bytes;
  const std::size_t second = end.find(std::string("\x50\x4b\x01\x02", 4), 4);
  ASSERT_NE(second, std::string::npos);
  EXPECT_EQ(le(end, second + 42, 4), 0xFFFFFFFFu);
  const std::size_t secondExtra = second + 46 + le(end, second + 28, 2);
  EXPECT_EQ(le(end, secondExtra, 2), 1u);
  EXPECT_EQ(le(end, secondExtra + 4, 8), secondOffset);
  // End of central directory: the ZIP64 record and locator before the classic record.
  const std::size_t record = end.find(std::string("\x50\x4b\x06\x06", 4));
  const std::size_t locator = end.find(std::string("\x50\x4b\x06\x07", 4));
  ASSERT_NE(record, std::string::npos);
  ASSERT_NE(locator, std::string::npos);
  EXPECT_EQ(le(end, record + 32, 8), 2u);  // entries
  const std::uint64_t centralOffset = le(end, record + 48, 8);
  EXPECT_EQ(centralOffset, secondOffset + zip.segments[2].size + 10);
  EXPECT_EQ(le(end, locator + 8, 8), centralOffset + le(end, record + 40, 8));
  EXPECT_EQ(le(end, end.size() - 22, 4), 0x06054b50u);
  EXPECT_EQ(le(end, end.size() - 6, 4), 0xFFFFFFFFu);
  EXPECT_EQ(zip.size, centralOffset + end.size());
}

TEST(StoredZip, DuplicateOrEmptyNamesAndUnreadableFilesAreRefusedNamingThem) {
  try {
    layoutStoredZip({{"a", "/x", 1, 0}, {"a", "/y", 1, 0}});
    FAIL() << "a name twice was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("'a'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(layoutStoredZip({{"", "/x", 1, 0}}), Error);
  try {
    protocol::fileCrc32("/nonexistent/divitor.bin");
    FAIL() << "an unreadable file got a CRC";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/divitor.bin"), std::string::npos);
  }
}

}  // namespace
}  // namespace divitor::testing
