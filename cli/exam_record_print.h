#pragma once
// How the lab commands (receipt add/show, fields set) print an exam as the server stored
// it: code, state, clinic, the receipt, the supplementary fields, one item per line.
#include "core/archive/records.h"

namespace divitor::cli {

void printExamRecord(const archive::ExamRecord& exam);

}  // namespace divitor::cli
