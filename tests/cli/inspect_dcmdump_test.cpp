// `divitor inspect` agrees with DCMTK's dcmdump on the geometry of every readable
// shared/data file: ImagePositionPatient, ImageOrientationPatient, PixelSpacing, Rows,
// Columns (and the retired ACR-NEMA tags where the standard ones are absent).
#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <map>
#include <sstream>

#include "tests/testing/testing.h"

namespace divitor {
namespace {

namespace fs = std::filesystem;

std::vector<double> parseNumbers(const std::string& text, char separator) {
  std::vector<double> values;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, separator)) {
    item.erase(0, item.find_first_not_of(' '));
    if (item.empty()) continue;
    values.push_back(std::stod(item));
  }
  return values;
}

// dcmdump +P output: one line per occurrence, "(gggg,eeee) VR [v1\v2]  # ..." or "(gggg,eeee) US 512  # ...".
std::map<std::string, std::vector<std::vector<double>>> parseDcmdump(const std::string& out) {
  std::map<std::string, std::vector<std::vector<double>>> values;
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.size() < 15 || line[0] != '(') continue;
    const std::string tag = line.substr(1, 9);
    std::string value = line.substr(15);
    value = value.substr(0, value.find('#'));
    if (const auto open = value.find('['); open != std::string::npos) value = value.substr(open + 1, value.find(']') - open - 1);
    if (value.find("no value") != std::string::npos) continue;
    values[tag].push_back(parseNumbers(value, '\\'));
  }
  return values;
}

struct InspectedInstance {
  std::string positionSource, orientationSource, spacingSource;
  std::optional<std::vector<double>> position, orientation, spacing;
  int rows = 0, columns = 0;
  std::vector<std::string> warnings;
};

// "  position (standard): -1 2 3" → source "standard", values, or nullopt for "-".
void parseGeometryLine(const std::string& line, const std::string& key, std::string& source,
                       std::optional<std::vector<double>>& values) {
  const std::string prefix = "  " + key + " (";
  if (line.rfind(prefix, 0) != 0) return;
  const auto close = line.find("): ", prefix.size());
  source = line.substr(prefix.size(), close - prefix.size());
  const std::string rest = line.substr(close + 3);
  if (rest != "-") values = parseNumbers(rest, ' ');
}

std::vector<InspectedInstance> parseInspect(const std::string& out) {
  std::vector<InspectedInstance> instances;
  std::istringstream lines(out);
  std::string line;
  bool inWarnings = false;
  std::vector<std::string> warnings;
  while (std::getline(lines, line)) {
    if (line.rfind("instance ", 0) == 0) instances.emplace_back();
    if (line.rfind("warnings:", 0) == 0) inWarnings = true;
    if (inWarnings && line.rfind("  ", 0) == 0) warnings.push_back(line.substr(2));
    if (instances.empty()) continue;
    InspectedInstance& in = instances.back();
    parseGeometryLine(line, "position", in.positionSource, in.position);
    parseGeometryLine(line, "orientation", in.orientationSource, in.orientation);
    parseGeometryLine(line, "pixel spacing", in.spacingSource, in.spacing);
    if (line.rfind("  pixel: rows ", 0) == 0) std::sscanf(line.c_str(), "  pixel: rows %d, columns %d", &in.rows, &in.columns);
  }
  for (auto& in : instances) in.warnings = warnings;
  return instances;
}

// dcmdump's values of a tag against divitor's per-frame values: one value shared by
// all frames (Enhanced CT shared groups) or one per frame.
void expectAgree(const std::vector<std::vector<double>>& dump, const std::vector<InspectedInstance>& instances,
                 std::optional<std::vector<double>> InspectedInstance::*member, const std::string& what) {
  ASSERT_TRUE(dump.size() == 1 || dump.size() == instances.size()) << what << ": dcmdump found " << dump.size();
  for (size_t i = 0; i < instances.size(); ++i) {
    const auto& mine = instances[i].*member;
    ASSERT_TRUE(mine.has_value()) << what << " missing in divitor's output, frame " << i;
    const auto& theirs = dump.size() == 1 ? dump[0] : dump[i];
    ASSERT_EQ(mine->size(), theirs.size()) << what;
    for (size_t k = 0; k < theirs.size(); ++k) EXPECT_DOUBLE_EQ((*mine)[k], theirs[k]) << what << " value " << k;
  }
}

