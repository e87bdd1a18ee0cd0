#include "core/protocol/exam_service.h"

#include <system_error>

#include "core/archive/api_key.h"
#include "core/batch/exam_code.h"
#include "core/dicom/series_xml.h"
#include "core/error/error.h"
#include "core/protocol/exam_manifest.h"

namespace divitor::protocol {

namespace {

Answer error(ErrorCode code, std::string message, std::string denial = {}) {
  return Answer{ErrorResponse{code, std::move(message)}, std::move(denial)};
}

Answer notFound(const std::string& exam, std::string denial = {}) {
  return error(ErrorCode::NotFound, "no exam " + exam, std::move(denial));
}

std::string describe(const Caller& caller) {
  return std::string(archive::clinicRoleName(caller.role)) + " '" + caller.clinic + "'";
}

std::optional<HeaderSummary> headerSummary(const std::string& headerPath) {
  if (headerPath.empty()) return std::nullopt;
  try {
    const dicom::GenericHeader h = dicom::readSeriesXml(headerPath);
    HeaderSummary s;
    s.manufacturer = h.equipment.manufacturer;
    s.model = h.equipment.model;
    s.stationName = h.equipment.stationName;
    if (h.geometry.valid) {
      s.columns = h.geometry.size[0];
      s.rows = h.geometry.size[1];
      s.slices = h.geometry.size[2];
      s.spacing = std::array<double, 3>{h.geometry.spacing.x, h.geometry.spacing.y, h.geometry.spacing.z};
    } else if (!h.instances.empty()) {
      s.rows = h.instances.front().pixel.rows;
      s.columns = h.instances.front().pixel.columns;
      s.slices = static_cast<int>(h.instances.size());
    }
    return s;
  } catch (const Error&) {
    return std::nullopt;  // the series is listed without its summary
  }
}

SeriesSummary seriesSummary(const archive::SeriesRecord& s) {
  SeriesSummary out;
  out.uid = s.seriesUid;
  out.modality = s.modality;
  out.description = s.description;
  out.arch = s.arch ? batch::archName(*s.arch) : "";
  out.state = archive::seriesStateName(s.state);
  out.number = s.number;
  out.instances = s.instanceCount;
  if (s.state == archive::SeriesState::Complete) out.header = headerSummary(s.headerPath);
  return out;
}

// The manifest's file on disk, when it still has the manifest's size; else nullopt and
// `differs` says so. The path is built from the manifest's validated name, never from the URL.
std::optional<ArtifactFile> onDisk(const std::filesystem::path& dir, const std::string& exam, const Artifact& artifact,
                                   std::string& differs) {
  ArtifactFile file{dir / artifact.name, static_cast<std::uint64_t>(artifact.size), artifact.sha256, artifact.name};
  std::error_code ec;
  const auto size = std::filesystem::file_size(file.path, ec);
  if (ec || size != file.size) {
    differs = "exam " + exam + " file " + artifact.name + " differs from its manifest";
    return std::nullopt;
  }
  return file;
}

}  // namespace

ExamService::ExamService(archive::ArchiveIndex& index, ServiceOptions options,
                         std::function<archive::Timestamp()> clock)
    : index_(index), options_(std::move(options)), clock_(std::move(clock)) {}

std::optional<Caller> ExamService::authenticate(std::string_view key) {
  if (key.empty()) return std::nullopt;
  const auto record = index_.findClinicByKeyHash(archive::apiKeyHash(key));
  if (!record || record->revoked) return std::nullopt;
  return callerOf(*record);
}

Answer ExamService::answer(const Caller& caller, const Request& request) {
  try {
    return std::visit(
        [&](const auto& r) -> Answer {
          using T = std::decay_t<decltype(r)>;
          if constexpr (std::is_same_v<T, QueryExamsRequest>) return queryExams(caller, r);
          if constexpr (std::is_same_v<T, ExamManifestRequest>) return examManifest(caller, r);
          if constexpr (std::is_same_v<T, RegisterReceiptRequest>) return registerReceipt(caller, r);
          if constexpr (std::is_same_v<T, SetFieldsRequest>) return setFields(caller, r);
        },
        request);
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::BadInput) return error(ErrorCode::BadRequest, e.what());
    return error(ErrorCode::Internal, "the archive could not answer", std::string("internal error: ") + e.what());
  }
}

Answer ExamService::queryExams(const Caller& caller, const QueryExamsRequest& r) {
  archive::ExamQuery query;
  query.code = r.code;
  query.patientId = r.patientId;
  query.patientName = r.patientName;
  query.dateFrom = r.dateFrom;
  query.dateTo = r.dateTo;
  query.state = r.state;
  query.clinic = r.clinic;
  query.offset = r.offset;
  query.limit = std::min(r.limit.value_or(options_.pageSize), options_.maxPageSize);
  ExamListResponse list;
  list.offset = query.offset;
  list.limit = query.limit;
  const auto scoped = scopeQuery(caller, query);
  if (!scoped) return Answer{list, describe(caller) + " queried the exams of clinic '" + *r.clinic + "'"};
  archive::ExamPage page = index_.queryExams(*scoped);
  list.exams = std::move(page.exams);
  list.total = page.total;
  return Answer{std::move(list), {}};
}

