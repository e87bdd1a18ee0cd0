#include "core/batch/render_batch.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include "core/batch/atomic_file.h"
#include "core/batch/exam_code.h"
#include "core/error/error.h"
#include "tests/testing/schema_readme.h"
#include "tests/testing/testing.h"

namespace divitor::batch {
namespace {

RenderBatch fullBatch() {
  RenderBatch b;
  b.examCode = "A1234";
  b.clinic = "Clinique du Lac \xc3\xa9 & <Co>";
  b.series = {{Arch::Maxillary, "1.2.826.0.1.3680043.2.1125.1", "1.2.826.0.1", "dicom/1.2.826.0.1/1.2.826.0.1.3680043.2.1125.1",
               "dicom/1.2.826.0.1/1.2.826.0.1.3680043.2.1125.1/series.xml", 300},
              {Arch::Mandible, "1.2.826.0.1.3680043.2.1125.2", "1.2.826.0.1", "/abs/path/mandible", "", std::nullopt}};
  b.preprocessing = {12.5, 1.25, 0.3, {0.1, -90, 359.999}};
  b.segmentation.thresholdHu = -312.75;
  b.referenceMarks.detect = false;
  b.referenceMarks.manual = {{Arch::Maxillary, 12, 100.5, 200}, {Arch::Maxillary, 14, 300, 210.25},
                             {Arch::Mandible, 0, 0, 0}};
  b.toothGrid = {{Arch::Maxillary, 40, {{11, 200, 100, 30, 40}, {21, 240, 100, 30, 40.5}, {55, 1, 2, 3, 4}}},
                 {Arch::Mandible, 7, {{36, 10, 10, 20, 20}}}};
  b.outputs = {Output::ArchStl, Output::Measurements, Output::Previews};
  return b;
}

RenderBatch minimalBatch() {
  RenderBatch b;
  b.examCode = "E1";
  b.series = {{Arch::Both, "1.2.3", "1.2", "dicom/1.2/1.2.3", "", std::nullopt}};
  return b;
}

std::string errorOf(const std::string& xml) {
  try {
    parseRenderBatch(xml, "b.xml");
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
    return e.what();
  }
  return "";
}

TEST(RenderBatch, RoundTripFull) {
  const RenderBatch b = fullBatch();
  const std::string xml = renderBatchToXml(b);
  EXPECT_EQ(parseRenderBatch(xml, "mem"), b);
  EXPECT_EQ(renderBatchToXml(parseRenderBatch(xml, "mem")), xml);  // stable text
}

TEST(RenderBatch, RoundTripMinimalKeepsDefaults) {
  const RenderBatch b = minimalBatch();
  const RenderBatch back = parseRenderBatch(renderBatchToXml(b), "mem");
  EXPECT_EQ(back, b);
  EXPECT_EQ(back.outputs, allOutputs());
  EXPECT_TRUE(back.referenceMarks.detect);
  EXPECT_FALSE(back.segmentation.thresholdHu);
}

TEST(RenderBatch, HandWrittenMinimalFile) {
  const RenderBatch b = parseRenderBatch(R"(<render-batch version="1">
  <exam code="E1"/>
  <series role="maxillary" series-uid="1.2.3" study-uid="1.2" directory="dicom/1.2/1.2.3"/>
</render-batch>)",
                                         "hand.xml");
  EXPECT_EQ(b.examCode, "E1");
  EXPECT_EQ(b.clinic, "");
  ASSERT_EQ(b.series.size(), 1u);
  EXPECT_EQ(b.series[0].role, Arch::Maxillary);
  EXPECT_EQ(b.preprocessing, Preprocessing{});
  EXPECT_EQ(b.outputs, allOutputs());
}

TEST(RenderBatch, WriterSortsOutputs) {
  RenderBatch b = minimalBatch();
  b.outputs = {Output::Previews, Output::ArchStl};
  EXPECT_EQ(parseRenderBatch(renderBatchToXml(b), "mem").outputs, (std::vector<Output>{Output::ArchStl, Output::Previews}));
}

TEST(RenderBatch, WriterValidates) {
  RenderBatch b = minimalBatch();
  b.examCode = "../x";
  EXPECT_THROW(renderBatchToXml(b), Error);
  b = minimalBatch();
  b.preprocessing.contrast = 0;
  try {
    renderBatchToXml(b);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("<preprocessing contrast>"), std::string::npos) << e.what();
  }
  b = fullBatch();
  b.toothGrid[0].cells[1].fdi = 31;  // a lower tooth on the maxillary key image
  try {
    validateRenderBatch(b, "mine");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("mine: <key-image[1] cell[2] fdi>"), std::string::npos) << e.what();
  }
}

