// The bounds scanner against DCMTK: legit files of every transfer syntax pass with the
// shape DCMTK sees; nesting, element count and lengths beyond the limits are refused
// before DCMTK parses; the parse runs on a stack sized for the depth allowed.
#include "core/ingest/dataset_bounds.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcrleerg.h>
#include <dcmtk/dcmdata/dcxfer.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "core/error/error.h"
#include "core/ingest/received_instance.h"
#include "tests/ingest/nested_dataset.h"
#include "tests/ingest/synthetic_series.h"
#include "tests/testing/testing.h"

namespace divitor::ingest {

namespace fs = std::filesystem;
using testing::NestedSpec;

namespace {

std::string refusal(const fs::path& file, const DatasetLimits& limits) {
  try {
    checkDatasetBounds(file, limits);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    return e.what();
  }
  return {};
}

struct Variant {
  const char* name;
  NestedSpec spec;
};

std::vector<Variant> variants() {
  std::vector<Variant> v;
  for (bool defined : {false, true}) {
    NestedSpec s;
    s.definedLengths = defined;
    v.push_back({defined ? "explicit LE, defined" : "explicit LE, undefined", s});
    s.littleEndian = false;
    v.push_back({defined ? "explicit BE, defined" : "explicit BE, undefined", s});
    s.littleEndian = true;
    s.unknownVr = true;
    v.push_back({defined ? "UN, defined items" : "UN, undefined items", s});
    s.unknownVr = false;
    s.explicitVr = false;
    if (!defined) v.push_back({"implicit LE, undefined", s});
  }
  return v;
}

// The depth DCMTK parses: in implicit VR (and inside UN) an unknown private tag of defined
// length is bytes, not a sequence, so such levels stop nesting.
int dcmtkDepth(const NestedSpec& s) {
  if (!s.definedLengths) return s.depth;
  if (s.unknownVr) return 1;
  return s.explicitVr ? s.depth : 0;
}

}  // namespace

TEST(DatasetBounds, NestingBeyondTheLimitIsRefusedInEveryEncoding) {
  divitor::testing::TempDir tmp;
  for (Variant v : variants()) {
    SCOPED_TRACE(v.name);
    v.spec.depth = 100;
    const fs::path file = testing::writeNestedDataset(v.spec, tmp.path() / "deep.dcm");
    if (dcmtkDepth(v.spec) <= 64) {
      EXPECT_EQ(checkDatasetBounds(file, DatasetLimits{}).depth, dcmtkDepth(v.spec));
      EXPECT_EQ(readReceivedInstance(file).sopInstanceUid, v.spec.sopInstanceUid);
      continue;
    }
    const std::string why = refusal(file, DatasetLimits{});
    EXPECT_NE(why.find("max-dataset-depth 64"), std::string::npos) << why;
    EXPECT_NE(why.find("(0009,1010)"), std::string::npos) << why;
    EXPECT_THROW(readReceivedInstance(file), Error);
  }
}

TEST(DatasetBounds, NestingWithinTheLimitIsMeasuredAsDcmtkParsesIt) {
  divitor::testing::TempDir tmp;
  for (Variant v : variants()) {
    SCOPED_TRACE(v.name);
    v.spec.depth = 60;
    const fs::path file = testing::writeNestedDataset(v.spec, tmp.path() / "nested.dcm");
    const DatasetShape shape = checkDatasetBounds(file, DatasetLimits{});
    const int expected = dcmtkDepth(v.spec);
    EXPECT_EQ(shape.depth, expected);
    // 5 top-level, then a sequence, an item, a creator per level (a level of bytes: one element).
    if (expected == 60) {
      EXPECT_EQ(shape.elements, 5u + 60u * 3u);
    }
    const ReceivedInstance r = readReceivedInstance(file);
    EXPECT_EQ(r.sopInstanceUid, v.spec.sopInstanceUid);
    EXPECT_EQ(r.seriesUid, v.spec.seriesUid);
    DcmFileFormat f;
    ASSERT_TRUE(f.loadFile(file.c_str()).good());
    // DCMTK's own view: the same depth of (0009,1010) sequences.
    DcmItem* item = f.getDataset();
    int depth = 0;
    while (item) {
      DcmItem* next = nullptr;
      if (item->findAndGetSequenceItem(DcmTagKey(0x0009, 0x1010), next, 0).bad()) break;
      item = next;
      ++depth;
    }
    EXPECT_EQ(depth, expected);
  }
}

TEST(DatasetBounds, ImplicitDefinedLengthPrivateValuesAreNotSequencesForDcmtkNorForTheScanner) {
  // In implicit VR, an unknown private tag of defined length is bytes (UN) to DCMTK: it is
  // not parsed, so not nested, whatever its bytes look like.
  divitor::testing::TempDir tmp;
  NestedSpec s;
  s.explicitVr = false;
  s.definedLengths = true;
  s.depth = 8000;
  const fs::path file = testing::writeNestedDataset(s, tmp.path() / "implicit.dcm");
  EXPECT_EQ(checkDatasetBounds(file, DatasetLimits{}).depth, 0);
  EXPECT_EQ(readReceivedInstance(file).sopInstanceUid, s.sopInstanceUid);
}

TEST(DatasetBounds, TheEightThousandDeepAttackIsRefusedAndAllowedDepthParsesOnItsSizedStack) {
  divitor::testing::TempDir tmp;
  NestedSpec s;
  s.depth = 8000;
  const fs::path file = testing::writeNestedDataset(s, tmp.path() / "attack.dcm");
  EXPECT_GT(fs::file_size(file), 400000u);
  EXPECT_NE(refusal(file, DatasetLimits{}).find("max-dataset-depth"), std::string::npos);
  // Allowed 9,000 deep, it parses: on the default 8 MiB thread stack DCMTK crashed here.
  DatasetLimits deep;
  deep.maxDepth = 9000;
  EXPECT_EQ(checkDatasetBounds(file, deep).depth, 8000);
  EXPECT_EQ(readReceivedInstance(file, deep).sopInstanceUid, s.sopInstanceUid);
}

TEST(DatasetBounds, EveryTransferSyntaxOfARealInstancePasses) {
  divitor::testing::TempDir tmp;
  testing::SyntheticSeries series;
  const fs::path original = testing::writeSyntheticInstance(series, 3, tmp.path() / "ct.dcm");
  DcmRLEEncoderRegistration::registerCodecs();
  for (E_TransferSyntax ts : {EXS_LittleEndianExplicit, EXS_LittleEndianImplicit, EXS_BigEndianExplicit,
                              EXS_DeflatedLittleEndianExplicit, EXS_RLELossless}) {
    SCOPED_TRACE(DcmXfer(ts).getXferName());
    DcmFileFormat f;
    ASSERT_TRUE(f.loadFile(original.c_str()).good());
    ASSERT_TRUE(f.getDataset()->chooseRepresentation(ts, nullptr).good());
    const fs::path file = tmp.path() / "converted.dcm";
    ASSERT_TRUE(f.saveFile(file.c_str(), ts).good());
    const DatasetShape shape = checkDatasetBounds(file, DatasetLimits{});
    EXPECT_GT(shape.elements, 20u);
    EXPECT_GE(shape.longestValue, static_cast<std::uint64_t>(ts == EXS_RLELossless ? 64 : 32 * 32 * 2));
    EXPECT_EQ(readReceivedInstance(file).sopInstanceUid, series.sopUid(3));
  }
}

TEST(DatasetBounds, ElementCountAndValueLengthLimits) {
  divitor::testing::TempDir tmp;
  testing::SyntheticSeries series;
  const fs::path file = testing::writeSyntheticInstance(series, 0, tmp.path() / "ct.dcm");
  const DatasetShape shape = checkDatasetBounds(file, DatasetLimits{});
  DatasetLimits few;
  few.maxElements = shape.elements - 1;
  EXPECT_NE(refusal(file, few).find("max-dataset-elements"), std::string::npos);
  DatasetLimits shortValues;
  shortValues.maxValueLength = shape.longestValue - 1;
  EXPECT_NE(refusal(file, shortValues).find("max-element-length"), std::string::npos);
  few.maxElements = shape.elements;
  shortValues.maxValueLength = shape.longestValue;
  EXPECT_NO_THROW(checkDatasetBounds(file, few));
  EXPECT_NO_THROW(checkDatasetBounds(file, shortValues));
}

// 64 MiB of zeros in one private value deflate to about 64 KB: the scanner refuses the
// dataset once it has inflated past the limit, reading the stream 64 KiB at a time, so
// DCMTK (which inflates a dataset whole into memory) never sees it; under the default
// limit it passes, and DCMTK reads the same value back.
TEST(DatasetBounds, ADeflateBombIsRefusedBeforeItIsInflatedWhole) {
  divitor::testing::TempDir tmp;
  testing::SyntheticSeries series;
  const fs::path original = testing::writeSyntheticInstance(series, 0, tmp.path() / "ct.dcm");
  DcmFileFormat f;
  ASSERT_TRUE(f.loadFile(original.c_str()).good());
  constexpr std::size_t kZeros = 64u << 20;
  const std::vector<Uint8> zeros(kZeros, 0);
  ASSERT_TRUE(f.getDataset()->putAndInsertString(DcmTag(0x0009, 0x0010, EVR_LO), "BOMB").good());
  ASSERT_TRUE(f.getDataset()->putAndInsertUint8Array(DcmTag(0x0009, 0x1000, EVR_OB), zeros.data(), kZeros).good());
  const fs::path bomb = tmp.path() / "bomb.dcm";
  ASSERT_TRUE(f.saveFile(bomb.c_str(), EXS_DeflatedLittleEndianExplicit).good());
  ASSERT_LT(fs::file_size(bomb), 1u << 20) << "deflated";

  DatasetLimits limits;
  limits.maxInflatedBytes = 16u << 20;
  const std::string why = refusal(bomb, limits);
  EXPECT_NE(why.find("max-inflated-size 16777216"), std::string::npos) << why;
  EXPECT_NE(why.find(bomb.string() + " (deflated)"), std::string::npos) << why;
  const DatasetShape shape = checkDatasetBounds(bomb, DatasetLimits{});
  EXPECT_EQ(shape.longestValue, kZeros);
  limits.maxInflatedBytes = kZeros;  // the value alone is that large: the dataset is more
  EXPECT_NE(refusal(bomb, limits).find("max-inflated-size"), std::string::npos);
}

TEST(DatasetBounds, BrokenStructureIsRefused) {
  divitor::testing::TempDir tmp;
  NestedSpec s;
  s.depth = 5;
  const std::string good = testing::nestedDatasetBytes(s);
  const DatasetLimits limits;
  const auto check = [&](const std::string& bytes) {
    checkDatasetBounds(std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), limits, "mem");
  };
  EXPECT_NO_THROW(check(good));
  // An unclosed sequence (the delimiters cut), a truncated element, an unknown VR.
  EXPECT_THROW(check(good.substr(0, good.size() / 2)), Error);
  EXPECT_THROW(check(good.substr(0, good.size() - 3)), Error);
  std::string badVr = good;
  badVr.replace(badVr.find("SQ"), 2, "ZZ");
  EXPECT_THROW(check(badVr), Error);
  // A defined-length item whose content runs past it.
  NestedSpec d = s;
  d.definedLengths = true;
  std::string overrun = testing::nestedDatasetBytes(d);
  const std::size_t firstItem = overrun.find(std::string("\xFE\xFF\x00\xE0", 4));
  ASSERT_NE(firstItem, std::string::npos);
  overrun[firstItem + 4] = static_cast<char>(overrun[firstItem + 4] - 2);  // item 2 bytes shorter than its content
  EXPECT_THROW(check(overrun), Error);
}

