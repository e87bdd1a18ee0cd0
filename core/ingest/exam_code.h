#pragma once
// Which exam an arriving study belongs to, and the exam's code: the accession number when
// the scanner sent one (and it is a safe code), else a deterministic code from patient ID
// and study date, so that every series of one plaster lands in one exam, across restarts.
#include <string>

#include "core/archive/records.h"

namespace divitor::ingest {

// accession (valid exam code) → itself; accession (unsafe characters) → "A" + 16 hex of its
// SHA-256; no accession → "P" + study date (or "00000000") + "-" + 12 hex of SHA-256 of
// patient ID + study date (+ study UID when the patient ID is empty, so anonymous studies
// never merge). Always isValidExamCode.
std::string examCodeFor(const std::string& accessionNumber, const std::string& patientId,
                        const std::string& studyDate, const std::string& studyUid);

archive::ExamMatch examMatchFor(const archive::SeriesRecord& series, const archive::StudyRecord& study,
                                const archive::PatientRecord& patient);

}  // namespace divitor::ingest