TEST(RenderBatch, FileWriteIsAtomicAndReadable) {
  testing::TempDir dir;
  const auto path = dir / "A1234.render.xml";
  writeRenderBatchFile(fullBatch(), path);
  EXPECT_EQ(readRenderBatchFile(path), fullBatch());
  writeRenderBatchFile(minimalBatch(), path);  // replaced whole
  EXPECT_EQ(readRenderBatchFile(path), minimalBatch());
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1);  // no temporary left behind
  EXPECT_THROW(writeRenderBatchFile(minimalBatch(), dir / "missing" / "x.xml"), Error);
  EXPECT_THROW(readRenderBatchFile(dir / "nope.xml"), Error);
}

TEST(AtomicFile, FailureLeavesNoTemporary) {
  testing::TempDir dir;
  std::filesystem::create_directory(dir / "sub");
  writeFileAtomically(dir / "sub" / "a", "one");
  EXPECT_EQ(testing::readFile(dir / "sub" / "a"), "one");
  // Renaming over a directory fails: the old content stays and the temp file is removed.
  std::filesystem::create_directory(dir / "sub" / "d");
  testing::writeFile(dir / "sub" / "d" / "keep", "x");
  EXPECT_THROW(writeFileAtomically(dir / "sub" / "d", "two"), Error);
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "sub")) files += entry.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST(ExamCode, SafeAlphabetOnly) {
  for (const std::string ok : {"A1234", "ACC.2026_01-3", "0", "x", "_a"}) EXPECT_TRUE(isValidExamCode(ok)) << ok;
  EXPECT_TRUE(isValidExamCode(std::string(64, 'a')));
  for (const char* bad : {"", ".", "..", "../a", "a/b", "a\\b", ".hidden", "-x", "a b", "a\n", "\xc3\xa9", "a%2e"})
    EXPECT_FALSE(isValidExamCode(bad)) << bad;
  EXPECT_FALSE(isValidExamCode(std::string(65, 'a')));
}

struct BadCase {
  const char* name;
  std::string xml;
  std::string expected;
};

class RenderBatchMalformed : public ::testing::TestWithParam<BadCase> {};

TEST_P(RenderBatchMalformed, NamesLineAndAttribute) {
  const std::string message = errorOf(GetParam().xml);
  EXPECT_NE(message.find(GetParam().expected), std::string::npos) << "message: " << message;
}

const std::string kHead = "<render-batch version=\"1\">\n<exam code=\"E1\"/>\n";
const std::string kSeries = "<series role=\"both\" series-uid=\"1.2.3\" study-uid=\"1.2\" directory=\"d\"/>\n";
const std::string kMax = "<series role=\"maxillary\" series-uid=\"1.2.3\" study-uid=\"1.2\" directory=\"d\"/>\n";
const std::string kTail = "</render-batch>";

