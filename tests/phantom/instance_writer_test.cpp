// Every encoding the instance writer offers reads back with identical pixels and
// geometry, through DCMTK directly and through DIVITOR's InstanceFile reader.
#include <gtest/gtest.h>
#include <openjpeg.h>

#include <cstring>
#include <fstream>

#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcpixel.h>
#include <dcmtk/dcmdata/dcpixseq.h>
#include <dcmtk/dcmdata/dcpxitem.h>
#include <dcmtk/dcmdata/dcrledrg.h>
#include <dcmtk/dcmdata/dcxfer.h>
#include <dcmtk/dcmjpeg/djdecode.h>
#include <dcmtk/dcmjpls/djdecode.h>

#include "core/dicom/instance_file.h"
#include "core/dicom/instance_writer.h"
#include "core/error/error.h"
#include "tests/testing/testing.h"

namespace divitor::dicom {
namespace {

struct Fixture {
  GenericHeader series;
  InstanceHeader instance;
  std::vector<int16_t> hu;
};

Fixture makeFixture(bool isSigned) {
  Fixture f;
  f.series.patient = {"PID-1", "Doe^Jane", "19800101", "F"};
  f.series.study = {"1.2.3.4", "7", "20250115", "093000", "study", "ACC1", ""};
  f.series.series.instanceUid = "1.2.3.4.5";
  f.series.series.modality = "CT";
  f.series.series.description = "Maxillary";
  f.series.series.number = 3;
  f.series.equipment.manufacturer = "DIVITOR phantom";
  InstanceHeader& in = f.instance;
  in.sopInstanceUid = "1.2.3.4.5.6";
  in.instanceNumber = 9;
  in.position = Vec3{-51.2, 20.25, 100.4};
  in.orientation = std::array<double, 6>{1, 0, 0, 0, 1, 0};
  in.pixelSpacing = std::array<double, 2>{0.4, 0.4};
  in.sliceThickness = 0.4;
  in.pixel = {48, 64, 16, isSigned ? 16 : 12, isSigned ? 15 : 11, isSigned, 1, "MONOCHROME2"};
  in.rescale = {1.0, isSigned ? 0.0 : -1024.0, true, "HU"};
  f.hu.resize(48 * 64);
  for (size_t i = 0; i < f.hu.size(); ++i)  // edges, plateaus and noise-like values, -1024..3071
    f.hu[i] = static_cast<int16_t>(i % 7 == 0 ? -1024 : (i % 5 == 0 ? 3071 : static_cast<int>((i * 2654435761u) % 4096) - 1024));
  return f;
}

void registerDecoders() {
  static const bool once = [] {
    DcmRLEDecoderRegistration::registerCodecs();
    DJDecoderRegistration::registerCodecs();
    DJLSDecoderRegistration::registerCodecs();
    return true;
  }();
  (void)once;
}

std::vector<uint8_t> firstFragment(DcmDataset& ds) {
  DcmElement* e = nullptr;
  EXPECT_TRUE(ds.findAndGetElement(DCM_PixelData, e).good());
  auto* pd = dynamic_cast<DcmPixelData*>(e);
  DcmPixelSequence* seq = nullptr;
  EXPECT_TRUE(pd->getEncapsulatedRepresentation(EXS_JPEG2000LosslessOnly, nullptr, seq).good());
  DcmPixelItem* item = nullptr;
  EXPECT_TRUE(seq->getItem(item, 1).good());
  Uint8* bytes = nullptr;
  item->getUint8Array(bytes);
  return {bytes, bytes + item->getLength()};
}

// OpenJPEG decode of a J2K codestream: the independent check for JPEG 2000.
std::vector<int32_t> decodeJ2k(const std::vector<uint8_t>& codestream) {
  struct Source {
    const std::vector<uint8_t>* data;
    size_t pos = 0;
  } src{&codestream};
  opj_stream_t* s = opj_stream_create(OPJ_J2K_STREAM_CHUNK_SIZE, OPJ_TRUE);
  opj_stream_set_user_data(s, &src, nullptr);
  opj_stream_set_user_data_length(s, codestream.size());
  opj_stream_set_read_function(s, [](void* buf, OPJ_SIZE_T n, void* u) -> OPJ_SIZE_T {
    auto* m = static_cast<Source*>(u);
    const size_t left = m->data->size() - m->pos;
    if (left == 0) return static_cast<OPJ_SIZE_T>(-1);
    n = std::min(n, left);
    std::memcpy(buf, m->data->data() + m->pos, n);
    m->pos += n;
    return n;
  });
  opj_stream_set_skip_function(s, [](OPJ_OFF_T n, void* u) -> OPJ_OFF_T {
    static_cast<Source*>(u)->pos += static_cast<size_t>(n);
    return n;
  });
  opj_stream_set_seek_function(s, [](OPJ_OFF_T n, void* u) -> OPJ_BOOL {
    static_cast<Source*>(u)->pos = static_cast<size_t>(n);
    return OPJ_TRUE;
  });
  opj_codec_t* codec = opj_create_decompress(OPJ_CODEC_J2K);
  opj_dparameters_t params;
  opj_set_default_decoder_parameters(&params);
  opj_setup_decoder(codec, &params);
  opj_image_t* image = nullptr;
  std::vector<int32_t> out;
  if (opj_read_header(s, codec, &image) && opj_decode(codec, s, image) && opj_end_decompress(codec, s))
    out.assign(image->comps[0].data, image->comps[0].data + image->comps[0].w * image->comps[0].h);
  if (image) opj_image_destroy(image);
  opj_destroy_codec(codec);
  opj_stream_destroy(s);
  return out;
}

// HU through DCMTK alone: decompress (or decode J2K with OpenJPEG), then rescale by hand.
std::vector<int16_t> dcmtkHu(DcmDataset& ds, E_TransferSyntax xfer, const Fixture& f) {
  std::vector<long> stored;
  if (xfer == EXS_JPEG2000LosslessOnly) {
    for (int32_t v : decodeJ2k(firstFragment(ds))) stored.push_back(v);
  } else {
    registerDecoders();
    EXPECT_TRUE(ds.chooseRepresentation(EXS_LittleEndianExplicit, nullptr).good());
    const Uint16* words = nullptr;
    EXPECT_TRUE(ds.findAndGetUint16Array(DCM_PixelData, words).good());
    for (size_t i = 0; words && i < f.hu.size(); ++i)
      stored.push_back(f.instance.pixel.isSigned ? static_cast<int16_t>(words[i]) : words[i]);
  }
  std::vector<int16_t> hu;
  for (long v : stored) hu.push_back(static_cast<int16_t>(v + std::lround(f.instance.rescale.intercept)));
  return hu;
}

struct Case {
  std::string name;  // syntax name or "acr-nema"
  bool isSigned;
};

class RoundTrip : public ::testing::TestWithParam<Case> {};

TEST_P(RoundTrip, DcmtkAndInstanceFileReadIdenticalPixelsAndGeometry) {
  const Case c = GetParam();
  const Fixture f = makeFixture(c.isSigned);
  testing::TempDir dir;
  WriteOptions options;
  options.acrNema = c.name == "acr-nema";
  if (!options.acrNema) options.syntax = writeSyntaxFromName(c.name);
  options.frameOfReferenceUid = "1.2.3.9";
  const auto path = dir / "x.dcm";
  writeInstance(path, f.series, f.instance, f.hu, options);
  ASSERT_FALSE(std::filesystem::exists(dir / ".x.dcm.tmp"));

  // Part 10 files carry "DICM" at 128; ACR-NEMA datasets start with group 0008.
  std::ifstream raw(path, std::ios::binary);
  char head[132] = {};
  raw.read(head, 132);
  EXPECT_EQ(std::string(head + 128, 4) == "DICM", !options.acrNema);

  DcmFileFormat file;
  ASSERT_TRUE(file.loadFile(path.c_str(), EXS_Unknown, EGL_noChange, DCM_MaxReadLength,
                            options.acrNema ? ERM_dataset : ERM_autoDetect)
                  .good());
  DcmDataset& ds = *file.getDataset();
  const E_TransferSyntax xfer = ds.getOriginalXfer();
  EXPECT_STREQ(DcmXfer(xfer).getXferID(), options.acrNema ? "1.2.840.10008.1.2" : writeSyntaxUid(options.syntax));
  OFString position;
  const DcmTagKey positionTag = options.acrNema ? DCM_RETIRED_ImagePosition : DCM_ImagePositionPatient;
  EXPECT_TRUE(ds.findAndGetOFStringArray(positionTag, position).good());
  EXPECT_EQ(std::string(position.c_str()), "-51.2\\20.25\\100.4");
  EXPECT_EQ(ds.tagExists(DCM_ImagePositionPatient), !options.acrNema);
  EXPECT_EQ(ds.tagExists(DCM_RETIRED_ImageOrientation), options.acrNema);
  EXPECT_EQ(dcmtkHu(ds, xfer, f), f.hu);

  const InstanceFile in = InstanceFile::open(path);
  ASSERT_EQ(in.frameCount(), 1u);
  const InstanceHeader& h = in.header().instances[0];
  ASSERT_TRUE(h.position);
  EXPECT_NEAR(h.position->x, -51.2, 1e-9);
  EXPECT_NEAR(h.position->z, 100.4, 1e-9);
  EXPECT_EQ(h.positionSource, options.acrNema ? GeometrySource::RetiredAcrNema : GeometrySource::Standard);
  ASSERT_TRUE(h.orientation);
  EXPECT_EQ((*h.orientation)[0], 1);
  EXPECT_EQ((*h.orientation)[4], 1);
  ASSERT_TRUE(h.pixelSpacing);
  EXPECT_DOUBLE_EQ((*h.pixelSpacing)[0], 0.4);
  EXPECT_EQ(h.pixel.rows, 48);
  EXPECT_EQ(h.pixel.columns, 64);
  EXPECT_EQ(h.rescale.intercept, f.instance.rescale.intercept);
  EXPECT_EQ(in.header().series.description, "Maxillary");
  EXPECT_EQ(in.header().study.accessionNumber, "ACC1");
  std::vector<int16_t> back(f.hu.size());
  in.decodeHu(0, back);
  EXPECT_EQ(back, f.hu);
}

std::vector<Case> allCases() {
  std::vector<Case> cases;
  for (const auto& n : writeSyntaxNames())
    for (bool s : {false, true}) cases.push_back({n, s});
  cases.push_back({"acr-nema", false});
  cases.push_back({"acr-nema", true});
  return cases;
}

INSTANTIATE_TEST_SUITE_P(Encodings, RoundTrip, ::testing::ValuesIn(allCases()), [](const auto& param) {
  std::string n = param.param.name + (param.param.isSigned ? "_signed" : "_unsigned");
  for (char& ch : n)
    if (ch == '-') ch = '_';
  return n;
});

TEST(InstanceWriter, UnknownSyntaxNameIsAUsageErrorListingTheValidNames) {
  try {
    writeSyntaxFromName("jpeg-lossy");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Usage);
    EXPECT_NE(std::string(e.what()).find("jpeg-ls"), std::string::npos);
  }
}

TEST(InstanceWriter, RefusesValuesTheStoredBitsCannotHold) {
  Fixture f = makeFixture(false);
  f.hu[5] = 3072;  // 12 bits unsigned with intercept -1024 hold -1024..3071
  testing::TempDir dir;
  try {
    writeInstance(dir / "x.dcm", f.series, f.instance, f.hu, {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("3072"), std::string::npos);
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "x.dcm"));
}

TEST(InstanceWriter, RefusesAPixelCountThatDoesNotMatchRowsAndColumns) {
  Fixture f = makeFixture(false);
  f.hu.pop_back();
  testing::TempDir dir;
  EXPECT_THROW(writeInstance(dir / "x.dcm", f.series, f.instance, f.hu, {}), Error);
  f = makeFixture(false);
  f.instance.rescale.slope = 0;
  EXPECT_THROW(writeInstance(dir / "x.dcm", f.series, f.instance, f.hu, {}), Error);
}

TEST(InstanceWriter, UnwritableFolderIsAnIoError) {
  const Fixture f = makeFixture(false);
  try {
    writeInstance("/nonexistent-divitor/x.dcm", f.series, f.instance, f.hu, {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
    EXPECT_NE(std::string(e.what()).find("/nonexistent-divitor/x.dcm"), std::string::npos);
  }
}

}  // namespace
}  // namespace divitor::dicom
