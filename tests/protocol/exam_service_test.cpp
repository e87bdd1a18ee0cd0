#include "core/protocol/exam_service.h"

#include <gtest/gtest.h>

#include "core/archive/api_key.h"
#include "core/archive/sqlite_index.h"
#include "tests/protocol/exam_fixture.h"
#include "tests/testing/testing.h"

namespace divitor::protocol {
namespace {

using archive::ClinicRole;

class ExamServiceTest : public ::testing::Test {
 protected:
  testing::TempDir tmp;
  archive::SqliteIndex index{tmp / "index.sqlite"};
  ExamService service{index, ServiceOptions{tmp / "exams", 2, 3}, [] { return archive::Timestamp{1766000000000}; }};
  const Caller a{"clinic-a", ClinicRole::Clinic};
  const Caller b{"clinic-b", ClinicRole::Clinic};
  const Caller lab{"lab", ClinicRole::Lab};

  void SetUp() override {
    testing::indexExam(index, "A1", "clinic-a", "PA1", "20261201");
    testing::indexExam(index, "A2", "clinic-a", "PA2", "20261202");
    testing::indexExam(index, "A3", "clinic-a", "PA3", "20261203");
    testing::indexExam(index, "B1", "clinic-b", "PB1", "20261201");
    testing::indexExam(index, "N1", std::nullopt, "PN1", "20261201", archive::ExamState::Receiving);
    testing::writeExamFolder(tmp / "exams", "A1", {{"maxillary.stl", "upper"}, {"teeth/16.stl", "tooth"}},
                             {{"overjet", "3.1", "mm", 0, "", ""}});
    testing::writeExamFolder(tmp / "exams", "B1", {{"maxillary.stl", "secret of b"}});
  }

