// Small CT datasets built with DCMTK: every native encoding, bare datasets, classic
// multi-frame, character sets, private elements and the geometry fallbacks.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include <dcmtk/dcmdata/dcdeftag.h>

#include "core/dicom/instance_file.h"
#include "core/error/error.h"
#include "tests/dicom/dicom_test_support.h"

namespace divitor::dicom {
namespace {

using test::decodeAll;
using test::encode;
using test::makeCt;
using test::SyntheticCt;

InstanceFile readBack(DcmFileFormat& file, E_TransferSyntax xfer = EXS_LittleEndianExplicit,
                      E_FileWriteMode mode = EWM_fileformat) {
  const auto bytes = encode(file, xfer, mode);
  return InstanceFile::fromBuffer(bytes, "synthetic.dcm");
}

TEST(SyntheticInstance, EveryNativeEncodingGivesTheSameHeaderAndPixels) {
  test::quietDcmtk();
  auto file = makeCt({});
  const InstanceFile reference = readBack(*file);
  const auto referenceHu = decodeAll(reference);
  ASSERT_EQ(referenceHu.size(), 1u);
  // pixel (r, c) stored r*100 + c*10, intercept -1024
  EXPECT_EQ(referenceHu[0][0], -1024);
  EXPECT_EQ(referenceHu[0][1 * 3 + 2], 100 + 20 - 1024);
  EXPECT_EQ(referenceHu[0][3 * 3 + 1], 300 + 10 - 1024);
  const struct {
    E_TransferSyntax xfer;
    const char* uid;
  } encodings[] = {{EXS_LittleEndianImplicit, "1.2.840.10008.1.2"},
                   {EXS_LittleEndianExplicit, "1.2.840.10008.1.2.1"},
                   {EXS_BigEndianExplicit, "1.2.840.10008.1.2.2"},
                   {EXS_DeflatedLittleEndianExplicit, "1.2.840.10008.1.2.1.99"}};
  for (const auto& e : encodings) {
    SCOPED_TRACE(e.uid);
    auto copy = makeCt({});
    const InstanceFile read = readBack(*copy, e.xfer);
    EXPECT_EQ(read.header().instances[0].transferSyntaxUid, e.uid);
    EXPECT_EQ(decodeAll(read), referenceHu);
    EXPECT_EQ(read.header().patient, reference.header().patient);
    EXPECT_EQ(read.header().instances[0].position, reference.header().instances[0].position);
  }
}

TEST(SyntheticInstance, BareDatasetsWithoutMetaHeaderAreDetected) {
  for (E_TransferSyntax xfer : {EXS_LittleEndianImplicit, EXS_LittleEndianExplicit, EXS_BigEndianExplicit}) {
    SCOPED_TRACE(DcmXfer(xfer).getXferName());
    auto file = makeCt({});
    const InstanceFile read = readBack(*file, xfer, EWM_dataset);
    EXPECT_EQ(read.header().instances[0].transferSyntaxUid, DcmXfer(xfer).getXferID());
    ASSERT_FALSE(read.header().warnings.empty());
    EXPECT_EQ(read.header().warnings[0].rfind("no-meta-header", 0), 0u);
    EXPECT_EQ(decodeAll(read)[0][3 * 3 + 2], 300 + 20 - 1024);
  }
}

TEST(SyntheticInstance, HeaderValues) {
  auto file = makeCt({});
  const InstanceFile read = readBack(*file);
  const GenericHeader& h = read.header();
  const InstanceHeader& in = h.instances.at(0);
  EXPECT_EQ(h.patient.name, "Doe^Jane");
  EXPECT_EQ(h.patient.id, "P1");
  EXPECT_EQ(h.study.instanceUid, "1.2.3.4");
  EXPECT_EQ(h.series.instanceUid, "1.2.3.4.5");
  EXPECT_EQ(h.series.number, 7);
  EXPECT_EQ(h.equipment.manufacturer, "DIVITOR TEST");
  EXPECT_EQ(in.instanceNumber, 3);
  EXPECT_EQ(in.sopClassUid, "1.2.840.10008.5.1.4.1.1.2");
  EXPECT_EQ(in.position, (Vec3{-10, 20.5, -30.25}));
  EXPECT_EQ(in.positionSource, GeometrySource::Standard);
  EXPECT_EQ(in.orientation, (std::array<double, 6>{1, 0, 0, 0, 1, 0}));
  EXPECT_EQ(in.pixelSpacing, (std::array<double, 2>{0.5, 0.25}));
  EXPECT_EQ(in.pixel.rows, 4);
  EXPECT_EQ(in.pixel.columns, 3);
  EXPECT_EQ(in.pixel.bitsStored, 12);
  EXPECT_TRUE(in.rescale.present);
  EXPECT_FALSE(in.sliceLocation.has_value());
  EXPECT_FALSE(in.window.center.has_value());
  EXPECT_EQ(in.fileName, "");
  EXPECT_EQ(h.privateElements.at("0009,0010"), "DIVITOR_TEST");
  EXPECT_EQ(h.privateElements.at("0009,1001"), "private text");
}

TEST(SyntheticInstance, ClassicMultiFrameGivesOneHeaderPerFrame) {
  SyntheticCt s;
  s.frames = 3;
  auto file = makeCt(s);
  const InstanceFile read = readBack(*file);
  ASSERT_EQ(read.frameCount(), 3u);
  const auto hu = decodeAll(read);
  for (int f = 0; f < 3; ++f) {
    EXPECT_EQ(read.header().instances[static_cast<size_t>(f)].frame, f);
    EXPECT_EQ(hu[static_cast<size_t>(f)][2 * 3 + 1], 200 + 10 + f - 1024);
  }
}

TEST(SyntheticInstance, EightBitPixels) {
  SyntheticCt s;
  s.bitsAllocated = 8;
  s.bitsStored = 8;
  s.highBit = 7;
  s.intercept = "-100";
  s.slope = "2";
  auto file = makeCt(s);
  const auto hu = decodeAll(readBack(*file));
  for (size_t i = 0; i < hu[0].size(); ++i) EXPECT_EQ(hu[0][i], static_cast<int>(i % 251) * 2 - 100);
}

TEST(SyntheticInstance, Latin1NameIsConvertedToUtf8) {
  SyntheticCt s;
  s.characterSet = "ISO_IR 100";
  s.patientName = "M\xFCller^J\xFCrgen";
  auto file = makeCt(s);
  const InstanceFile read = readBack(*file);
  EXPECT_EQ(read.header().patient.name, "M\xC3\xBCller^J\xC3\xBCrgen");  // Müller^Jürgen
  EXPECT_EQ(read.header().specificCharacterSet, "ISO_IR 100");
  EXPECT_TRUE(read.header().warnings.empty());
}

TEST(SyntheticInstance, Utf8AndUndeclaredBytes) {
  SyntheticCt utf8;
  utf8.characterSet = "ISO_IR 192";
  utf8.patientName = "\xC3\x89lodie^\xE5\xB1\xB1\xE7\x94\xB0";  // Élodie^山田
  auto a = makeCt(utf8);
  EXPECT_EQ(readBack(*a).header().patient.name, utf8.patientName);
  // No SpecificCharacterSet but 8-bit bytes: read as ISO 8859-1, with a warning.
  SyntheticCt undeclared;
  undeclared.patientName = "Fran\xE7ois";
  auto b = makeCt(undeclared);
  const InstanceFile read = readBack(*b);
  EXPECT_EQ(read.header().patient.name, "Fran\xC3\xA7ois");
  ASSERT_FALSE(read.header().warnings.empty());
  EXPECT_EQ(read.header().warnings[0].rfind("character-set", 0), 0u);
  // An unknown character set: a warning, text still kept.
  SyntheticCt unknown;
  unknown.characterSet = "ISO_IR 999";
  unknown.patientName = "Ga\xEBl";
  auto c = makeCt(unknown);
  const InstanceFile readUnknown = readBack(*c);
  EXPECT_EQ(readUnknown.header().patient.name, "Ga\xC3\xABl");
  EXPECT_FALSE(readUnknown.header().warnings.empty());
}

TEST(SyntheticInstance, CyrillicNameIsConvertedToUtf8) {
  SyntheticCt s;
  s.characterSet = "ISO_IR 144";
  s.patientName = "\xBB\xEE\xDA" "ce" "\xDC\xD1" "yp" "\xD3";  // Люкceмбypг, DICOM PS3.5 H.3.2
  auto file = makeCt(s);
  EXPECT_EQ(readBack(*file).header().patient.name,
            "\xD0\x9B\xD1\x8E\xD0\xBA" "ce" "\xD0\xBC\xD0\xB1" "yp" "\xD0\xB3");
}

TEST(SyntheticInstance, CharacterSetIconvCannotConvertGivesAWarning) {
  // Debian's DCMTK converts with glibc iconv, which lacks ISO 2022 IR 87 (JIS X 0208):
  // the text is kept (ASCII part readable) and the header says why it is not converted.
  SyntheticCt s;
  s.characterSet = "\\ISO 2022 IR 87";
  s.patientName = "Yamada^Tarou=\x1B$B;3ED\x1B(B^\x1B$BB@O:\x1B(B";
  auto file = makeCt(s);
  const InstanceFile read = readBack(*file);
  EXPECT_EQ(read.header().patient.name.rfind("Yamada^Tarou=", 0), 0u);
  ASSERT_FALSE(read.header().warnings.empty());
  EXPECT_NE(read.header().warnings[0].find("ISO 2022 IR 87"), std::string::npos) << read.header().warnings[0];
}

TEST(SyntheticInstance, PrivateBinaryValuesAreHexAndLargeOnesAreNotKept) {
  auto file = makeCt({});
  const Uint8 bytes[] = {0x01, 0xAB, 0xFF, 0x00};
  file->getDataset()->putAndInsertUint8Array(DcmTag(0x0009, 0x1002, EVR_OB), bytes, 4);
  std::vector<Uint8> big(10000, 7);
  file->getDataset()->putAndInsertUint8Array(DcmTag(0x0009, 0x1003, EVR_OB), big.data(), 10000);
  const InstanceFile read = readBack(*file);
  EXPECT_EQ(read.header().privateElements.at("0009,1002"), "01abff00");
  EXPECT_EQ(read.header().privateElements.at("0009,1003"), "(10000 bytes, not kept)");
}

TEST(SyntheticInstance, GeometryFallbacksAreRecorded) {
  SyntheticCt s;
  s.position = "";
  s.orientation = "";
  s.pixelSpacing = "";
  auto file = makeCt(s);
  file->getDataset()->putAndInsertString(DCM_ImagerPixelSpacing, "0.7\\0.8");
  file->getDataset()->putAndInsertString(DCM_SliceLocation, "-12.5");
  file->getDataset()->putAndInsertString(DcmTag(0x0020, 0x0035, EVR_DS), "0\\1\\0\\0\\0\\-1");  // retired ImageOrientation
  const InstanceFile read = readBack(*file, EXS_LittleEndianImplicit);
  const InstanceHeader& in = read.header().instances.at(0);
  EXPECT_FALSE(in.position.has_value());
  EXPECT_EQ(in.positionSource, GeometrySource::SliceLocation);
  EXPECT_EQ(in.sliceLocation, -12.5);
  EXPECT_EQ(in.orientation, (std::array<double, 6>{0, 1, 0, 0, 0, -1}));
  EXPECT_EQ(in.orientationSource, GeometrySource::RetiredAcrNema);
  EXPECT_EQ(in.pixelSpacing, (std::array<double, 2>{0.7, 0.8}));
  EXPECT_EQ(in.pixelSpacingSource, GeometrySource::ImagerPixelSpacing);
}

TEST(SyntheticInstance, MissingGeometryStaysMissing) {
  SyntheticCt s;
  s.position = "";
  s.orientation = "";
  s.pixelSpacing = "";
  auto file = makeCt(s);
  const InstanceFile read = readBack(*file);
  const InstanceHeader& in = read.header().instances.at(0);
  EXPECT_FALSE(in.position || in.orientation || in.pixelSpacing);
  EXPECT_EQ(in.positionSource, GeometrySource::Missing);
  EXPECT_EQ(in.orientationSource, GeometrySource::Missing);
  EXPECT_EQ(in.pixelSpacingSource, GeometrySource::Missing);
}

TEST(SyntheticInstance, DecodesConcurrentlyFromSeveralThreads) {
  SyntheticCt s;
  s.rows = 64;
  s.columns = 64;
  s.frames = 4;
  auto file = makeCt(s);
  const InstanceFile read = readBack(*file);
  const auto expected = decodeAll(read);
  std::vector<std::thread> threads;
  std::atomic<int> mismatches{0};
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      std::vector<int16_t> hu(64 * 64);
      for (int k = 0; k < 50; ++k) {
        const size_t f = static_cast<size_t>((t + k) % 4);
        read.decodeHu(f, hu);
        if (hu != expected[f]) ++mismatches;
      }
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(mismatches.load(), 0);
}

}  // namespace
}  // namespace divitor::dicom
