// Hostile input: truncated real files, byte flips, zero-length and random files, text,
// huge declared lengths, impossible dimensions and geometry. Every case must end in a
// divitor::Error (never a crash, a hang, or another exception type).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>

#include <dcmtk/dcmdata/dcdeftag.h>

#include "core/dicom/instance_file.h"
#include "core/error/error.h"
#include "tests/dicom/dicom_test_support.h"

namespace divitor::dicom {
namespace {

namespace fs = std::filesystem;
using test::encode;
using test::makeCt;
using test::SyntheticCt;

enum class Outcome { Read, Refused };

// Opens and decodes everything; a divitor::Error is a refusal, anything else fails the test.
Outcome tryRead(std::span<const uint8_t> bytes, const std::string& name, std::string* message = nullptr) {
  try {
    const InstanceFile file = InstanceFile::fromBuffer(bytes, name);
    test::decodeAll(file);
    return Outcome::Read;
  } catch (const Error& e) {
    if (message) *message = e.what();
    return Outcome::Refused;
  } catch (const std::exception& e) {
    ADD_FAILURE() << name << ": escaped as " << typeid(e).name() << ": " << e.what();
  }
  return Outcome::Refused;
}

std::string refusal(std::span<const uint8_t> bytes, const std::string& name = "hostile.dcm") {
  std::string message;
  EXPECT_EQ(tryRead(bytes, name, &message), Outcome::Refused) << name << " was read";
  return message;
}

std::string refusalOf(const SyntheticCt& s, E_TransferSyntax xfer = EXS_LittleEndianExplicit) {
  auto file = makeCt(s);
  return refusal(encode(*file, xfer));
}

std::vector<fs::path> sharedFiles(const fs::path& data) {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(data))
    if (e.is_regular_file() && e.path().extension() != ".md" && e.path().extension() != ".txt") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

class Hostile : public ::testing::Test {
 protected:
  void SetUp() override { test::quietDcmtk(); }
};

TEST_F(Hostile, EveryRealFileTruncatedAtManyOffsetsIsRefused) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  int cuts = 0;
  for (const auto& path : sharedFiles(data)) {
    const auto bytes = test::fileBytes(path);
    std::vector<size_t> offsets;
    for (size_t i = 0; i < 40; ++i) offsets.push_back(bytes.size() * i / 40);           // spread through the file
    for (size_t k = 1; k < 24 && k * 61 < bytes.size(); ++k) offsets.push_back(k * 61);  // inside the header
    for (size_t cut : offsets) {
      const std::span<const uint8_t> head(bytes.data(), cut);
      std::string message;
      const Outcome outcome = tryRead(head, path.filename().string(), &message);
      // Only a cut after the last image byte could leave a whole file: real files end in pixel data.
      EXPECT_EQ(outcome, Outcome::Refused) << path << " cut at " << cut << " of " << bytes.size() << " was read";
      ++cuts;
    }
  }
  EXPECT_GT(cuts, 132 * 40);
}

TEST_F(Hostile, RandomByteFlipsInHeadersNeverEscapeAsAnythingButAnError) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  std::mt19937 random(1234);
  int read = 0, refused = 0;
  for (const char* name : {"ct-vendor-singles/CT_Explicit_Little.dcm", "ct-one-slice-all-syntaxes/"
                           "CTImage.dcm_JPEGProcess14SV1TransferSyntax_1.2.840.10008.1.2.4.70.dcm",
                           "ct-one-slice-all-syntaxes/CTImage.dcm_JPEG2000LosslessOnlyTransferSyntax_1.2.840.10008.1.2.4.90.dcm",
                           "ct-one-slice-all-syntaxes/CTImage.dcm_RLELosslessTransferSyntax_1.2.840.10008.1.2.5.dcm",
                           "ct-one-slice-all-syntaxes/CTImage.dcm_JPEGLSLosslessTransferSyntax_1.2.840.10008.1.2.4.80.dcm",
                           "ct-enhanced-multiframe/CT0012.fragmented_no_bot_jpeg_lossless.70.dcm",
                           "legacy-headers/CT_Implicit_Little_Headless_Retired.dcm",
                           "ct-headneck-jaw-subset/series/IMG_00040.dcm"}) {
    const auto original = test::fileBytes(data / name);
    for (int trial = 0; trial < 60; ++trial) {
      auto bytes = original;
      const size_t span = std::min<size_t>(bytes.size(), 6000);
      const int flips = 1 + static_cast<int>(random() % 8);
      for (int k = 0; k < flips; ++k) bytes[random() % span] = static_cast<uint8_t>(random());
      (tryRead(bytes, name) == Outcome::Read ? read : refused)++;
    }
  }
  EXPECT_EQ(read + refused, 8 * 60);
}

