#pragma once
// Who may see what: a clinic key sees only exams whose receipt names its
// clinic; a lab key sees every exam and alone may register receipts and set fields; an
// exam without a receipt belongs to no clinic, so only the lab sees it. Pure functions:
// the endpoint calls them, tests call them without sockets.
#include <optional>
#include <string>
#include <string_view>

#include "core/archive/records.h"

namespace divitor::protocol {

// The authenticated caller: the clinic record its key belongs to.
struct Caller {
  std::string clinic;
  archive::ClinicRole role = archive::ClinicRole::Clinic;
  friend bool operator==(const Caller&, const Caller&) = default;
};

inline Caller callerOf(const archive::ClinicRecord& record) { return Caller{record.name, record.role}; }

bool maySeeExam(const Caller& caller, const archive::ExamRecord& exam);
bool mayChangeExams(const Caller& caller);  // register receipts, set fields: lab only

// The query a caller may run: a clinic's is restricted to its own clinic; nullopt when it
// asked for another clinic (the answer is then empty, as if none existed).
std::optional<archive::ExamQuery> scopeQuery(const Caller& caller, archive::ExamQuery query);

// The key from an "Authorization: Bearer KEY" header value; nullopt for another scheme,
// an empty key, or one with characters outside [A-Za-z0-9._~+/=-] or longer than 256.
std::optional<std::string> bearerKey(std::string_view authorization);

}  // namespace divitor::protocol
