// Every compressed file decodes voxel-identical to DCMTK's own command-line decoders
// (dcmdrle, dcmdjpeg, dcmdjpls: the file is decompressed by the tool, then read as
// native pixel data), whatever its fragmentation: the shared data as it is, files made
// with dcmcrle / dcmcjpeg / dcmcjpls in small fragments, and frames re-fragmented here
// with and without a basic offset table and with odd-length items. A frame whose
// stream is short is an error naming the file and frame, never filled pixels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <optional>
#include <thread>

#include <dcmtk/oflog/oflog.h>

#include "core/dicom/dcmtk_warnings.h"
#include "core/dicom/instance_file.h"
#include "core/dicom/transfer_syntax.h"
#include "core/error/error.h"
#include "tests/dicom/dicom_test_support.h"

namespace divitor::dicom {
namespace {

namespace fs = std::filesystem;
using test::decodeAll;
using test::fileBytes;

const fs::path kShared = "/work/shared/data";

// The DCMTK tool that decompresses this syntax, or "" when there is none here.
std::string decompressorFor(const TransferSyntax& s) {
  if (s.codec == PixelCodec::Rle) return "dcmdrle";
  if (s.uid.rfind("1.2.840.10008.1.2.4.8", 0) == 0) return "dcmdjpls";  // .80 .81
  if (s.codec == PixelCodec::Dcmtk) return "dcmdjpeg";
  return "";
}

// Decompresses with the DCMTK tool into dir and decodes that native file.
std::vector<std::vector<int16_t>> referenceFrames(const fs::path& file, const std::string& tool, const fs::path& dir) {
  const fs::path out = dir / (file.filename().string() + ".native.dcm");
  const testing::RunResult r = testing::run({tool, file.string(), out.string()});
  EXPECT_EQ(r.exitCode, 0) << tool << " " << file << ": " << r.err;
  const InstanceFile native = InstanceFile::open(out);
  EXPECT_EQ(describeTransferSyntax(native.header().instances.at(0).transferSyntaxUid).codec, PixelCodec::Native);
  return decodeAll(native);
}

void expectIdentical(const std::vector<std::vector<int16_t>>& got, const std::vector<std::vector<int16_t>>& want,
                     const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t f = 0; f < got.size(); ++f) {
    ASSERT_EQ(got[f].size(), want[f].size()) << what << " frame " << f;
    size_t differ = 0;
    for (size_t i = 0; i < got[f].size(); ++i) differ += got[f][i] != want[f][i] ? 1 : 0;
    EXPECT_EQ(differ, 0u) << what << " frame " << f << ": " << differ << " of " << got[f].size() << " voxels differ";
  }
}

// The encapsulated pixel data of an explicit-VR little-endian file: its items (the
// basic offset table first) and the bytes around them.
struct Encapsulated {
  std::vector<uint8_t> before, after;
  std::vector<std::vector<uint8_t>> items;
};

uint32_t le32(const uint8_t* p) { return p[0] | (p[1] << 8) | (p[2] << 16) | (static_cast<uint32_t>(p[3]) << 24); }
void put32(std::vector<uint8_t>& v, uint32_t x) {
  for (int k = 0; k < 4; ++k) v.push_back(static_cast<uint8_t>(x >> (8 * k)));
}
void putItem(std::vector<uint8_t>& v, uint16_t element, const std::vector<uint8_t>& value) {
  const uint8_t tag[] = {0xFE, 0xFF, static_cast<uint8_t>(element & 0xFF), static_cast<uint8_t>(element >> 8)};
  v.insert(v.end(), tag, tag + 4);
  put32(v, static_cast<uint32_t>(value.size()));
  v.insert(v.end(), value.begin(), value.end());
}

Encapsulated splitEncapsulated(const std::vector<uint8_t>& bytes) {
  // (7FE0,0010) OB (or OW, as some writers put it), undefined length.
  uint8_t tag[] = {0xE0, 0x7F, 0x10, 0x00, 'O', 'B', 0, 0, 0xFF, 0xFF, 0xFF, 0xFF};
  size_t at = std::string::npos;
  for (size_t i = bytes.size() - sizeof tag; i-- > 0 && at == std::string::npos;)
    for (const uint8_t vr : {uint8_t{'B'}, uint8_t{'W'}}) {
      tag[5] = vr;
      if (std::memcmp(&bytes[i], tag, sizeof tag) == 0) at = i;
    }
  if (at == std::string::npos) throw std::runtime_error("no encapsulated pixel data");
  Encapsulated e;
  e.before.assign(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(at + sizeof tag));
  size_t p = at + sizeof tag;
  while (true) {
    const uint32_t element = bytes[p + 2] | (bytes[p + 3] << 8), length = le32(&bytes[p + 4]);
    p += 8;
    if (element == 0xE0DD) break;
    e.items.emplace_back(bytes.begin() + static_cast<std::ptrdiff_t>(p), bytes.begin() + static_cast<std::ptrdiff_t>(p + length));
    p += length;
  }
  e.after.assign(bytes.begin() + static_cast<std::ptrdiff_t>(p), bytes.end());
  return e;
}

enum class Table { Keep, Empty, Rebuild };

// Each frame's fragment cut into `pieces` items (lengths odd when oddLengths and the
// frame allows it), written to `out`.
void refragment(const fs::path& in, const fs::path& out, size_t pieces, Table table, bool oddLengths = false) {
  Encapsulated e = splitEncapsulated(fileBytes(in));
  std::vector<std::vector<uint8_t>> items;
  std::vector<uint32_t> starts;
  uint32_t offset = 0;
  for (size_t f = 1; f < e.items.size(); ++f) {
    const auto& frame = e.items[f];
    starts.push_back(offset);
    size_t size = frame.size() / pieces;
    if (!oddLengths) size &= ~size_t{1};
    else if (size % 2 == 0) --size;
    for (size_t k = 0, at = 0; k < pieces; ++k) {
      const size_t end = k + 1 == pieces ? frame.size() : at + size;
      items.emplace_back(frame.begin() + static_cast<std::ptrdiff_t>(at), frame.begin() + static_cast<std::ptrdiff_t>(end));
      offset += static_cast<uint32_t>(8 + end - at);
      at = end;
    }
  }
  std::vector<uint8_t> bot = e.items[0];
  if (table == Table::Empty) bot.clear();
  if (table == Table::Rebuild) {
    bot.clear();
    for (uint32_t s : starts) put32(bot, s);
  }
  std::vector<uint8_t> bytes = e.before;
  putItem(bytes, 0xE000, bot);
  for (const auto& item : items) putItem(bytes, 0xE000, item);
  putItem(bytes, 0xE0DD, {});
  bytes.insert(bytes.end(), e.after.begin(), e.after.end());
  testing::writeFile(out, std::string(bytes.begin(), bytes.end()));
}

// Compares a file to its DCMTK decompression; returns false when no tool decodes its syntax.
bool compareToDcmtk(const fs::path& file, const fs::path& dir) {
  const InstanceFile ours = InstanceFile::open(file);
  const std::string tool = decompressorFor(describeTransferSyntax(ours.header().instances.at(0).transferSyntaxUid));
  if (tool.empty()) return false;
  expectIdentical(decodeAll(ours), referenceFrames(file, tool, dir), file.string());
  return true;
}

// OpenJPEG's own tool on the frame's codestream (its fragments joined), the samples
// rescaled as the header says: what a JPEG 2000 frame must decode to.
std::vector<int16_t> opjReference(const fs::path& file, const fs::path& dir) {
  const Encapsulated e = splitEncapsulated(fileBytes(file));
  std::vector<uint8_t> codestream;
  for (size_t i = 1; i < e.items.size(); ++i) codestream.insert(codestream.end(), e.items[i].begin(), e.items[i].end());
  const fs::path j2k = dir / (file.filename().string() + ".j2k"), raw = dir / (file.filename().string() + ".rawl");
  testing::writeFile(j2k, std::string(codestream.begin(), codestream.end()));
  const testing::RunResult r = testing::run({"opj_decompress", "-i", j2k.string(), "-o", raw.string()});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  // SIZ: Ssiz of the first component at byte 42 (bit 7: signed).
  const bool codestreamSigned = (codestream.at(42) & 0x80) != 0;
  const InstanceFile dicom = InstanceFile::open(file);
  const auto& h = dicom.header().instances.at(0);
  const std::vector<uint8_t> bytes = fileBytes(raw);
  std::vector<int16_t> hu(bytes.size() / 2);
  for (size_t i = 0; i < hu.size(); ++i) {
    const auto bits = static_cast<uint16_t>(bytes[2 * i] | (bytes[2 * i + 1] << 8));
    const double stored = codestreamSigned ? static_cast<int16_t>(bits) : bits;
    hu[i] = static_cast<int16_t>(std::floor(std::clamp(stored * h.rescale.slope + h.rescale.intercept, -32768.0, 32767.0) + 0.5));
  }
  return hu;
}

TEST(DecoderIdentity, Jpeg2000DecodesAsOpenJpegsTool) {
  // scripts/setup installs it: its absence is a failure, not a skip.
  ASSERT_EQ(testing::run({"sh", "-c", "command -v opj_decompress"}).exitCode, 0)
      << "opj_decompress (libopenjp2-tools) is not installed: run scripts/setup";
  testing::TempDir tmp;
  for (const char* name : {"CTImage.dcm_JPEG2000LosslessOnlyTransferSyntax_1.2.840.10008.1.2.4.90.dcm",
                           "CTImage.dcm_JPEG2000TransferSyntax_1.2.840.10008.1.2.4.91.dcm"}) {
    const fs::path file = kShared / "ct-one-slice-all-syntaxes" / name;
    SCOPED_TRACE(name);
    expectIdentical(decodeAll(InstanceFile::open(file)), {opjReference(file, tmp.path())}, name);
  }
}

TEST(DecoderIdentity, EveryCompressedSharedFileDecodesAsDcmtksTools) {
  testing::TempDir tmp;
  int compared = 0, jpeg2000 = 0;
  for (const auto& entry : fs::recursive_directory_iterator(kShared)) {
    if (!entry.is_regular_file() || entry.path().string().find("/bad-inputs/") != std::string::npos) continue;
    std::optional<InstanceFile> file;
    try {
      file.emplace(InstanceFile::open(entry.path()));
    } catch (const Error&) {
      continue;  // not DICOM (READMEs, meshes)
    }
    const TransferSyntax syntax = describeTransferSyntax(file->header().instances.at(0).transferSyntaxUid);
    if (syntax.codec == PixelCodec::Native) continue;
    if (syntax.codec == PixelCodec::Jpeg2000) {
      ++jpeg2000;  // no OpenJPEG command-line tool here; the codec tests compare it to the native original
      continue;
    }
    SCOPED_TRACE(entry.path().string());
    ASSERT_TRUE(compareToDcmtk(entry.path(), tmp.path()));
    ++compared;
  }
  // RLE (2), JPEG (11: six of the one slice, the fragmented multi-frame, four vendor files), JPEG-LS (2).
  EXPECT_EQ(compared, 15);
  EXPECT_EQ(jpeg2000, 2);
}

const fs::path kOneSlice = kShared / "ct-one-slice-all-syntaxes";
const fs::path kRle = kOneSlice / "CTImage.dcm_RLELosslessTransferSyntax_1.2.840.10008.1.2.5.dcm";
const fs::path kJpegLossless = kOneSlice / "CTImage.dcm_JPEGProcess14SV1TransferSyntax_1.2.840.10008.1.2.4.70.dcm";
const fs::path kMultiRle = kShared / "ct-enhanced-multiframe/CT0012.not_fragmented_bot_rle.dcm";

TEST(DecoderIdentity, OneFrameOverSeveralFragmentsWithAndWithoutOffsetTableAndOddItems) {
  testing::TempDir tmp;
  const auto rleTruth = referenceFrames(kRle, "dcmdrle", tmp.path());
  const auto jpegTruth = referenceFrames(kJpegLossless, "dcmdjpeg", tmp.path());
  struct Case {
    fs::path source;
    const std::vector<std::vector<int16_t>>* truth;
    size_t pieces;
    Table table;
    bool odd;
  };
  int n = 0;
  for (const Case& c : {Case{kRle, &rleTruth, 3, Table::Keep, false}, Case{kRle, &rleTruth, 5, Table::Empty, false},
                        Case{kRle, &rleTruth, 4, Table::Rebuild, true}, Case{kRle, &rleTruth, 2, Table::Empty, true},
                        Case{kJpegLossless, &jpegTruth, 3, Table::Keep, false},
                        Case{kJpegLossless, &jpegTruth, 5, Table::Empty, false},
                        Case{kJpegLossless, &jpegTruth, 4, Table::Rebuild, false}}) {
    const fs::path made = tmp / ("made-" + std::to_string(n++) + ".dcm");
    refragment(c.source, made, c.pieces, c.table, c.odd);
    SCOPED_TRACE(made.filename().string() + " from " + c.source.filename().string() + " in " + std::to_string(c.pieces) +
                 " fragments" + (c.odd ? ", odd lengths" : ""));
    expectIdentical(decodeAll(InstanceFile::open(made)), *c.truth, made.string());
    // DCMTK's tool agrees on the re-fragmented file too.
    expectIdentical(decodeAll(InstanceFile::open(made)),
                    referenceFrames(made, c.source == kRle ? "dcmdrle" : "dcmdjpeg", tmp.path()), made.string());
  }
}

// DCMTK reads an odd-length item with a pad byte that its JPEG codec then decodes as data
// (dcmdjpeg gives 183,630 of 262,144 voxels wrong here, with no warning): refused.
TEST(DecoderIdentity, JpegWithOddLengthItemsInsideAFrameIsRefusedNotMisdecoded) {
  testing::TempDir tmp;
  refragment(kJpegLossless, tmp / "odd.dcm", 4, Table::Rebuild, true);
  try {
    decodeAll(InstanceFile::open(tmp / "odd.dcm"));
    ADD_FAILURE() << "decoded a JPEG frame over odd-length items";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("odd.dcm"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("odd length"), std::string::npos) << e.what();
  }
}

TEST(DecoderIdentity, MultiFrameRleOverSeveralFragmentsNeedsItsOffsetTable) {
  testing::TempDir tmp;
  const auto truth = referenceFrames(kMultiRle, "dcmdrle", tmp.path());
  ASSERT_EQ(truth.size(), 2u);
  refragment(kMultiRle, tmp / "bot.dcm", 3, Table::Rebuild);
  expectIdentical(decodeAll(InstanceFile::open(tmp / "bot.dcm")), truth, "multi-frame RLE, 3 fragments a frame, offset table");
  // Without the table nothing says where frame 1 starts (RLE headers look like data): an error, not a guess.
  refragment(kMultiRle, tmp / "nobot.dcm", 3, Table::Empty);
  const InstanceFile file = InstanceFile::open(tmp / "nobot.dcm");
  try {
    decodeAll(file);
    ADD_FAILURE() << "decoded a multi-frame RLE file whose frames cannot be told apart";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("nobot.dcm"), std::string::npos) << e.what();
  }
}