TEST_F(Hostile, CompressedPixelStreamsWithFlippedBytesNeverEscape) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  std::mt19937 random(99);
  for (const char* name : {"CTImage.dcm_JPEGProcess14SV1TransferSyntax_1.2.840.10008.1.2.4.70.dcm",
                           "CTImage.dcm_JPEG2000TransferSyntax_1.2.840.10008.1.2.4.91.dcm",
                           "CTImage.dcm_RLELosslessTransferSyntax_1.2.840.10008.1.2.5.dcm",
                           "CTImage.dcm_JPEGLSLossyTransferSyntax_1.2.840.10008.1.2.4.81.dcm",
                           "CTImage.dcm_JPEGProcess1TransferSyntax_1.2.840.10008.1.2.4.50.dcm"}) {
    const auto original = test::fileBytes(data / "ct-one-slice-all-syntaxes" / name);
    for (int trial = 0; trial < 20; ++trial) {
      auto bytes = original;
      // The compressed stream sits at the end of the file: corrupt its first kilobytes.
      const size_t start = bytes.size() - std::min<size_t>(bytes.size() / 2, 60000);
      for (int k = 0; k < 16; ++k) bytes[start + random() % 4000] = static_cast<uint8_t>(random());
      tryRead(bytes, name);
    }
  }
}

TEST_F(Hostile, EmptyTinyRandomAndTextFilesAreNotDicom) {
  EXPECT_NE(refusal({}).find("empty file"), std::string::npos);
  const std::vector<uint8_t> tiny = {0x08, 0x00, 0x05};
  EXPECT_NE(refusal(tiny).find("not DICOM"), std::string::npos);
  std::mt19937 random(7);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<uint8_t> noise(static_cast<size_t>(1 + random() % 5000));
    for (auto& b : noise) b = static_cast<uint8_t>(random());
    refusal(noise);
  }
  const std::string text = "This is a text file, not a DICOM file at all. It is long enough to have 132 bytes, "
                           "so that the DICM magic check runs at offset 128.................................";
  const std::vector<uint8_t> textBytes(text.begin(), text.end());
  const std::string message = refusal(textBytes, "notes.txt");
  EXPECT_NE(message.find("notes.txt: not DICOM"), std::string::npos) << message;
}

TEST_F(Hostile, FilesThatCannotBeOpenedAreIoOrBadInput) {
  testing::TempDir dir;
  try {
    InstanceFile::open(dir / "absent.dcm");
    ADD_FAILURE() << "absent file opened";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
  }
  try {
    InstanceFile::open(dir.path());
    ADD_FAILURE() << "directory opened";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
  }
  testing::writeFile(dir / "empty.dcm", "");
  EXPECT_THROW(InstanceFile::open(dir / "empty.dcm"), Error);
}

// Offset of the first element with this tag and explicit VR in little-endian bytes.
size_t findExplicitElement(const std::vector<uint8_t>& bytes, uint16_t group, uint16_t element, const char* vr) {
  const uint8_t pattern[6] = {static_cast<uint8_t>(group), static_cast<uint8_t>(group >> 8), static_cast<uint8_t>(element),
                              static_cast<uint8_t>(element >> 8), static_cast<uint8_t>(vr[0]), static_cast<uint8_t>(vr[1])};
  const auto it = std::search(bytes.begin(), bytes.end(), std::begin(pattern), std::end(pattern));
  return it == bytes.end() ? std::string::npos : static_cast<size_t>(it - bytes.begin());
}

