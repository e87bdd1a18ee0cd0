// The one GE slice in 15 transfer syntaxes: the same header for all, pixels equal to
// the uncompressed file for lossless syntaxes and close for lossy ones.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "core/dicom/instance_file.h"
#include "core/dicom/transfer_syntax.h"
#include "core/error/error.h"
#include "tests/dicom/dicom_test_support.h"

namespace divitor::dicom {
namespace {

namespace fs = std::filesystem;

struct Syntax {
  const char* uid;
  bool lossless;
  double maxMeanAbsDiff;  // HU, for lossy syntaxes (measured, with margin)
};

const Syntax kSyntaxes[] = {
    {"1.2.840.10008.1.2", true, 0},        {"1.2.840.10008.1.2.1", true, 0},     {"1.2.840.10008.1.2.2", true, 0},
    {"1.2.840.10008.1.2.1.99", true, 0},   {"1.2.840.10008.1.2.5", true, 0},     {"1.2.840.10008.1.2.4.57", true, 0},
    {"1.2.840.10008.1.2.4.70", true, 0},   {"1.2.840.10008.1.2.4.80", true, 0},  {"1.2.840.10008.1.2.4.90", true, 0},
    {"1.2.840.10008.1.2.4.81", false, 2},  {"1.2.840.10008.1.2.4.91", false, 6}, {"1.2.840.10008.1.2.4.50", false, 25},
    {"1.2.840.10008.1.2.4.51", false, 6},  {"1.2.840.10008.1.2.4.53", false, 6}, {"1.2.840.10008.1.2.4.55", false, 6},
};

fs::path fileFor(const fs::path& dir, const std::string& uid) {
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.size() > uid.size() + 5 && name.compare(name.size() - uid.size() - 4, uid.size() + 4, uid + ".dcm") == 0 &&
        name[name.size() - uid.size() - 5] == '_')
      return e.path();
  }
  return {};
}

TEST(TransferSyntaxPixels, AllFifteenSyntaxesGiveTheSameHeaderAndPixels) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  test::quietDcmtk();
  const fs::path dir = data / "ct-one-slice-all-syntaxes";
  const InstanceFile reference = InstanceFile::open(fileFor(dir, "1.2.840.10008.1.2.1"));
  const auto referenceHu = test::decodeAll(reference).at(0);
  int checked = 0;
  for (const auto& s : kSyntaxes) {
    SCOPED_TRACE(s.uid);
    const fs::path path = fileFor(dir, s.uid);
    ASSERT_FALSE(path.empty());
    const InstanceFile file = InstanceFile::open(path);
    const GenericHeader& h = file.header();
    const InstanceHeader& in = h.instances.at(0);
    EXPECT_EQ(in.transferSyntaxUid, s.uid);
    EXPECT_EQ(h.equipment.manufacturer, "GE MEDICAL SYSTEMS");
    EXPECT_EQ(h.equipment.model, "HiSpeed CT/i");
    EXPECT_EQ(h.patient, reference.header().patient);
    EXPECT_EQ(h.study, reference.header().study);
    EXPECT_EQ(h.series, reference.header().series);
    EXPECT_EQ(in.position, reference.header().instances[0].position);
    ASSERT_TRUE(in.position);
    EXPECT_NEAR(in.position->x, -161.399994, 1e-9);
    EXPECT_NEAR(in.position->y, -148.800003, 1e-9);
    EXPECT_NEAR(in.position->z, 4.7, 1e-9);
    EXPECT_EQ(in.orientation, (std::array<double, 6>{1, 0, 0, 0, 1, 0}));
    EXPECT_EQ(in.pixelSpacing, (std::array<double, 2>{0.675781, 0.675781}));
    EXPECT_DOUBLE_EQ(*in.sliceThickness, 5.0);
    const auto hu = test::decodeAll(file).at(0);
    ASSERT_EQ(hu.size(), referenceHu.size());
    double sumAbs = 0;
    int maxAbs = 0;
    for (size_t i = 0; i < hu.size(); ++i) {
      const int d = std::abs(hu[i] - referenceHu[i]);
      sumAbs += d;
      maxAbs = std::max(maxAbs, d);
    }
    const double meanAbs = sumAbs / static_cast<double>(hu.size());
    if (s.lossless) {
      EXPECT_EQ(maxAbs, 0) << "lossless syntax differs";
    } else {
      EXPECT_LE(meanAbs, s.maxMeanAbsDiff) << "max abs diff " << maxAbs;
      EXPECT_GT(maxAbs, 0) << "a lossy syntax identical to the original: suspicious";
    }
    std::printf("[ syntax   ] %-24s mean |dHU| %.3f max %d\n", s.uid, meanAbs, maxAbs);
    ++checked;
  }
  EXPECT_EQ(checked, 15);
}

TEST(TransferSyntaxPixels, LossyJpegKeepsItsOwnRescale) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const fs::path dir = data / "ct-one-slice-all-syntaxes";
  const InstanceFile baseline = InstanceFile::open(fileFor(dir, "1.2.840.10008.1.2.4.50"));
  EXPECT_DOUBLE_EQ(baseline.header().instances[0].rescale.slope, 32.1216);
  EXPECT_DOUBLE_EQ(baseline.header().instances[0].rescale.intercept, -4047);
  EXPECT_EQ(baseline.header().instances[0].pixel.bitsAllocated, 8);
  const InstanceFile extended = InstanceFile::open(fileFor(dir, "1.2.840.10008.1.2.4.51"));
  EXPECT_DOUBLE_EQ(extended.header().instances[0].rescale.slope, 2.0002442);
  EXPECT_EQ(extended.header().instances[0].pixel.bitsStored, 12);
  EXPECT_FALSE(extended.header().instances[0].pixel.isSigned);
}

TEST(TransferSyntaxPixels, DescribesSyntaxesAndTheirDecoders) {
  EXPECT_EQ(describeTransferSyntax("1.2.840.10008.1.2").codec, PixelCodec::Native);
  EXPECT_EQ(describeTransferSyntax("1.2.840.10008.1.2.1.99").codec, PixelCodec::Native);
  EXPECT_EQ(describeTransferSyntax("1.2.840.10008.1.2.4.70").codec, PixelCodec::Dcmtk);
  EXPECT_EQ(describeTransferSyntax("1.2.840.10008.1.2.4.80").codec, PixelCodec::Dcmtk);
  EXPECT_EQ(describeTransferSyntax("1.2.840.10008.1.2.5").codec, PixelCodec::Rle);
  EXPECT_EQ(describeTransferSyntax("1.2.840.10008.1.2.4.90").codec, PixelCodec::Jpeg2000);
  EXPECT_EQ(describeTransferSyntax("1.2.840.10008.1.2.4.100").codec, PixelCodec::Unsupported);  // MPEG-2
  EXPECT_EQ(describeTransferSyntax("1.2.3.4.5.6").codec, PixelCodec::Unsupported);
  EXPECT_EQ(describeTransferSyntax("1.2.3.4.5.6").name, "unknown transfer syntax");
}

}  // namespace
}  // namespace divitor::dicom