TEST(DecoderIdentity, FilesMadeByDcmtksEncodersInSmallFragments) {
  testing::TempDir tmp;
  // A native slice of the Philips series and the two-frame enhanced CT, each compressed by
  // DCMTK's encoders into 8 KiB fragments, with and without an offset table.
  const fs::path slice = *std::find_if(fs::directory_iterator(kShared / "ct-philips-head-phantom-5mm/series-2010-std-brain-5mm"),
                                       fs::directory_iterator(), [](const auto& e) { return e.is_regular_file(); });
  const fs::path multi = kShared / "ct-enhanced-multiframe/CT0012.explicit_little_endian.dcm";
  int n = 0;
  for (const fs::path& source : {slice, multi}) {
    const auto truth = decodeAll(InstanceFile::open(source));
    for (const std::vector<std::string>& encoder :
         {std::vector<std::string>{"dcmcrle", "+fs", "8"}, {"dcmcrle", "+fs", "8", "-ot"},
          {"dcmcjpeg", "+e1", "+fs", "8"}, {"dcmcjpeg", "+e1", "+fs", "8", "-ot"}, {"dcmcjpls", "+fs", "8"},
          {"dcmcjpls", "+fs", "8", "-ot"}}) {
      const fs::path made = tmp / ("enc-" + std::to_string(n++) + ".dcm");
      std::vector<std::string> argv = encoder;
      argv.push_back(source.string());
      argv.push_back(made.string());
      const auto r = testing::run(argv);
      ASSERT_EQ(r.exitCode, 0) << r.err;
      std::string what = source.filename().string();
      for (const auto& a : encoder) what += " " + a;
      SCOPED_TRACE(what);
      const bool multiFrameRleWithoutTable = encoder[0] == "dcmcrle" && encoder.back() == "-ot" && truth.size() > 1;
      if (multiFrameRleWithoutTable) {
        EXPECT_THROW(decodeAll(InstanceFile::open(made)), Error);
        continue;
      }
      const auto got = decodeAll(InstanceFile::open(made));
      expectIdentical(got, truth, what + " against the native original");
      ASSERT_TRUE(compareToDcmtk(made, tmp.path()));
    }
  }
}