TEST_F(Hostile, WrongAndHugeDeclaredLengthsAreRefused) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const auto original = test::fileBytes(data / "ct-vendor-singles/CT_Explicit_Little.dcm");
  {  // a short-form length (LO Manufacturer) made 0xFFFF: swallows the following elements
    auto bytes = original;
    const size_t at = findExplicitElement(bytes, 0x0008, 0x0070, "LO");
    ASSERT_NE(at, std::string::npos);
    bytes[at + 6] = 0xFF;
    bytes[at + 7] = 0xFF;
    refusal(bytes, "lo-length.dcm");
  }
  {  // Pixel Data declaring nearly 4 GiB
    auto bytes = original;
    const size_t at = findExplicitElement(bytes, 0x7FE0, 0x0010, "OW");
    ASSERT_NE(at, std::string::npos);
    const uint32_t huge = 0xFFFFFFF0u;
    std::memcpy(&bytes[at + 8], &huge, 4);
    refusal(bytes, "pixel-length.dcm");
  }
  {  // Pixel Data declaring fewer bytes than Rows x Columns needs, file cut to match
    auto bytes = original;
    const size_t at = findExplicitElement(bytes, 0x7FE0, 0x0010, "OW");
    uint32_t length = 0;
    std::memcpy(&length, &bytes[at + 8], 4);
    length -= 1024;
    std::memcpy(&bytes[at + 8], &length, 4);
    bytes.resize(at + 12 + length);
    EXPECT_NE(refusal(bytes, "short-pixels.dcm").find("(7FE0,0010) PixelData"), std::string::npos);
  }
  {  // a 4-byte length in the meta header (OB FileMetaInformationVersion) made huge
    auto bytes = original;
    const size_t at = findExplicitElement(bytes, 0x0002, 0x0001, "OB");
    ASSERT_NE(at, std::string::npos);
    const uint32_t huge = 0x7FFFFFF0u;
    std::memcpy(&bytes[at + 8], &huge, 4);
    refusal(bytes, "meta-length.dcm");
  }
  {  // an implicit-VR element (Manufacturer) with a huge 4-byte length
    auto implicitBytes = test::fileBytes(data / "ct-headneck-jaw-subset/series/IMG_00040.dcm");
    const uint8_t tag[4] = {0x08, 0x00, 0x70, 0x00};
    auto it = std::search(implicitBytes.begin() + 132, implicitBytes.end(), std::begin(tag), std::end(tag));
    ASSERT_NE(it, implicitBytes.end());
    const uint32_t huge = 0xFFFFFF00u;
    std::memcpy(&*(it + 4), &huge, 4);
    refusal(implicitBytes, "implicit-length.dcm");
  }
}

TEST_F(Hostile, UnknownOrUndecodableTransferSyntaxIsUnsupportedAndNamed) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const auto original = test::fileBytes(
      data / "ct-one-slice-all-syntaxes/CTImage.dcm_JPEGProcess14SV1TransferSyntax_1.2.840.10008.1.2.4.70.dcm");
  const std::string uid = "1.2.840.10008.1.2.4.70";
  const auto it = std::search(original.begin(), original.begin() + 400, uid.begin(), uid.end());
  ASSERT_NE(it, original.begin() + 400);
  const size_t at = static_cast<size_t>(it - original.begin());
  {  // JPEG 2000 Part 2 multi-component (.4.92): known to DCMTK, decoded by nothing here
    auto bytes = original;
    std::memcpy(&bytes[at], "1.2.840.10008.1.2.4.92", uid.size());
    const InstanceFile file = InstanceFile::fromBuffer(bytes, "part2.dcm");
    std::vector<int16_t> hu(512 * 512);
    try {
      file.decodeHu(0, hu);
      ADD_FAILURE() << "decoded";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::Unsupported);
      EXPECT_NE(std::string(e.what()).find("1.2.840.10008.1.2.4.92 (JPEG 2000"), std::string::npos) << e.what();
    }
  }
  {  // a vendor's private syntax UID
    auto bytes = original;
    std::memcpy(&bytes[at], "1.2.840.113619.5.2.9.9", uid.size());
    try {
      const InstanceFile file = InstanceFile::fromBuffer(bytes, "private.dcm");
      std::vector<int16_t> hu(512 * 512);
      file.decodeHu(0, hu);
      ADD_FAILURE() << "decoded";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::Unsupported) << e.what();
      EXPECT_NE(std::string(e.what()).find("1.2.840.113619.5.2.9.9"), std::string::npos) << e.what();
    }
  }
}

