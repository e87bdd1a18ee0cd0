#include "core/ingest/series_tracker.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <fstream>
#include <iterator>
#include <ctime>

#include "core/archive/sha256.h"
#include "core/batch/render_batch.h"
#include "core/dicom/series.h"
#include "core/dicom/series_xml.h"
#include "core/error/error.h"
#include "core/ingest/exam_code.h"

namespace divitor::ingest {

namespace fs = std::filesystem;

namespace {

std::string isoTime(archive::Timestamp t) {
  const std::time_t seconds = static_cast<std::time_t>(t / 1000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// Rules first; a series the rules call "both", or that no rule names, is split at its air gap.
void assignArch(const archive::SeriesRecord& series, const Volume& volume, const SeriesTrackerOptions& options,
                SeriesCompletion& out) {
  out.arch = config::classifyArch(options.archRules,
                                  {series.description, series.protocolName, series.bodyPartExamined});
  if (out.arch && *out.arch != batch::Arch::Both) return;
  const std::optional<AirGap> gap = findAirGap(volume, options.airGap);
  if (gap) {
    out.arch = batch::Arch::Both;
    out.splitSlice = gap->splitSlice;
    out.warnings.push_back("air-gap-split: slice " + std::to_string(gap->splitSlice) + " (slices " +
                           std::to_string(gap->firstEmpty) + "-" + std::to_string(gap->lastEmpty) + " hold no plaster; " +
                           (gap->lowSideIsMandible ? "mandible below, maxillary above" : "maxillary below, mandible above") +
                           ")");
  } else if (out.arch) {
    out.warnings.push_back("no-air-gap: the series is named as holding both jaws but no empty slab separates two casts");
    out.arch.reset();
  }
}

batch::BatchSeries batchSeriesOf(const archive::SeriesRecord& s) {
  batch::BatchSeries b;
  b.role = *s.arch;
  b.seriesUid = s.seriesUid;
  b.studyUid = s.studyUid;
  b.directory = s.directory;
  b.header = s.headerPath;
  if (s.instanceCount > 0) b.instances = static_cast<int>(s.instanceCount);
  return b;
}

// An exclusive lock of one exam between the nodes that share the archive folder (flock:
// on NFS the kernel maps it to a byte-range lock the server holds), released at scope end.
class ExamFileLock {
 public:
  ExamFileLock(const fs::path& dir, const std::string& examCode) {
    fs::create_directories(dir);
    const fs::path file = dir / (examCode + ".lock");
    fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throwIo(file.string(), "cannot open the exam's lock file");
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno == EINTR) continue;
      const int saved = errno;
      ::close(fd_);
      errno = saved;
      throwIo(file.string(), "cannot lock the exam");
    }
  }
  ~ExamFileLock() { ::close(fd_); }  // closing releases the lock
  ExamFileLock(const ExamFileLock&) = delete;
  ExamFileLock& operator=(const ExamFileLock&) = delete;

 private:
  int fd_ = -1;
};

// The file's bytes, or "" when it does not exist.
std::string readIfExists(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return "";
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

SeriesTracker::SeriesTracker(archive::ArchiveIndex& index, SeriesTrackerOptions options)
    : index_(index), options_(std::move(options)) {}

std::vector<SeriesCompletion> SeriesTracker::poll(archive::Timestamp now) {
  std::vector<SeriesCompletion> done;
  for (const archive::SeriesRecord& series : index_.listStableSeries(now - options_.stable.count())) {
    // Another node completes it (or completed it since the list was read).
    if (!index_.claimSeries(series.seriesUid, options_.owner, now, options_.claimLease)) continue;
    done.push_back(complete(series, now));
  }
  return done;
}

SeriesCompletion SeriesTracker::complete(const archive::SeriesRecord& series, archive::Timestamp now) {
  SeriesCompletion out;
  out.seriesUid = series.seriesUid;
  try {
    std::vector<fs::path> files;
    std::string callingAe;
    bool trustedSenders = true;  // every instance came from a trusted re-sender
    for (const archive::InstanceRecord& row : index_.listSeriesInstances(series.seriesUid)) {
      files.push_back(options_.archive.root / row.path);
      if (callingAe.empty()) callingAe = row.callingAe;
      const auto& trusted = options_.trustedResenders;
      trustedSenders = trustedSenders && std::find(trusted.begin(), trusted.end(), row.callingAe) != trusted.end();
    }
    out.instances = files.size();
    dicom::AssembleOptions assemble;
    assemble.seriesInstanceUid = series.seriesUid;
    dicom::AssembledSeries assembled = dicom::assembleSeries(files, assemble);
    for (const dicom::SeriesIssue& issue : assembled.issues) out.warnings.push_back(issue.code + ": " + issue.message);
    if (!assembled.ok()) throwBadInput(series.directory, assembled.errorSummary());
    const Volume volume = dicom::loadVolume(assembled, options_.loadThreads);
    assignArch(series, volume, options_, out);

    const std::optional<archive::StudyRecord> study = index_.findStudy(series.studyUid);
    const std::optional<archive::PatientRecord> patient = index_.findPatient(series.patientId);
    if (!study) throwBadInput(series.directory, "study " + series.studyUid + " is not in the index");
    const archive::ExamRecord exam =
        index_.upsertExamForStudy(examMatchFor(series, *study, patient.value_or(archive::PatientRecord{})), now);
    out.examCode = exam.code;
    // Who may change an exam: a series of the exam's study, or a trusted re-sender's. A
    // matching accession number and description are not enough (anyone can send those).
    if (!exam.studyUid.empty() && exam.studyUid != series.studyUid && !trustedSenders) {
      throwBadInput(series.directory, "exam-conflict: exam " + exam.code + " is study " + exam.studyUid +
                                          ", this series is study " + series.studyUid + " from calling AE '" + callingAe +
                                          "' (not a trusted-resender): stored, not added to the exam");
    }

    dicom::GenericHeader& header = assembled.header;
    header.management.examCode = exam.code;
    header.management.clinic = exam.clinic.value_or("");
    header.management.receivedTime = isoTime(series.lastArrival);
    header.management.callingAe = callingAe;
    header.management.arch = out.arch ? batch::archName(*out.arch) : "";
    for (const std::string& w : out.warnings) {
      if (w.rfind("air-gap-split", 0) == 0 || w.rfind("no-air-gap", 0) == 0) header.warnings.push_back(w);
    }
    const fs::path headerRelative = fs::path(series.directory) / "series.xml";
    dicom::writeSeriesXml(header, options_.archive.root / headerRelative);

    index_.setSeriesArch(series.seriesUid, out.arch);
    index_.attachSeriesToExam(series.seriesUid, exam.code);
    if (!index_.completeSeriesIfUnchanged(series.seriesUid, headerRelative.string(),
                                          static_cast<std::int64_t>(files.size()), series.lastArrival)) {
      out.again = true;  // its next completion rewrites series.xml and the batch with them
      return out;
    }
    out.batchFile = writeBatchIfReady(exam.code, now);
    out.ok = true;
  } catch (const std::exception& e) {
    out.ok = false;
    out.error = e.what();
    try {
      index_.markSeriesFailed(series.seriesUid, out.error);
    } catch (const std::exception& inner) {
      out.error += std::string("; and marking it failed: ") + inner.what();
    }
  }
  return out;
}

// The batch format has no split-slice attribute yet: a both-jaws series' split is recorded
// in its series.xml warnings ("air-gap-split: slice N ...").
std::optional<fs::path> SeriesTracker::writeBatchIfReady(const std::string& examCode, archive::Timestamp now) {
  // One node at a time per exam, whichever nodes share the archive: a second node that
  // completes the exam's other series at once then finds the batch written and the job
  // queued (same render key) and changes nothing, so renderd's intake, which re-takes a
  // batch file changed after its job, never sees it rewritten.
  const ExamFileLock lock(options_.archive.root / "spool" / "locks", examCode);
  const archive::SeriesRecord* both = nullptr;
  const archive::SeriesRecord* maxillary = nullptr;
  const archive::SeriesRecord* mandible = nullptr;
  const std::vector<archive::SeriesRecord> series = index_.listExamSeries(examCode);
  for (const archive::SeriesRecord& s : series) {
    if (s.state != archive::SeriesState::Complete || !s.arch) continue;
    // The latest series of each role wins: a rescan replaces the earlier one.
    const auto later = [&](const archive::SeriesRecord* current) { return !current || s.lastArrival >= current->lastArrival; };
    if (*s.arch == batch::Arch::Both && later(both)) both = &s;
    if (*s.arch == batch::Arch::Maxillary && later(maxillary)) maxillary = &s;
    if (*s.arch == batch::Arch::Mandible && later(mandible)) mandible = &s;
  }
  batch::RenderBatch render;
  render.examCode = examCode;
  if (maxillary && mandible) {
    render.series = {batchSeriesOf(*maxillary), batchSeriesOf(*mandible)};
  } else if (both) {
    render.series = {batchSeriesOf(*both)};
  } else {
    return std::nullopt;
  }
  if (const std::optional<archive::ExamRecord> exam = index_.findExam(examCode)) render.clinic = exam->clinic.value_or("");
  const fs::path file = options_.archive.spoolPendingDir() / (examCode + ".render.xml");
  fs::create_directories(file.parent_path());
  const std::string xml = batch::renderBatchToXml(render);
  if (readIfExists(file) != xml) batch::writeRenderBatchFile(render, file);
  // The same batch over the same arrivals is the same render, whichever node queues it.
  std::string key = xml;
  for (const archive::SeriesRecord* s : {maxillary, mandible, both})
    if (s) key += "\n" + s->seriesUid + " " + std::to_string(s->lastArrival) + " " + std::to_string(s->instanceCount);
  // renderd's intake takes a pending batch file that changed after its job was created, so
  // the job is never older than the file: a pass that completes many series writes its last
  // batch files seconds after the pass's `now` (found with two nodes under load).
  index_.addRenderJob(examCode, file.string(), std::max(now, archive::fileModifiedAt(file)), "", "tracker:" + archive::sha256Hex(key));
  return file;
}

}  // namespace divitor::ingest
