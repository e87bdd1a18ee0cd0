#include "cli/exam_record_print.h"

#include <cstdio>

namespace divitor::cli {

namespace {
const char* orDash(const std::string& s) { return s.empty() ? "-" : s.c_str(); }
}  // namespace

void printExamRecord(const archive::ExamRecord& e) {
  std::printf("exam %s  state %s  clinic %s\n", e.code.c_str(), archive::examStateName(e.state),
              e.clinic ? e.clinic->c_str() : "-");
  if (e.receipt) {
    const archive::Receipt& r = *e.receipt;
    std::printf("receipt clinic %s  patient-id %s  patient-name %s  received %s  due %s\n", orDash(r.clinic),
                orDash(r.patientId), orDash(r.patientName), orDash(r.receivedDate), orDash(r.dueDate));
    if (!r.notes.empty()) std::printf("notes %s\n", r.notes.c_str());
  } else {
    std::printf("receipt none\n");
  }
  for (const auto& [name, value] : e.supplementary) std::printf("field %s = %s\n", name.c_str(), value.c_str());
}

}  // namespace divitor::cli