TEST_F(Hostile, ImpossibleDimensionsAndEncodings) {
  SyntheticCt zeroRows;
  zeroRows.rows = 0;
  EXPECT_NE(refusalOf(zeroRows).find("(0028,0010) Rows: 0"), std::string::npos);
  SyntheticCt huge;  // the Orthanc case: 8.6 GB declared, 256 bytes given; refused before any allocation
  huge.rows = 65535;
  huge.columns = 65535;
  huge.pixelBytesOverride = 256;
  EXPECT_NE(refusalOf(huge).find("(0028,0010) Rows x (0028,0011) Columns: one frame would take"), std::string::npos);
  SyntheticCt large;
  large.rows = 40000;
  large.columns = 40000;
  large.pixelBytesOverride = 256;
  EXPECT_NE(refusalOf(large).find("(7FE0,0010) PixelData: 256 bytes"), std::string::npos);
  SyntheticCt twelve;
  twelve.bitsAllocated = 12;
  EXPECT_NE(refusalOf(twelve).find("(0028,0100) BitsAllocated: 12"), std::string::npos);
  SyntheticCt overStored;
  overStored.bitsStored = 17;
  EXPECT_NE(refusalOf(overStored).find("(0028,0101) BitsStored"), std::string::npos);
  SyntheticCt highBit;
  highBit.highBit = 16;
  EXPECT_NE(refusalOf(highBit).find("(0028,0102) HighBit"), std::string::npos);
  SyntheticCt noPixels;
  noPixels.withPixelData = false;
  EXPECT_NE(refusalOf(noPixels).find("(7FE0,0010) PixelData: missing"), std::string::npos);
  SyntheticCt shortPixels;
  shortPixels.pixelBytesOverride = 4 * 3 * 2 - 4;
  EXPECT_NE(refusalOf(shortPixels).find("(7FE0,0010) PixelData: 20 bytes"), std::string::npos);
  SyntheticCt longPixels;
  longPixels.pixelBytesOverride = 4 * 3 * 2 + 8;
  EXPECT_NE(refusalOf(longPixels).find("(7FE0,0010) PixelData: 32 bytes"), std::string::npos);
  SyntheticCt manyFrames;
  manyFrames.frames = 1000000;
  manyFrames.pixelBytesOverride = 4 * 3 * 2;
  EXPECT_NE(refusalOf(manyFrames).find("(7FE0,0010) PixelData"), std::string::npos);
}

TEST_F(Hostile, ImpossibleGeometryAndRescale) {
  const auto expectTag = [](SyntheticCt s, const std::string& tag) {
    const std::string message = refusalOf(s);
    EXPECT_NE(message.find(tag), std::string::npos) << message;
  };
  for (const char* spacing : {"0\\0.5", "-0.5\\0.5", "nan\\0.5", "inf\\1", "abc\\1", "0.5\\1e999"}) {
    SCOPED_TRACE(spacing);
    SyntheticCt s;
    s.pixelSpacing = spacing;
    expectTag(s, "(0028,0030) PixelSpacing");
  }
  for (const char* orientation : {"0\\0\\0\\0\\0\\0", "1\\0\\0\\1\\0\\0", "2\\0\\0\\0\\1\\0", "nan\\0\\0\\0\\1\\0"}) {
    SCOPED_TRACE(orientation);
    SyntheticCt s;
    s.orientation = orientation;
    expectTag(s, "(0020,0037) ImageOrientationPatient");
  }
  SyntheticCt position;
  position.position = "1\\x\\3";
  expectTag(position, "(0020,0032) ImagePositionPatient");
  SyntheticCt slope;
  slope.slope = "0";
  expectTag(slope, "(0028,1053) RescaleSlope");
  SyntheticCt frames;
  frames.frames = -3;
  expectTag(frames, "(0028,0008) NumberOfFrames");
}

}  // namespace
}  // namespace divitor::dicom
