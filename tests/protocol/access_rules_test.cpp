#include "core/protocol/access_rules.h"

#include <gtest/gtest.h>

namespace divitor::protocol {
namespace {

using archive::ClinicRole;

archive::ExamRecord examOf(std::optional<std::string> clinic) {
  archive::ExamRecord e;
  e.code = "E1";
  e.clinic = std::move(clinic);
  return e;
}

TEST(AccessRules, ClinicSeesOnlyItsOwnExams) {
  const Caller a{"clinic-a", ClinicRole::Clinic};
  EXPECT_TRUE(maySeeExam(a, examOf("clinic-a")));
  EXPECT_FALSE(maySeeExam(a, examOf("clinic-b")));
  EXPECT_FALSE(maySeeExam(a, examOf("clinic-a2")));
  EXPECT_FALSE(maySeeExam(a, examOf(std::nullopt)));  // no receipt: lab only
  EXPECT_FALSE(maySeeExam(Caller{"", ClinicRole::Clinic}, examOf("")));
}

TEST(AccessRules, LabSeesEverythingAndAloneChangesExams) {
  const Caller lab{"lab", ClinicRole::Lab};
  EXPECT_TRUE(maySeeExam(lab, examOf("clinic-a")));
  EXPECT_TRUE(maySeeExam(lab, examOf(std::nullopt)));
  EXPECT_TRUE(mayChangeExams(lab));
  EXPECT_FALSE(mayChangeExams(Caller{"clinic-a", ClinicRole::Clinic}));
}

TEST(AccessRules, QueriesAreScopedToTheClinic) {
  const Caller a{"clinic-a", ClinicRole::Clinic};
  archive::ExamQuery q;
  EXPECT_EQ(scopeQuery(a, q)->clinic, "clinic-a");
  q.clinic = "clinic-a";
  EXPECT_EQ(scopeQuery(a, q)->clinic, "clinic-a");
  q.clinic = "clinic-b";
  EXPECT_FALSE(scopeQuery(a, q));
  const Caller lab{"lab", ClinicRole::Lab};
  EXPECT_EQ(scopeQuery(lab, q)->clinic, "clinic-b");
  q.clinic.reset();
  EXPECT_FALSE(scopeQuery(lab, q)->clinic);
}

TEST(AccessRules, BearerKeys) {
  EXPECT_EQ(bearerKey("Bearer abc123"), "abc123");
  EXPECT_EQ(bearerKey("bearer   abc123  "), "abc123");
  EXPECT_FALSE(bearerKey(""));
  EXPECT_FALSE(bearerKey("Bearer "));
  EXPECT_FALSE(bearerKey("Basic dXNlcjpwYXNz"));
  EXPECT_FALSE(bearerKey("Bearer a b"));
  EXPECT_FALSE(bearerKey("Bearer a\x01"));
  EXPECT_FALSE(bearerKey("Bearer " + std::string(300, 'a')));
}

}  // namespace
}  // namespace divitor::protocol