std::string deepNesting() {
  std::string s = kHead + kSeries + "<tooth-grid>";
  for (int i = 0; i < 100; ++i) s += "<key-image role=\"both\" slice=\"1\">";
  for (int i = 0; i < 100; ++i) s += "</key-image>";
  return s + "</tooth-grid>" + kTail;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, RenderBatchMalformed,
    ::testing::Values(
        BadCase{"NoVersion", "<render-batch>\n</render-batch>", "b.xml:1: <render-batch version>: missing"},
        BadCase{"FutureVersion", "<render-batch version=\"2\"><new-thing/></render-batch>",
                "b.xml:1: <render-batch version=\"2\">: unsupported version 2 (this build reads 1)"},
        BadCase{"VersionNotNumber", "<render-batch version=\"one\"/>", "<render-batch version=\"one\">: not an integer"},
        BadCase{"WrongRoot", "<batch version=\"1\"/>", "b.xml:1: <batch>: expected <render-batch>"},
        BadCase{"NoExam", "<render-batch version=\"1\">\n" + kSeries + kTail, "b.xml:1: <render-batch>: missing <exam>"},
        BadCase{"BadExamCode", "<render-batch version=\"1\">\n<exam code=\"../../etc\"/>\n" + kSeries + kTail,
                "b.xml:2: <exam code=\"../../etc\">: exam code must be"},
        BadCase{"EmptyExamCode", "<render-batch version=\"1\">\n<exam code=\"\"/>\n" + kSeries + kTail,
                "b.xml:2: <exam code=\"\">: must not be empty"},
        BadCase{"ClinicControlChars", "<render-batch version=\"1\">\n<exam code=\"E\" clinic=\"a&#10;b\"/>\n" + kSeries + kTail,
                "b.xml:2: <exam clinic=\"a\\x0ab\">: control characters"},
        BadCase{"NoSeries", kHead + kTail, "b.xml:1: <render-batch>: no <series>"},
        BadCase{"UnknownRole", kHead + "\n<series role=\"upper\" series-uid=\"1.2\" study-uid=\"1\" directory=\"d\"/>" + kTail,
                "b.xml:4: <series role=\"upper\">: expected maxillary, mandible or both"},
        BadCase{"BadSeriesUid", kHead + "<series role=\"both\" series-uid=\"1.2.x\" study-uid=\"1\" directory=\"d\"/>" + kTail,
                "b.xml:3: <series series-uid=\"1.2.x\">: not a DICOM UID"},
        BadCase{"UidDoubleDot", kHead + "<series role=\"both\" series-uid=\"1..2\" study-uid=\"1\" directory=\"d\"/>" + kTail,
                "<series series-uid=\"1..2\">: not a DICOM UID"},
        BadCase{"MissingDirectory", kHead + "<series role=\"both\" series-uid=\"1.2\" study-uid=\"1\"/>" + kTail,
                "b.xml:3: <series directory>: missing"},
        BadCase{"BadInstances", kHead + "<series role=\"both\" series-uid=\"1.2\" study-uid=\"1\" directory=\"d\" instances=\"0\"/>" + kTail,
                "<series instances=\"0\">: must be in 1..100000"},
        BadCase{"BothWithAnother", kHead + kSeries + "\n<series role=\"mandible\" series-uid=\"1.2.4\" study-uid=\"1.2\" directory=\"e\"/>" + kTail,
                "b.xml:5: <series role=\"mandible\">: a series with role both must be the only series"},
        BadCase{"TwoMaxillary", kHead + kMax + "<series role=\"maxillary\" series-uid=\"1.2.4\" study-uid=\"1.2\" directory=\"e\"/>" + kTail,
                "b.xml:4: <series role=\"maxillary\">: two series with role maxillary"},
        BadCase{"SameSeriesTwice", kHead + kMax + "<series role=\"mandible\" series-uid=\"1.2.3\" study-uid=\"1.2\" directory=\"e\"/>" + kTail,
                "<series series-uid=\"1.2.3\">: the same series twice"},
        BadCase{"UnknownAttribute", kHead + "<series role=\"both\" series-uid=\"1.2\" study-uid=\"1\" directory=\"d\" colour=\"red\"/>" + kTail,
                "b.xml:3: <series colour=\"red\">: unknown attribute"},
        BadCase{"UnknownElement", kHead + kSeries + "<postprocessing/>" + kTail, "b.xml:4: <postprocessing>: unknown element"},
        BadCase{"OutOfOrder", kHead + kSeries + "<outputs><output name=\"cuts\"/></outputs>\n<segmentation/>" + kTail,
                "b.xml:5: <segmentation>: out of order"},
        BadCase{"BrightnessRange", kHead + kSeries + "<preprocessing brightness=\"5000\"/>" + kTail,
                "b.xml:4: <preprocessing brightness=\"5000\">: must be in -2000..2000"},
        BadCase{"ContrastZero", kHead + kSeries + "<preprocessing contrast=\"0\"/>" + kTail, "<preprocessing contrast=\"0\">: must be in (0, 10]"},
        BadCase{"SmoothingNotNumber", kHead + kSeries + "<preprocessing smoothing=\"soft\"/>" + kTail,
                "<preprocessing smoothing=\"soft\">: not a number"},
        BadCase{"SmoothingNan", kHead + kSeries + "<preprocessing smoothing=\"nan\"/>" + kTail, "<preprocessing smoothing=\"nan\">: not a number"},
        BadCase{"SmoothingInf", kHead + kSeries + "<preprocessing smoothing=\"inf\"/>" + kTail, "not a number"},
        BadCase{"RotationRange", kHead + kSeries + "<preprocessing>\n<rotation z=\"400\"/></preprocessing>" + kTail,
                "b.xml:5: <rotation z=\"400\">: must be in -360..360"},
        BadCase{"TwoRotations", kHead + kSeries + "<preprocessing><rotation/>\n<rotation/></preprocessing>" + kTail,
                "b.xml:5: <rotation>: given more than once"},
        BadCase{"ThresholdWord", kHead + kSeries + "<segmentation threshold=\"high\"/>" + kTail,
                "b.xml:4: <segmentation threshold=\"high\">: not a number"},
        BadCase{"ThresholdRange", kHead + kSeries + "<segmentation threshold=\"5000\"/>" + kTail,
                "<segmentation threshold=\"5000\">: must be in -1024..3071"},
        BadCase{"DetectWord", kHead + kSeries + "<reference-marks detect=\"yes\"/>" + kTail,
                "<reference-marks detect=\"yes\">: expected auto or off"},
        BadCase{"MarkForMissingSeries", kHead + kMax + "<reference-marks>\n<mark role=\"mandible\" slice=\"1\" column=\"2\" row=\"3\"/></reference-marks>" + kTail,
                "b.xml:5: <mark role=\"mandible\">: no series with role mandible"},
        BadCase{"ThreeMarks", kHead + kMax + "<reference-marks><mark role=\"maxillary\" slice=\"1\" column=\"2\" row=\"3\"/>"
                "<mark role=\"maxillary\" slice=\"1\" column=\"2\" row=\"3\"/>\n<mark role=\"maxillary\" slice=\"1\" column=\"2\" row=\"3\"/>"
                "</reference-marks>" + kTail,
                "b.xml:5: <mark role=\"maxillary\">: more than two marks for maxillary"},
        BadCase{"MarkMissingRow", kHead + kMax + "<reference-marks><mark role=\"maxillary\" slice=\"1\" column=\"2\"/></reference-marks>" + kTail,
                "<mark row>: missing"},
        BadCase{"MarkNegativeSlice", kHead + kMax + "<reference-marks><mark role=\"maxillary\" slice=\"-1\" column=\"2\" row=\"1\"/></reference-marks>" + kTail,
                "<mark slice=\"-1\">: must be in 0..100000"},
        BadCase{"MarkSliceHuge", kHead + kMax + "<reference-marks><mark role=\"maxillary\" slice=\"99999999999\" column=\"2\" row=\"1\"/></reference-marks>" + kTail,
                "<mark slice=\"99999999999\">: out of range"},
        BadCase{"FdiWrongJaw", kHead + kMax + "<tooth-grid><key-image role=\"maxillary\" slice=\"3\">\n<cell fdi=\"36\" column=\"1\" row=\"1\" width=\"2\" height=\"2\"/></key-image></tooth-grid>" + kTail,
                "b.xml:5: <cell fdi=\"36\">: not an FDI tooth number of the maxillary jaw"},
        BadCase{"FdiNotATooth", kHead + kSeries + "<tooth-grid><key-image role=\"both\" slice=\"3\"><cell fdi=\"19\" column=\"1\" row=\"1\" width=\"2\" height=\"2\"/></key-image></tooth-grid>" + kTail,
                "<cell fdi=\"19\">: not an FDI tooth number"},
        BadCase{"FdiDeciduousSix", kHead + kSeries + "<tooth-grid><key-image role=\"both\" slice=\"3\"><cell fdi=\"56\" column=\"1\" row=\"1\" width=\"2\" height=\"2\"/></key-image></tooth-grid>" + kTail,
                "<cell fdi=\"56\">"},
        BadCase{"FdiTwice", kHead + kSeries + "<tooth-grid><key-image role=\"both\" slice=\"3\"><cell fdi=\"11\" column=\"1\" row=\"1\" width=\"2\" height=\"2\"/>"
                "\n<cell fdi=\"11\" column=\"5\" row=\"1\" width=\"2\" height=\"2\"/></key-image></tooth-grid>" + kTail,
                "b.xml:5: <cell fdi=\"11\">: tooth given twice in one key image"},
        BadCase{"CellZeroWidth", kHead + kSeries + "<tooth-grid><key-image role=\"both\" slice=\"3\"><cell fdi=\"11\" column=\"1\" row=\"1\" width=\"0\" height=\"2\"/></key-image></tooth-grid>" + kTail,
                "<cell width=\"0\">: must be in (0, 100000]"},
        BadCase{"KeyImageWithoutCells", kHead + kSeries + "<tooth-grid>\n<key-image role=\"both\" slice=\"3\"/></tooth-grid>" + kTail,
                "b.xml:5: <key-image>: no <cell>"},
        BadCase{"KeyImageForMissingSeries", kHead + kMax + "<tooth-grid><key-image role=\"mandible\" slice=\"3\"><cell fdi=\"31\" column=\"1\" row=\"1\" width=\"2\" height=\"2\"/></key-image></tooth-grid>" + kTail,
                "<key-image role=\"mandible\">: no series with role mandible"},
        BadCase{"UnknownOutput", kHead + kSeries + "<outputs>\n<output name=\"gcode\"/></outputs>" + kTail,
                "b.xml:5: <output name=\"gcode\">: unknown output"},
        BadCase{"OutputTwice", kHead + kSeries + "<outputs><output name=\"cuts\"/><output name=\"cuts\"/></outputs>" + kTail,
                "<output name=\"cuts\">: given twice"},
        BadCase{"NoOutputs", kHead + kSeries + "<outputs/>" + kTail, "b.xml:4: <outputs>: no <output>"},
        BadCase{"TextInside", kHead + kSeries + "<segmentation>auto</segmentation>" + kTail,
                "b.xml:4: <segmentation>: text content is not allowed"},
        BadCase{"Truncated", kHead + "<series role=\"both\" series-uid=\"1.2", "b.xml:3: malformed XML"},
        BadCase{"Empty", "", "b.xml:1: empty document"},
        BadCase{"NotXml", "{\"exam\": \"E1\"}", "malformed XML"},
        BadCase{"Dtd", "<!DOCTYPE render-batch [<!ENTITY e \"x\">]>\n" + kHead + kSeries + kTail,
                "b.xml:1: DTD and entity declarations are not allowed"},
        BadCase{"BillionLaughs",
                "<?xml version=\"1.0\"?>\n<!DOCTYPE lolz [\n <!ENTITY lol \"lol\">\n <!ENTITY lol2 \"&lol;&lol;&lol;&lol;&lol;\">\n"
                " <!ENTITY lol3 \"&lol2;&lol2;&lol2;&lol2;&lol2;\">\n]>\n<render-batch version=\"1\"><exam code=\"&lol3;\"/></render-batch>",
                "b.xml:2: DTD and entity declarations are not allowed"},
        BadCase{"ExternalEntity", "<!DOCTYPE r SYSTEM \"http://example.org/x.dtd\">\n<render-batch version=\"1\"/>",
                "DTD and entity declarations are not allowed"},
        BadCase{"UndeclaredEntity", "<render-batch version=\"1\"><exam code=\"&xxe;\"/>" + kSeries + kTail, "<exam code=\"&xxe;\">"},
        BadCase{"DeepNesting", deepNesting(), "b.xml: elements nested deeper than 16"},
        BadCase{"TwoRoots", kHead + kSeries + kTail + "\n<render-batch version=\"1\"/>", "malformed XML"}),
    [](const ::testing::TestParamInfo<BadCase>& c) { return std::string(c.param.name); });