Answer ExamService::examManifest(const Caller& caller, const ExamManifestRequest& r) {
  const auto exam = index_.findExam(r.exam);
  if (!exam) return notFound(r.exam);
  if (!maySeeExam(caller, *exam)) return notFound(r.exam, describe(caller) + " asked for the manifest of exam " + r.exam);
  ManifestResponse manifest;
  manifest.exam = *exam;
  for (const archive::SeriesRecord& s : index_.listExamSeries(r.exam)) manifest.series.push_back(seriesSummary(s));
  const std::filesystem::path dir = options_.examsDir / exam->code;
  std::error_code ec;
  if (std::filesystem::exists(dir / kExamManifestFile, ec)) {
    ExamManifest files = readExamManifest(dir);
    manifest.measurements = std::move(files.measurements);
    manifest.files = std::move(files.files);
    manifest.missing = std::move(files.missing);
  }
  return Answer{std::move(manifest), {}};
}

Answer ExamService::registerReceipt(const Caller& caller, const RegisterReceiptRequest& r) {
  if (!mayChangeExams(caller))
    return error(ErrorCode::Forbidden, "registering a receipt needs a lab key",
                 describe(caller) + " tried to register a receipt for exam " + r.exam);
  archive::ExamRecord exam = index_.registerReceipt(r.exam, r.receipt, clock_());
  return Answer{ExamUpdatedResponse{ExamUpdatedResponse::ReceiptRegistered, std::move(exam)}, {}};
}

Answer ExamService::setFields(const Caller& caller, const SetFieldsRequest& r) {
  if (!mayChangeExams(caller))
    return error(ErrorCode::Forbidden, "setting fields needs a lab key",
                 describe(caller) + " tried to set fields of exam " + r.exam);
  if (!index_.findExam(r.exam)) return notFound(r.exam);
  index_.setExamFields(r.exam, r.fields, clock_());
  const auto exam = index_.findExam(r.exam);
  if (!exam) return notFound(r.exam);
  return Answer{ExamUpdatedResponse{ExamUpdatedResponse::FieldsSet, *exam}, {}};
}

ArtifactLookup ExamService::findArtifact(const Caller& caller, std::string_view examCode, std::string_view name) {
  // Both come from the URL: checked against their alphabets before anything else.
  if (!batch::isValidExamCode(examCode) || !isValidArtifactName(name) || name == kExamManifestFile)
    return {std::nullopt, describe(caller) + " asked for an invalid artifact path"};
  try {
    const auto exam = index_.findExam(std::string(examCode));
    if (!exam) return {};
    if (!maySeeExam(caller, *exam))
      return {std::nullopt, describe(caller) + " asked for file " + std::string(name) + " of exam " + exam->code};
    const std::filesystem::path dir = options_.examsDir / exam->code;
    std::error_code ec;
    if (!std::filesystem::exists(dir / kExamManifestFile, ec)) return {};
    const ExamManifest manifest = readExamManifest(dir);
    const Artifact* artifact = protocol::findArtifact(manifest, name);
    if (!artifact) return {};
    std::string differs;
    auto file = onDisk(dir, exam->code, *artifact, differs);
    return {std::move(file), std::move(differs)};
  } catch (const Error& e) {
    return {std::nullopt, std::string("internal error: ") + e.what()};
  }
}

ExamFilesLookup ExamService::findExamFiles(const Caller& caller, std::string_view examCode) {
  if (!batch::isValidExamCode(examCode)) return {std::nullopt, {}, describe(caller) + " asked for an invalid exam code"};
  try {
    const auto exam = index_.findExam(std::string(examCode));
    if (!exam) return {};
    if (!maySeeExam(caller, *exam))
      return {std::nullopt, {}, describe(caller) + " asked for the files of exam " + exam->code};
    const std::filesystem::path dir = options_.examsDir / exam->code;
    std::error_code ec;
    if (!std::filesystem::exists(dir / kExamManifestFile, ec)) return {};
    std::vector<ArtifactFile> files;
    for (const Artifact& artifact : readExamManifest(dir).files) {
      std::string differs;
      auto file = onDisk(dir, exam->code, artifact, differs);
      if (!file) return {std::nullopt, {}, std::move(differs)};
      files.push_back(std::move(*file));
    }
    return {std::move(files), exam->code, {}};
  } catch (const Error& e) {
    return {std::nullopt, {}, std::string("internal error: ") + e.what()};
  }
}

}  // namespace divitor::protocol