TEST(InspectDcmdump, GeometryAgreesOnEverySharedFile) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const fs::path divitor = testing::binaryPath("divitor");
  int compared = 0;
  for (const auto& entry : fs::recursive_directory_iterator(data)) {
    const fs::path& path = entry.path();
    if (!entry.is_regular_file() || path.extension() == ".md" || path.extension() == ".txt") continue;
    const auto mine = testing::run({divitor.string(), "inspect", path.string()}, std::chrono::seconds(60));
    if (mine.exitCode != 0) {
      EXPECT_EQ(mine.exitCode, 1) << path << ": " << mine.err;  // refused: a bad-input error, never a crash
      EXPECT_NE(mine.err.find(path.string()), std::string::npos) << mine.err;
      continue;
    }
    SCOPED_TRACE(path.string());
    const auto dump = testing::run({"dcmdump", "+L", "+P", "0020,0032", "+P", "0020,0037", "+P", "0028,0030", "+P",
                                    "0028,0010", "+P", "0028,0011", "+P", "0020,0030", "+P", "0020,0035", path.string()},
                                   std::chrono::seconds(60));
    ASSERT_EQ(dump.exitCode, 0) << dump.err;
    const auto tags = parseDcmdump(dump.out);
    const auto instances = parseInspect(mine.out);
    ASSERT_FALSE(instances.empty()) << mine.out;
    const auto values = [&](const char* tag) {
      const auto it = tags.find(tag);
      return it == tags.end() ? std::vector<std::vector<double>>{} : it->second;
    };
    for (const auto& in : instances) {
      ASSERT_EQ(values("0028,0010").size(), 1u);
      EXPECT_EQ(in.rows, values("0028,0010")[0][0]);
      EXPECT_EQ(in.columns, values("0028,0011")[0][0]);
    }
    const auto standardOrRetired = [&](const char* standard, const char* retired, const std::string& source) {
      if (!values(standard).empty()) return values(standard);
      EXPECT_TRUE(values(retired).empty() || source == "acr-nema-retired") << source;
      return values(retired);
    };
    const auto positions = standardOrRetired("0020,0032", "0020,0030", instances[0].positionSource);
    if (positions.empty()) {
      EXPECT_FALSE(instances[0].position.has_value());
    } else {
      expectAgree(positions, instances, &InspectedInstance::position, "position");
    }
    const auto orientations = standardOrRetired("0020,0037", "0020,0035", instances[0].orientationSource);
    if (orientations.empty()) {
      EXPECT_FALSE(instances[0].orientation.has_value());
    } else {
      expectAgree(orientations, instances, &InspectedInstance::orientation, "orientation");
    }
    const auto spacings = values("0028,0030");
    if (!spacings.empty() && spacings[0].size() != 2) {
      // An invalid PixelSpacing (3 values in gdcm-CT-MONO2-8-abdo) is dropped with a named warning.
      EXPECT_FALSE(instances[0].spacing.has_value());
      EXPECT_TRUE(std::any_of(instances[0].warnings.begin(), instances[0].warnings.end(),
                              [](const std::string& w) { return w.rfind("invalid-vm", 0) == 0; }));
    } else if (spacings.empty()) {
      EXPECT_FALSE(instances[0].spacing.has_value());
    } else {
      expectAgree(spacings, instances, &InspectedInstance::spacing, "pixel spacing");
    }
    ++compared;
  }
  // 132 files; 11 refused when opened (the JPEG 2000 file with a corrupt codestream has a
  // readable header: only its pixels are refused, which inspect does not decode).
  EXPECT_EQ(compared, 121);
}

TEST(InspectDcmdump, DirectoryInspectionAssemblesTheSeries) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const auto result = testing::run({testing::binaryPath("divitor").string(), "inspect",
                                    (data / "ct-philips-head-phantom-5mm/series-2010-std-brain-5mm").string()});
  EXPECT_EQ(result.exitCode, 0) << result.err;
  EXPECT_NE(result.out.find("instances: 28"), std::string::npos);
  EXPECT_NE(result.out.find("volume geometry: valid"), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("size: 512 x 512 x 28"), std::string::npos) << result.out;
}

TEST(InspectDcmdump, XmlOutputAndErrors) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const std::string divitor = testing::binaryPath("divitor").string();
  const auto xml = testing::run({divitor, "inspect", "--xml", (data / "ct-vendor-singles/GH1308.dcm").string()});
  EXPECT_EQ(xml.exitCode, 0);
  EXPECT_EQ(xml.out.rfind("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<series-header version=\"1\"", 0), 0u) << xml.out;
  const auto bad = testing::run({divitor, "inspect", (data / "bad-inputs/GH178.dcm").string()});
  EXPECT_EQ(bad.exitCode, 1);
  EXPECT_NE(bad.err.find("GH178.dcm: (7FE0,0010) PixelData: missing"), std::string::npos) << bad.err;
  const auto usage = testing::run({divitor, "inspect"});
  EXPECT_EQ(usage.exitCode, 2);
  const auto option = testing::run({divitor, "inspect", "--frobnicate", "x"});
  EXPECT_EQ(option.exitCode, 2);
}

}  // namespace
}  // namespace divitor
