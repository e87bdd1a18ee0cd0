#pragma once
// Series completion: a series is complete when no instance has arrived for stable-seconds.
// Its last arrival lives in the index, so a series whose last instance came just before a
// crash or restart still completes afterwards. On completion the headers are normalised
// (assembleSeries), series.xml is written beside the instances, the volume is checked, the
// arch assigned, the exam created or updated, and when the exam has both arches the render
// batch file spool/pending/<exam>.render.xml is written and a render job added.
// Several SCP nodes may poll one index (PostgreSQL): each completes a series only under
// its claim (ArchiveIndex::claimSeries), and the job carries a render key (the batch and
// its series' arrivals), so an exam whose two series complete on two nodes at once is
// queued once.
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/archive/archive_index.h"
#include "core/config/config.h"
#include "core/ingest/air_gap.h"

namespace divitor::ingest {

struct SeriesTrackerOptions {
  std::chrono::milliseconds stable{30000};
  config::ArchiveConfig archive;
  std::vector<config::ArchRule> archRules = config::defaultArchRules();
  AirGapOptions airGap;
  int loadThreads = 2;
  // Calling AEs whose series may join an exam whose study is another (re-sends); others'
  // are exam conflicts: the series is marked failed, the exam and its batch file untouched.
  std::vector<std::string> trustedResenders;
  // This node's name in series claims ("<host>:<pid>"), and how long a claim holds: a node
  // that dies mid-completion leaves the series to another node (or to itself at restart)
  // once it expires. A completion takes seconds; the lease is generous.
  std::string owner = "local";
  std::chrono::milliseconds claimLease{std::chrono::minutes(5)};
};

struct SeriesCompletion {
  std::string seriesUid;
  std::size_t instances = 0;             // the instances assembled
  bool ok = false;
  bool again = false;                    // instances arrived while it completed: it completes again
  std::string error;                     // why it failed (the series is marked failed)
  std::vector<std::string> warnings;     // named issues of assembly (uneven-spacing, ...)
  std::string examCode;
  std::optional<batch::Arch> arch;       // nullopt: no rule matched and no air gap found
  std::optional<int> splitSlice;         // a both-jaws series: first slice of the high-k cast
  std::optional<std::filesystem::path> batchFile;  // written now (the exam has both arches)
};

class SeriesTracker {
 public:
  // Precondition: index outlives the tracker.
  SeriesTracker(archive::ArchiveIndex& index, SeriesTrackerOptions options);

  // Completes every series whose last arrival is at least `stable` before now.
  std::vector<SeriesCompletion> poll(archive::Timestamp now);
  SeriesCompletion complete(const archive::SeriesRecord& series, archive::Timestamp now);

 private:
  std::optional<std::filesystem::path> writeBatchIfReady(const std::string& examCode, archive::Timestamp now);

  archive::ArchiveIndex& index_;
  SeriesTrackerOptions options_;
};

}  // namespace divitor::ingest