TEST(RenderBatch, HugeDocumentIsRefused) {
  std::string xml = kHead + kSeries + "<!--" + std::string(2 << 20, 'x') + "-->" + kTail;
  EXPECT_NE(errorOf(xml).find("larger than the limit"), std::string::npos);
  testing::TempDir dir;
  testing::writeFile(dir / "big.render.xml", xml);
  try {
    readRenderBatchFile(dir / "big.render.xml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("big.render.xml: document larger than the limit"), std::string::npos) << e.what();
  }
}

TEST(RenderBatch, ManyAttributesAndElementsStayBounded) {
  // 10,000 series elements (under the size limit): refused by the rules, quickly and without a crash.
  std::string xml = kHead;
  for (int i = 0; i < 10000; ++i) xml += "<series role=\"both\" series-uid=\"1.2\" study-uid=\"1\" directory=\"d\"/>";
  xml += kTail;
  EXPECT_NE(errorOf(xml).find("at most two series"), std::string::npos);
}

TEST(RenderBatch, RandomMutationsNeverCrash) {
  const std::string good = renderBatchToXml(fullBatch());
  std::uint32_t state = 12345;
  auto next = [&] { return state = state * 1664525u + 1013904223u; };
  int rejected = 0;
  for (int i = 0; i < 2000; ++i) {
    std::string xml = good;
    for (int k = 0; k < 3; ++k) {
      const std::size_t at = next() % xml.size();
      switch (next() % 3) {
        case 0: xml[at] = static_cast<char>(next() & 0xff); break;
        case 1: xml.erase(at, 1 + next() % 8); break;
        default: xml.resize(at); break;
      }
      if (xml.empty()) break;
    }
    try {
      parseRenderBatch(xml, "m.xml");
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput);
      EXPECT_EQ(std::string(e.what()).rfind("m.xml", 0), 0u) << e.what();
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 1000);
}

// The XSD accepts what the writer writes and refuses what the reader refuses.
bool haveXmllint() { return testing::run({"sh", "-c", "command -v xmllint"}).exitCode == 0; }

int xmllintSchema(const std::filesystem::path& file, std::string* err = nullptr) {
  const auto xsd = testing::sourceDir() / "config" / "render-batch.xsd";
  const auto r = testing::run({"xmllint", "--noout", "--nonet", "--schema", xsd.string(), file.string()});
  if (err) *err = r.err;
  return r.exitCode;
}

TEST(RenderBatchSchema, WrittenFilesValidate) {
  ASSERT_TRUE(haveXmllint()) << "xmllint (libxml2-utils, installed by scripts/setup) not found";
  testing::TempDir dir;
  for (const RenderBatch& b : {fullBatch(), minimalBatch()}) {
    const auto path = dir / (b.examCode + ".render.xml");
    writeRenderBatchFile(b, path);
    std::string err;
    EXPECT_EQ(xmllintSchema(path, &err), 0) << err;
  }
}

TEST(RenderBatchSchema, RefusesWhatTheReaderRefuses) {
  ASSERT_TRUE(haveXmllint()) << "xmllint (libxml2-utils, installed by scripts/setup) not found";
  testing::TempDir dir;
  const std::vector<std::string> bad = {
      kHead + kSeries + "<postprocessing/>" + kTail,
      kHead + kSeries + "<outputs><output name=\"cuts\"/></outputs><segmentation/>" + kTail,
      kHead + kSeries + "<segmentation threshold=\"high\"/>" + kTail,
      kHead + "<series role=\"upper\" series-uid=\"1.2\" study-uid=\"1\" directory=\"d\"/>" + kTail,
      "<render-batch version=\"2\"><exam code=\"E\"/>" + kSeries + kTail,
      "<render-batch version=\"1\"><exam code=\"../x\"/>" + kSeries + kTail,
      kHead + kTail,
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const auto path = dir / ("bad" + std::to_string(i) + ".xml");
    testing::writeFile(path, bad[i]);
    EXPECT_NE(xmllintSchema(path), 0) << bad[i];
    EXPECT_THROW(parseRenderBatch(bad[i], "x"), Error) << bad[i];
  }
}

// The README's render batch table names every attribute of config/render-batch.xsd.
TEST(RenderBatchSchema, ReadmeDocumentsEveryAttribute) {
  for (const std::string& missing :
       testing::attributesMissingFromReadme("render-batch.xsd", "render-batch", "Render batch file"))
    ADD_FAILURE() << "docs, ## Render batch file: no row for " << missing;
}

}  // namespace
}  // namespace divitor::batch