  ExamListResponse query(const Caller& caller, QueryExamsRequest q) {
    const Answer answer = service.answer(caller, q);
    return std::get<ExamListResponse>(answer.response);
  }
};

TEST_F(ExamServiceTest, AuthenticatesByKeyHashOnly) {
  const std::string key = archive::newApiKey();
  index.addClinic("clinic-a", ClinicRole::Clinic, archive::apiKeyHash(key), 1);
  EXPECT_EQ(service.authenticate(key), a);
  EXPECT_FALSE(service.authenticate(archive::apiKeyHash(key)));  // the stored hash is not a key
  EXPECT_FALSE(service.authenticate(""));
  EXPECT_FALSE(service.authenticate("wrong"));
  index.revokeClinic("clinic-a", 2);
  EXPECT_FALSE(service.authenticate(key));
}

TEST_F(ExamServiceTest, QueriesAreScopedPagedAndOrdered) {
  const ExamListResponse own = query(a, {});
  EXPECT_EQ(own.total, 3);
  EXPECT_EQ(own.limit, 2);  // the page size
  ASSERT_EQ(own.exams.size(), 2u);
  EXPECT_EQ(own.exams[0].code, "A3");  // newest study first
  EXPECT_EQ(own.exams[1].code, "A2");
  QueryExamsRequest next;
  next.offset = 2;
  next.limit = 50;  // beyond max-page-size: cut to 3
  const ExamListResponse page2 = query(a, next);
  EXPECT_EQ(page2.limit, 3);
  ASSERT_EQ(page2.exams.size(), 1u);
  EXPECT_EQ(page2.exams[0].code, "A1");

  QueryExamsRequest other;
  other.clinic = "clinic-b";
  const Answer denied = service.answer(a, other);
  EXPECT_EQ(std::get<ExamListResponse>(denied.response).total, 0);
  EXPECT_NE(denied.denial.find("clinic-b"), std::string::npos);
  QueryExamsRequest byCode;
  byCode.code = "B1";
  EXPECT_EQ(query(a, byCode).total, 0);

  QueryExamsRequest all;
  all.limit = 3;
  EXPECT_EQ(query(lab, all).total, 5);  // the lab also sees N1, which has no receipt
  EXPECT_EQ(query(b, all).total, 1);
}

TEST_F(ExamServiceTest, ManifestOfOwnExamListsFilesAndMeasurements) {
  const Answer answer = service.answer(a, ExamManifestRequest{"A1"});
  const auto& m = std::get<ManifestResponse>(answer.response);
  EXPECT_EQ(m.exam.code, "A1");
  ASSERT_EQ(m.files.size(), 2u);
  EXPECT_EQ(m.files[0].name, "maxillary.stl");
  ASSERT_EQ(m.measurements.size(), 1u);
  EXPECT_TRUE(answer.denial.empty());
  // Not finished yet: a manifest without files.
  const Answer unfinished = service.answer(a, ExamManifestRequest{"A2"});
  EXPECT_TRUE(std::get<ManifestResponse>(unfinished.response).files.empty());
}

TEST_F(ExamServiceTest, OtherClinicsExamIsNotFoundAndTheDenialIsReported) {
  for (const char* exam : {"B1", "N1"}) {
    const Answer answer = service.answer(a, ExamManifestRequest{exam});
    const auto& e = std::get<ErrorResponse>(answer.response);
    EXPECT_EQ(e.code, ErrorCode::NotFound);
    EXPECT_EQ(e.message, std::string("no exam ") + exam);  // the same words as for a missing exam
    EXPECT_FALSE(answer.denial.empty());
  }
  const Answer missing = service.answer(a, ExamManifestRequest{"ZZ"});
  EXPECT_EQ(std::get<ErrorResponse>(missing.response).message, "no exam ZZ");
}

TEST_F(ExamServiceTest, OnlyTheLabRegistersReceiptsAndSetsFields) {
  RegisterReceiptRequest r{"N1", archive::Receipt{"clinic-b", "PN1", "Name^PN1", "20261201", "", "fragile"}};
  const Answer refused = service.answer(a, r);
  EXPECT_EQ(std::get<ErrorResponse>(refused.response).code, ErrorCode::Forbidden);
  EXPECT_FALSE(refused.denial.empty());
  const Answer done = service.answer(lab, r);
  const auto& updated = std::get<ExamUpdatedResponse>(done.response);
  EXPECT_EQ(updated.action, ExamUpdatedResponse::ReceiptRegistered);
  EXPECT_EQ(updated.exam.clinic, "clinic-b");
  EXPECT_EQ(updated.exam.receipt->notes, "fragile");
  EXPECT_EQ(query(b, {}).total, 2);  // now clinic B sees N1

  // Before the scan: the receipt creates the exam.
  const Answer early = service.answer(lab, RegisterReceiptRequest{"NEW1", archive::Receipt{"clinic-a", "P9", "", "", "", ""}});
  EXPECT_EQ(std::get<ExamUpdatedResponse>(early.response).exam.state, archive::ExamState::Registered);

  SetFieldsRequest s{"A1", {{"colour", "blue"}}};
  EXPECT_EQ(std::get<ErrorResponse>(service.answer(b, s).response).code, ErrorCode::Forbidden);
  const Answer set = service.answer(lab, s);
  EXPECT_EQ(std::get<ExamUpdatedResponse>(set.response).exam.supplementary.at("colour"), "blue");
  const Answer removed = service.answer(lab, SetFieldsRequest{"A1", {{"colour", ""}}});
  EXPECT_TRUE(std::get<ExamUpdatedResponse>(removed.response).exam.supplementary.empty());
  EXPECT_EQ(std::get<ErrorResponse>(service.answer(lab, SetFieldsRequest{"ZZ", {{"x", "1"}}}).response).code,
            ErrorCode::NotFound);
}

TEST_F(ExamServiceTest, ArtifactsOnlyFromTheManifestOfVisibleExams) {
  const ArtifactLookup found = service.findArtifact(a, "A1", "teeth/16.stl");
  ASSERT_TRUE(found.file);
  EXPECT_EQ(found.file->path, tmp / "exams" / "A1" / "teeth/16.stl");
  EXPECT_EQ(found.file->size, 5u);
  EXPECT_TRUE(service.findArtifact(lab, "B1", "maxillary.stl").file);

  const ArtifactLookup other = service.findArtifact(a, "B1", "maxillary.stl");
  EXPECT_FALSE(other.file);
  EXPECT_FALSE(other.denial.empty());
  for (const auto& [exam, name] : std::vector<std::pair<std::string, std::string>>{
           {"A1", "manifest.xml"}, {"A1", "../B1/maxillary.stl"}, {"A1", "..%2fB1%2fmaxillary.stl"},
           {"..", "B1/maxillary.stl"}, {"A1", "missing.stl"}, {"A1", "/etc/passwd"}, {"A2", "maxillary.stl"},
           {"ZZ", "maxillary.stl"}})
    EXPECT_FALSE(service.findArtifact(a, exam, name).file) << exam << " " << name;

  // A file that no longer matches its manifest is not served.
  testing::writeFile(tmp / "exams" / "A1" / "maxillary.stl", "changed!");
  const ArtifactLookup changed = service.findArtifact(a, "A1", "maxillary.stl");
  EXPECT_FALSE(changed.file);
  EXPECT_NE(changed.denial.find("differs"), std::string::npos);
}

}  // namespace
}  // namespace divitor::protocol
