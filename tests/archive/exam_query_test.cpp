#include <gtest/gtest.h>

#include "core/error/error.h"
#include "tests/archive/archive_fixture.h"

namespace divitor::archive {
namespace {

class QueryTest : public IndexTest {
 protected:
  void SetUp() override {
    // code, patient, name, date, clinic
    add("E1", "P1", "Doe^Jane", "20260103", "North");
    add("E2", "P2", "Roe^Ann", "20260101", "South");
    add("E3", "P1", "Doe^Jane", "20260103", "");
    add("E4", "P3", "O'Neil^Sam", "20260105", "North");
    add("E5", "P4", "100%_Pure", "20260102", "North");
  }
  void add(const std::string& code, const std::string& patient, const std::string& name, const std::string& date,
           const std::string& clinic) {
    index->upsertExamForStudy({code, code, patient, name, date, "1." + code.substr(1)}, 0);
    if (!clinic.empty()) index->registerReceipt(code, {clinic, "", "", "", "", ""}, 1);
  }
  std::vector<std::string> codes(const ExamQuery& q) {
    std::vector<std::string> out;
    for (const auto& e : index->queryExams(q).exams) out.push_back(e.code);
    return out;
  }
  using V = std::vector<std::string>;
};

TEST_P(QueryTest, StableOrderNewestFirstThenCode) {
  EXPECT_EQ(codes({}), (V{"E4", "E1", "E3", "E5", "E2"}));
  EXPECT_EQ(index->queryExams({}).total, 5);
}

TEST_P(QueryTest, Filters) {
  ExamQuery q;
  q.code = "E2";
  EXPECT_EQ(codes(q), V{"E2"});
  q = {};
  q.patientId = "P1";
  EXPECT_EQ(codes(q), (V{"E1", "E3"}));
  q = {};
  q.patientName = "doe";
  EXPECT_EQ(codes(q), (V{"E1", "E3"}));  // case-insensitive substring
  q = {};
  q.dateFrom = "20260102";
  q.dateTo = "20260103";
  EXPECT_EQ(codes(q), (V{"E1", "E3", "E5"}));
  q = {};
  q.clinic = "North";
  EXPECT_EQ(codes(q), (V{"E4", "E1", "E5"}));
  q.state = ExamState::Receiving;
  EXPECT_EQ(codes(q), (V{"E4", "E1", "E5"}));
  q.state = ExamState::Finished;
  EXPECT_TRUE(codes(q).empty());
  index->setExamState("E4", ExamState::Finished, 10);
  EXPECT_EQ(codes(q), V{"E4"});
  q = {};
  q.clinic = "North";
  q.patientId = "P1";
  q.dateFrom = "20260101";
  EXPECT_EQ(codes(q), V{"E1"});
}

TEST_P(QueryTest, LikeWildcardsInANameAreLiteral) {
  ExamQuery q;
  q.patientName = "%";
  EXPECT_EQ(codes(q), V{"E5"});
  q.patientName = "_";
  EXPECT_EQ(codes(q), V{"E5"});
  q.patientName = "'";
  EXPECT_EQ(codes(q), V{"E4"});
}

TEST_P(QueryTest, Paging) {
  ExamQuery q;
  q.limit = 2;
  const auto first = index->queryExams(q);
  EXPECT_EQ(first.total, 5);
  q.offset = 2;
  const auto second = index->queryExams(q);
  q.offset = 4;
  const auto third = index->queryExams(q);
  q.offset = 10;
  EXPECT_TRUE(index->queryExams(q).exams.empty());
  V all;
  for (const auto* page : {&first, &second, &third})
    for (const auto& e : page->exams) all.push_back(e.code);
  EXPECT_EQ(all, codes({}));  // pages tile the ordered list
  q.offset = -1;
  EXPECT_THROW(index->queryExams(q), Error);
  q.offset = 0;
  q.limit = 0;
  EXPECT_THROW(index->queryExams(q), Error);
}

TEST_P(QueryTest, ResultsCarryReceiptAndFields) {
  index->setExamFields("E1", {{"box", "12"}}, 5);
  ExamQuery q;
  q.code = "E1";
  const auto page = index->queryExams(q);
  ASSERT_EQ(page.exams.size(), 1u);
  EXPECT_EQ(page.exams[0].clinic, "North");
  ASSERT_TRUE(page.exams[0].receipt);
  EXPECT_EQ(page.exams[0].receipt->clinic, "North");
  EXPECT_EQ(page.exams[0].supplementary.at("box"), "12");
  EXPECT_EQ(page.exams[0], *index->findExam("E1"));
}

DIVITOR_ON_BOTH_BACKENDS(QueryTest);

}  // namespace
}  // namespace divitor::archive
