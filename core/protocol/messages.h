#pragma once
// The messages of the exam archive query protocol (version 1) as plain data. On the wire
// each is one XML document (config/protocol.xsd, README "Exam archive query protocol"):
// a <divitor-request version="1"> holds exactly one request element, a
// <divitor-response version="1"> exactly one response element.
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/archive/records.h"

namespace divitor::protocol {

inline constexpr const char* kProtocolVersion = "1";

// <query-exams>: filters are ANDed; absent means any. The answer is ordered by study
// date descending, then exam code ascending (stable across pages).
struct QueryExamsRequest {
  std::optional<std::string> code, patientId, patientName;  // patientName: case-insensitive substring
  std::optional<std::string> dateFrom, dateTo;              // YYYYMMDD, inclusive
  std::optional<archive::ExamState> state;
  std::optional<std::string> clinic;  // lab only; a clinic key only ever sees its own
  int offset = 0;                     // >= 0
  std::optional<int> limit;           // absent: the server's page size
  friend bool operator==(const QueryExamsRequest&, const QueryExamsRequest&) = default;
};

// <exam-manifest exam="CODE"/>: series, header summary, measurements and artifacts.
struct ExamManifestRequest {
  std::string exam;
  friend bool operator==(const ExamManifestRequest&, const ExamManifestRequest&) = default;
};

// <register-receipt> (lab): the plaster's receipt; creates the exam when not yet scanned.
struct RegisterReceiptRequest {
  std::string exam;
  archive::Receipt receipt;  // receipt.clinic required
  friend bool operator==(const RegisterReceiptRequest&, const RegisterReceiptRequest&) = default;
};

// <set-fields> (lab): sets supplementary fields; an empty value removes the field.
struct SetFieldsRequest {
  std::string exam;
  std::map<std::string, std::string> fields;  // at least one
  friend bool operator==(const SetFieldsRequest&, const SetFieldsRequest&) = default;
};

using Request = std::variant<QueryExamsRequest, ExamManifestRequest, RegisterReceiptRequest, SetFieldsRequest>;

// --- responses ---

struct ExamListResponse {
  std::vector<archive::ExamRecord> exams;
  std::int64_t total = 0;  // matches without paging
  int offset = 0, limit = 0;
  friend bool operator==(const ExamListResponse&, const ExamListResponse&) = default;
};

// What a client needs of a series' generic header (series.xml) to pick files.
struct HeaderSummary {
  std::string manufacturer, model, stationName;
  int rows = 0, columns = 0, slices = 0;
  std::optional<std::array<double, 3>> spacing;  // mm, column/row/slice step
  friend bool operator==(const HeaderSummary&, const HeaderSummary&) = default;
};

struct SeriesSummary {
  std::string uid, modality, description, arch, state;  // arch: maxillary | mandible | both | ""
  std::optional<int> number;
  std::int64_t instances = 0;
  std::optional<HeaderSummary> header;  // absent until the series is complete
  friend bool operator==(const SeriesSummary&, const SeriesSummary&) = default;
};

// One value of the exam's measurements.xml (README "Measurements"): either a value as the
// render daemon wrote it, or absent with the reason (value empty, absent non-empty).
struct Measurement {
  std::string name, value, unit;
  int tooth = 0;       // FDI number of a per-tooth value; 0 for arch and exam values
  std::string arch;    // maxillary | mandible | both (Bolton); "" in manifests written before it was recorded
  std::string absent;  // why there is no value
  friend bool operator==(const Measurement&, const Measurement&) = default;
};

// An output the batch asked for that a partial exam lacks: the stage that failed (or was
// skipped because a stage it needs failed) and why.
struct MissingOutput {
  std::string output;  // a batch output name: arch-stl, occluded-model, measurements, ...
  std::string arch;    // maxillary | mandible; "" for an exam-wide output
  std::string stage;   // the stage that failed, e.g. "maxillary/marks"
  std::string reason;
  friend bool operator==(const MissingOutput&, const MissingOutput&) = default;
};

struct Artifact {
  std::string name;  // isValidArtifactName; served at /v1/exams/{exam}/files/{name}
  std::int64_t size = 0;
  std::string sha256;  // 64 lower-case hex
  friend bool operator==(const Artifact&, const Artifact&) = default;
};

struct ManifestResponse {
  archive::ExamRecord exam;
  std::vector<SeriesSummary> series;
  std::vector<Measurement> measurements;
  std::vector<Artifact> files;  // empty until the exam is finished and published
  std::vector<MissingOutput> missing;  // a partial exam's missing outputs
  friend bool operator==(const ManifestResponse&, const ManifestResponse&) = default;
};

// The exam as stored after <register-receipt> or <set-fields>.
struct ExamUpdatedResponse {
  enum Action { ReceiptRegistered, FieldsSet } action = ReceiptRegistered;
  archive::ExamRecord exam;
  friend bool operator==(const ExamUpdatedResponse&, const ExamUpdatedResponse&) = default;
};

enum class ErrorCode {
  BadRequest,          // 400: malformed XML, unknown element/attribute, bad value
  UnsupportedVersion,  // 400: a version this server does not speak
  Unauthorized,        // 401: no key, or a wrong or revoked one
  Forbidden,           // 403: a lab call with a clinic key
  NotFound,            // 404: no such exam or file, or one this key may not see
  TooLarge,            // 413: body beyond the limit
  RangeNotSatisfiable, // 416
  HeadersTooLarge,     // 431: too many or too large header lines
  Timeout,             // 408: the request did not arrive in time
  Internal,            // 500
};
const char* errorCodeName(ErrorCode code);  // bad-request | unsupported-version | unauthorized | ...
std::optional<ErrorCode> errorCodeFromName(const std::string& name);
int httpStatus(ErrorCode code);

struct ErrorResponse {
  ErrorCode code = ErrorCode::BadRequest;
  std::string message;
  friend bool operator==(const ErrorResponse&, const ErrorResponse&) = default;
};

using Response = std::variant<ExamListResponse, ManifestResponse, ExamUpdatedResponse, ErrorResponse>;

}  // namespace divitor::protocol
