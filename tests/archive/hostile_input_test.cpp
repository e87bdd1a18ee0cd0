#include <gtest/gtest.h>

#include "core/error/error.h"
#include "tests/archive/archive_fixture.h"

namespace divitor::archive {
namespace {

// Strings that would break string-built SQL; stored and retrieved verbatim.
const std::vector<std::string> kHostile = {
    "'; DROP TABLE instances; --",
    "\" OR 1=1 --",
    "Robert'); DELETE FROM exams WHERE ('1'='1",
    "x' UNION SELECT key_hash FROM clinics --",
    "%_\\'\"`;",
    "\xc3\xa9l\xc3\xa8ve \xe6\x97\xa5\xe6\x9c\xac",  // UTF-8
    std::string("nul\0inside", 10),
    std::string(100000, 'A'),
};

TEST_P(IndexTest, InjectionStringsAreStoredVerbatim) {
  int n = 0;
  for (const std::string& s : kHostile) {
    ++n;
    auto a = makeArrival("1.2", "1.2.3", "1.2.3." + std::to_string(n), n);
    a.patientId = s;
    a.patientName = s;
    a.seriesDescription = s;
    a.path = s;
    a.callingAe = s;
    a.studyUid = "1.2." + std::to_string(n);
    a.seriesUid = "1.2.3." + std::to_string(n) + ".9";
    if (GetParam() == Backend::Postgresql && s.find('\0') != std::string::npos) {
      // PostgreSQL text has no NUL byte: refused, never stored cut short.
      EXPECT_THROW(index->recordArrival(a, DuplicateAction::Keep), Error);
      EXPECT_FALSE(index->findInstance(a.sopInstanceUid));
      continue;
    }
    const auto r = index->recordArrival(a, DuplicateAction::Keep);
    EXPECT_EQ(r.instance.path, s);
    EXPECT_EQ(r.instance.callingAe, s);
    EXPECT_EQ(r.series.description, s);
    EXPECT_EQ(r.series.patientId, s);
    EXPECT_EQ(index->findPatient(s)->name, s);
  }
  reopen();
  n = 0;
  std::size_t stored = 0;
  for (const std::string& s : kHostile) {
    const auto found = index->findInstance("1.2.3." + std::to_string(++n));
    if (!found) continue;
    ++stored;
    EXPECT_EQ(found->path, s);
  }
  EXPECT_EQ(stored, GetParam() == Backend::Postgresql ? kHostile.size() - 1 : kHostile.size());
  EXPECT_EQ(index->listInstances(0, 100).size(), stored);  // nothing dropped or deleted
}

TEST_P(IndexTest, InjectionStringsInQueriesMatchOnlyThemselves) {
  index->upsertExamForStudy({"E1", "E1", "P1", "Doe", "20260101", "1.1"}, 0);
  index->upsertExamForStudy({"E2", "E2", "P2", "x' OR '1'='1", "20260101", "1.2"}, 0);
  index->registerReceipt("E1", {"North", "", "", "", "", ""}, 0);
  for (const std::string& s : kHostile) {
    ExamQuery q;
    if (GetParam() == Backend::Postgresql && s.find('\0') != std::string::npos) {
      q.clinic = s;  // refused as bad input (a 400 at the endpoint), as when storing it
      try {
        index->queryExams(q);
        ADD_FAILURE() << "a NUL byte in a PostgreSQL query value was accepted";
      } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
      }
      continue;
    }
    q.clinic = s;
    EXPECT_EQ(index->queryExams(q).total, 0) << s.substr(0, 40);
    q = {};
    q.code = s;
    EXPECT_EQ(index->queryExams(q).total, 0);
    q = {};
    q.patientId = s;
    EXPECT_EQ(index->queryExams(q).total, 0);
    EXPECT_FALSE(index->findClinicByKeyHash(s));
  }
  ExamQuery q;
  q.patientName = "' OR '1'='1";
  const auto page = index->queryExams(q);
  ASSERT_EQ(page.total, 1);
  EXPECT_EQ(page.exams[0].code, "E2");
}

TEST_P(IndexTest, HostileFieldsAndReceipts) {
  index->upsertExamForStudy({"E1", "E1", "P1", "", "20260101", "1.1"}, 0);
  std::map<std::string, std::string> fields;
  for (std::size_t i = 0; i + 1 < kHostile.size(); ++i) {
    if (GetParam() == Backend::Postgresql && kHostile[i].find('\0') != std::string::npos) {
      EXPECT_THROW(index->setExamFields("E1", {{"nul", kHostile[i]}}, 1), Error);  // see above
      continue;
    }
    fields["f" + std::to_string(i)] = kHostile[i];
  }
  index->setExamFields("E1", fields, 1);
  EXPECT_EQ(index->findExam("E1")->supplementary, fields);
  const Receipt r{"Clinic'; --", kHostile[0], kHostile[1], "", "", kHostile[7]};
  EXPECT_EQ(*index->registerReceipt("E1", r, 2).receipt, r);
  // Control characters in a field name are refused (they end up in XML and logs).
  EXPECT_THROW(index->setExamFields("E1", {{"a\nb", "x"}}, 3), Error);
}

TEST_P(IndexTest, HostileExamCodesNeverBecomeRows) {
  for (const char* code : {"../../etc/passwd", "a/b", "", ".hidden", "-rf", "E1;DROP", "x y", "\xc3\xa9"}) {
    EXPECT_THROW(index->upsertExamForStudy({code, "", "P", "", "20260101", "1.1"}, 0), Error) << code;
    EXPECT_THROW(index->registerReceipt(code, {}, 0), Error) << code;
  }
  EXPECT_EQ(index->queryExams({}).total, 0);
}

TEST_P(IndexTest, LongErrorTextsAreClipped) {
  index->upsertExamForStudy({"E1", "E1", "P1", "", "20260101", "1.1"}, 0);
  const RowId id = index->addRenderJob("E1", "b", 0);
  ASSERT_TRUE(index->claimRenderJob("w", 0, std::chrono::milliseconds(10)));
  index->failRenderJob(id, "w", std::string(1 << 20, 'e'), 1, {0, std::chrono::milliseconds(0)});
  EXPECT_EQ(index->findRenderJob(id)->lastError.size(), 4000u);
}

// (IndexTest is instantiated on both backends in index_test.cpp.)

}  // namespace
}  // namespace divitor::archive
