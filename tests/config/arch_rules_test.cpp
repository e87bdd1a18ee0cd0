#include "core/config/arch_rules.h"

#include <gtest/gtest.h>

namespace divitor::config {
namespace {

using batch::Arch;

std::optional<Arch> classify(const std::string& description, const std::string& protocol = "",
                             const std::string& bodyPart = "") {
  return classifyArch(defaultArchRules(), {description, protocol, bodyPart});
}

TEST(ArchRules, Defaults) {
  EXPECT_EQ(classify("Maxilla plaster"), Arch::Maxillary);
  EXPECT_EQ(classify("UPPER JAW"), Arch::Maxillary);
  EXPECT_EQ(classify("superior arch"), Arch::Maxillary);
  EXPECT_EQ(classify("cast MAX 0.2mm"), Arch::Maxillary);
  EXPECT_EQ(classify("Mandibula"), Arch::Mandible);
  EXPECT_EQ(classify("lower"), Arch::Mandible);
  EXPECT_EQ(classify("Inferior"), Arch::Mandible);
  EXPECT_EQ(classify("both arches"), Arch::Both);
  EXPECT_EQ(classify("Jaws"), Arch::Both);
  EXPECT_EQ(classify("maxilla + mandible"), Arch::Both);
  EXPECT_EQ(classify("", "", "MANDIBLE"), Arch::Mandible);
  EXPECT_EQ(classify("plaster", "dental upper"), Arch::Maxillary);
  // "max" only as a word: "Maximum" or "climax" says nothing about the jaw.
  EXPECT_EQ(classify("Maximum intensity"), std::nullopt);
  EXPECT_EQ(classify("Head routine"), std::nullopt);
  EXPECT_EQ(classify(""), std::nullopt);
}

TEST(ArchRules, FirstMatchWinsAndFieldsAreRespected) {
  const std::vector<ArchRule> rules = {
      {ArchField::ProtocolName, false, "ok", Arch::Mandible},
      {ArchField::SeriesDescription, true, "^a[0-9]+$", Arch::Maxillary},
      {ArchField::Any, false, "ok", Arch::Both},
  };
  EXPECT_EQ(classifyArch(rules, {"", "OK", ""}), Arch::Mandible);
  EXPECT_EQ(classifyArch(rules, {"A12", "", ""}), Arch::Maxillary);
  EXPECT_EQ(classifyArch(rules, {"xA12", "", ""}), std::nullopt);
  EXPECT_EQ(classifyArch(rules, {"ok", "", ""}), Arch::Both);  // the protocol-name rule does not look at descriptions
  EXPECT_EQ(classifyArch({}, {"maxilla", "", ""}), std::nullopt);
}

}  // namespace
}  // namespace divitor::config
