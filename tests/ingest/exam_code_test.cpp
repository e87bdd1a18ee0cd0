#include "core/ingest/exam_code.h"

#include <gtest/gtest.h>

#include "core/batch/exam_code.h"

namespace divitor::ingest {

TEST(ExamCode, AccessionNumberIsTheCode) { EXPECT_EQ(examCodeFor("A1234", "P1", "20260101", "1.2"), "A1234"); }

TEST(ExamCode, UnsafeAccessionIsHashedDeterministically) {
  const std::string code = examCodeFor("../A 12/34", "P1", "20260101", "1.2");
  EXPECT_TRUE(batch::isValidExamCode(code)) << code;
  EXPECT_EQ(code.size(), 17u);
  EXPECT_EQ(code, examCodeFor("../A 12/34", "P2", "20250101", "1.3"));  // only the accession counts
}

TEST(ExamCode, WithoutAccessionFromPatientAndDate) {
  const std::string a = examCodeFor("", "P1", "20260101", "1.2");
  EXPECT_TRUE(batch::isValidExamCode(a)) << a;
  EXPECT_EQ(a.rfind("P20260101-", 0), 0u) << a;
  EXPECT_EQ(a, examCodeFor("", "P1", "20260101", "1.9"));  // two studies of one plaster: one exam
  EXPECT_NE(a, examCodeFor("", "P2", "20260101", "1.2"));
  EXPECT_NE(a, examCodeFor("", "P1", "20260102", "1.2"));
}

TEST(ExamCode, AnonymousStudiesNeverMerge) {
  EXPECT_NE(examCodeFor("", "", "20260101", "1.2"), examCodeFor("", "", "20260101", "1.3"));
  const std::string noDate = examCodeFor("", "P1", "bad/date", "1.2");
  EXPECT_TRUE(batch::isValidExamCode(noDate)) << noDate;
  EXPECT_EQ(noDate.rfind("P00000000-", 0), 0u);
}

}  // namespace divitor::ingest