TEST(DecoderIdentity, ATruncatedFrameIsAnErrorNamingFileAndFrameNeverFilledPixels) {
  testing::TempDir tmp;
  for (const fs::path& source : {kRle, kJpegLossless}) {
    // The frame's stream cut to two thirds: every codec would run out of data.
    Encapsulated e = splitEncapsulated(fileBytes(source));
    e.items[1].resize((e.items[1].size() * 2 / 3) & ~size_t{1});
    std::vector<uint8_t> bytes = e.before;
    for (const auto& item : e.items) putItem(bytes, 0xE000, item);
    putItem(bytes, 0xE0DD, {});
    bytes.insert(bytes.end(), e.after.begin(), e.after.end());
    const fs::path cut = tmp / ("cut-" + source.filename().string());
    testing::writeFile(cut, std::string(bytes.begin(), bytes.end()));
    try {
      decodeAll(InstanceFile::open(cut));
      ADD_FAILURE() << "decoded a truncated frame of " << source.filename();
    } catch (const Error& err) {
      EXPECT_EQ(err.kind(), ErrorKind::BadInput) << err.what();
      EXPECT_NE(std::string(err.what()).find(cut.string()), std::string::npos) << err.what();
      EXPECT_NE(std::string(err.what()).find("frame 0"), std::string::npos) << err.what();
      std::cout << "[ refused  ] " << err.what() << "\n";
    }
  }
}

// DCMTK's codecs say "filling remaining pixels" only in a log line: a capture on the
// decoding thread sees it, nothing else does.
TEST(DecoderIdentity, DcmtkWarningsAreCapturedOnTheirOwnThreadOnly) {
  const OFLogger logger = OFLog::getLogger("dcmtk.dcmdata");
  OFLOG_WARN(logger, "before any capture");
  DcmtkWarningCapture outer;
  {
    DcmtkWarningCapture inner;
    OFLOG_WARN(logger, "RLE decoder is finished but has produced insufficient data for this stripe, filling remaining pixels");
    OFLOG_INFO(logger, "an info line");
    std::thread other([&] { OFLOG_WARN(logger, "another thread's warning"); });
    other.join();
    ASSERT_EQ(inner.messages().size(), 1u);
    EXPECT_NE(inner.messages()[0].find("filling remaining pixels"), std::string::npos);
  }
  EXPECT_EQ(outer.messages().size(), 1u) << "a nested capture hands its messages to the outer one";
}

}  // namespace
}  // namespace divitor::dicom
