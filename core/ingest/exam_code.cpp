#include "core/ingest/exam_code.h"

#include "core/archive/sha256.h"
#include "core/batch/exam_code.h"

namespace divitor::ingest {

namespace {

bool isDate(const std::string& s) {
  if (s.size() != 8) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

}  // namespace

std::string examCodeFor(const std::string& accessionNumber, const std::string& patientId,
                        const std::string& studyDate, const std::string& studyUid) {
  if (!accessionNumber.empty()) {
    if (batch::isValidExamCode(accessionNumber)) return accessionNumber;
    return "A" + archive::sha256Hex(accessionNumber).substr(0, 16);
  }
  const std::string date = isDate(studyDate) ? studyDate : "00000000";
  const std::string key = patientId + "\n" + studyDate + (patientId.empty() ? "\n" + studyUid : "");
  return "P" + date + "-" + archive::sha256Hex(key).substr(0, 12);
}

archive::ExamMatch examMatchFor(const archive::SeriesRecord& series, const archive::StudyRecord& study,
                                const archive::PatientRecord& patient) {
  archive::ExamMatch m;
  m.accessionNumber = study.accessionNumber;
  m.patientId = patient.patientId;
  m.patientName = patient.name;
  m.studyDate = study.date;
  m.studyUid = series.studyUid;
  m.code = examCodeFor(study.accessionNumber, patient.patientId, study.date, series.studyUid);
  return m;
}

}  // namespace divitor::ingest