// The fuzzer's findings: a meta header DCMTK reads otherwise than the scanner (past a wrong
// group length, a TransferSyntaxUID of another VR) made DCMTK guess the dataset's encoding
// and allocate gigabytes. Such headers are refused.
TEST(DatasetBounds, AMetaHeaderDcmtkWouldReadOtherwiseIsRefused) {
  divitor::testing::TempDir tmp;
  NestedSpec s;
  s.depth = 2;
  const fs::path file = testing::writeNestedDataset(s, tmp.path() / "ok.dcm");
  const std::string good = divitor::testing::readFile(file);
  const auto check = [&](const std::string& bytes) {
    checkDatasetBounds(std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), DatasetLimits{}, "mem");
  };
  EXPECT_NO_THROW(check(good));
  std::string wrongVr = good;
  const std::size_t ts = wrongVr.find(std::string("\x02\x00\x10\x00UI", 6));
  ASSERT_NE(ts, std::string::npos);
  wrongVr.replace(ts + 4, 2, "TM");
  EXPECT_THROW(check(wrongVr), Error);
  std::string wrongLength = good;
  wrongLength[132 + 6] = '\x05';  // (0002,0000) UL announcing 5 bytes
  EXPECT_THROW(check(wrongLength), Error);
  std::string shortGroup = good;
  shortGroup[132 + 8] = static_cast<char>(shortGroup[132 + 8] - 2);  // elements run past the group length
  EXPECT_THROW(check(shortGroup), Error);
}

TEST(DatasetBounds, ANulInAUidIsRefusedNotTruncated) {
  divitor::testing::TempDir tmp;
  NestedSpec s;
  s.depth = 1;
  s.sopInstanceUid = std::string("1.2.3.4\0/../../y", 16);
  const fs::path file = testing::writeNestedDataset(s, tmp.path() / "nul.dcm");
  try {
    readReceivedInstance(file);
    ADD_FAILURE() << "a UID with a NUL was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("SOPInstanceUID: holds a NUL byte"), std::string::npos) << e.what();
  }
}

TEST(DatasetBounds, ParserStackGrowsWithTheDepthAllowed) {
  DatasetLimits shallow, deep;
  deep.maxDepth = 10000;
  EXPECT_GE(parserStackBytes(shallow), 1u << 20);
  EXPECT_GE(parserStackBytes(deep), 10000u * 2048u);
}

}  // namespace divitor::ingest
