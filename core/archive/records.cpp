#include "core/archive/records.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

#include "core/error/error.h"

namespace divitor::archive {

namespace {

template <typename E, std::size_t N>
std::optional<E> fromName(const std::string& name, const E (&values)[N], const char* (*nameOf)(E)) {
  for (E v : values)
    if (name == nameOf(v)) return v;
  return std::nullopt;
}

}  // namespace

Timestamp systemNow() {
  using namespace std::chrono;
  return duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count();
}

Timestamp fileModifiedAt(const std::filesystem::path& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) throwIo(file.string(), std::string("cannot stat: ") + std::strerror(errno));
  return static_cast<Timestamp>(st.st_mtim.tv_sec) * 1000 + st.st_mtim.tv_nsec / 1000000;
}

const char* seriesStateName(SeriesState s) {
  switch (s) {
    case SeriesState::Receiving: return "receiving";
    case SeriesState::Complete: return "complete";
    case SeriesState::Failed: return "failed";
  }
  return "?";
}

const char* examStateName(ExamState s) {
  switch (s) {
    case ExamState::Registered: return "registered";
    case ExamState::Receiving: return "receiving";
    case ExamState::Queued: return "queued";
    case ExamState::Rendering: return "rendering";
    case ExamState::Finished: return "finished";
    case ExamState::Failed: return "failed";
  }
  return "?";
}

const char* jobStateName(JobState s) {
  switch (s) {
    case JobState::Pending: return "pending";
    case JobState::Running: return "running";
    case JobState::Finished: return "finished";
    case JobState::Failed: return "failed";
  }
  return "?";
}

const char* clinicRoleName(ClinicRole r) { return r == ClinicRole::Lab ? "lab" : "clinic"; }

std::optional<SeriesState> seriesStateFromName(const std::string& name) {
  static const SeriesState all[] = {SeriesState::Receiving, SeriesState::Complete, SeriesState::Failed};
  return fromName(name, all, seriesStateName);
}

std::optional<ExamState> examStateFromName(const std::string& name) {
  static const ExamState all[] = {ExamState::Registered, ExamState::Receiving, ExamState::Queued,
                                  ExamState::Rendering,  ExamState::Finished,  ExamState::Failed};
  return fromName(name, all, examStateName);
}

std::optional<JobState> jobStateFromName(const std::string& name) {
  static const JobState all[] = {JobState::Pending, JobState::Running, JobState::Finished, JobState::Failed};
  return fromName(name, all, jobStateName);
}

std::optional<ClinicRole> clinicRoleFromName(const std::string& name) {
  static const ClinicRole all[] = {ClinicRole::Clinic, ClinicRole::Lab};
  return fromName(name, all, clinicRoleName);
}

}  // namespace divitor::archive
