#pragma once
// Exam codes become path parts (archive/exams/<code>/, spool/pending/<code>.render.xml)
// and URL parts, so only a safe alphabet is accepted: nothing can traverse or escape.
#include <string_view>

namespace divitor::batch {

// 1..64 characters of [A-Za-z0-9._-], not starting with '.' or '-'.
bool isValidExamCode(std::string_view code);

}  // namespace divitor::batch
