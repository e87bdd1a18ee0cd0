#include "renderd/render_daemon.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <map>
#include <set>
#include <thread>

#include <spdlog/spdlog.h>

#include "core/archive/disk_floor.h"
#include "core/archive/heartbeat.h"
#include "core/error/error.h"
#include "core/protocol/exam_manifest.h"
#include "core/render/exam_pipeline.h"
#include "core/render/exam_publication.h"
#include "core/render/stage_cache.h"
#include "core/render/spool_intake.h"
#include "renderd/local_clock.h"
#include "renderd/worker_process.h"

namespace divitor::renderd {

namespace fs = std::filesystem;
using archive::JobState;
using archive::RenderJob;
using archive::Timestamp;

namespace {

struct Running {
  RenderJob job;
  std::unique_ptr<WorkerProcess> worker;
  std::chrono::steady_clock::time_point started;
  Timestamp lastRenewal = 0;
};

bool pidAlive(int pid) { return pid > 0 && (::kill(pid, 0) == 0 || errno == EPERM); }

std::string clockTime(std::time_t t) {
  std::tm local{};
  ::localtime_r(&t, &local);
  char buf[8];
  std::strftime(buf, sizeof buf, "%H:%M", &local);
  return buf;
}

}  // namespace

int requeueAbandonedJobs(archive::ArchiveIndex& index, const std::string& host, Timestamp now) {
  int requeued = index.requeueExpiredJobs(now);
  for (const auto& job : index.listRenderJobs(JobState::Running)) {
    const auto colon = job.leaseOwner.rfind(':');
    if (colon == std::string::npos || job.leaseOwner.substr(0, colon) != host) continue;
    const int pid = std::atoi(job.leaseOwner.c_str() + colon + 1);
    if (pid == ::getpid() || pidAlive(pid)) continue;
    requeued += index.requeueJobsOf(job.leaseOwner, now);
  }
  return requeued;
}

struct RenderDaemon::State {
  const config::Config& config;
  archive::ArchiveIndex& index;
  DaemonOptions options;
  std::map<archive::RowId, Running> running;
  int workers = 1;
  int threadsPerWorker = 1;
  // The night's tally, reset when a window opens.
  int finished = 0, failed = 0;
  double renderSeconds = 0;
  // Every stage's durations since start (for /metrics, through the heartbeat).
  std::map<std::string, archive::StageDurations> stageDurations;
  std::vector<std::string> failures;
  std::vector<std::string> attentions;  // finished partial exams: "exam=… missing …"
  bool windowWasOpen = false;
  std::set<long long> heldBack;  // pending jobs already logged as waiting for the window

  // Outside the window: says once per job that it waits (the operator's "why is my exam
  // not rendering?", and the event the tests wait on instead of a sleep).
  void noteWaitingJobs() {
    for (const auto& job : index.listRenderJobs(archive::JobState::Pending))
      if (heldBack.insert(job.id).second)
        spdlog::info("job={} exam={} waits for the window {}", job.id, job.examCode, config.renderd.window.toString());
  }
  archive::DiskFloor floor;
  std::chrono::steady_clock::time_point lastHeartbeat{};

  State(const config::Config& c, archive::ArchiveIndex& i, DaemonOptions o)
      : config(c), index(i), options(std::move(o)), floor(config.archive.root, config.archive.minFree) {
    floor.setOnChange([this](const archive::DiskFloor::State& f) {
      if (f.below)
        spdlog::error("archive {}: {} bytes free, below the floor of {} (min-free): no job starts until space is back",
                      config.archive.root.string(), f.free, floor.minFree());
      else
        spdlog::info("archive {}: {} bytes free, above the floor again: jobs start", config.archive.root.string(), f.free);
    });
    workers = std::max(1, config.renderd.workers);
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    threadsPerWorker = config.renderd.threadsPerWorker > 0 ? config.renderd.threadsPerWorker : std::max(1, cores / workers);
  }

  bool windowOpen() const { return options.once || config.renderd.window.allows(localMinuteOfDay()); }

  void intake(Timestamp now) {
    // A daemon waits until a file has rested 2 s (the SCP adds its own job right after
    // writing it); --now takes what is there.
    const archive::Timestamp minAge = options.once ? 0 : 2000;
    const auto result = render::takeSpoolFiles(render::spoolFolders(config.archive.spoolPendingDir()), index, now, minAge);
    for (const auto& exam : result.added) spdlog::info("exam={} job added from spool file", exam);
    for (const auto& file : result.rejected)
      spdlog::warn("spool file={} rejected: its name is not <exam>.render.xml with a valid exam code", file);
  }

  void start(const RenderJob& job) {
    std::vector<std::string> argv{options.executable.string(), "--config", options.configFile.string(),
                                  "--worker", job.batchPath, "--job", std::to_string(job.id),
                                  "--threads", std::to_string(threadsPerWorker)};
    WorkerLimits limits;
    limits.timeout = config.renderd.jobTimeout;
#if !defined(__SANITIZE_ADDRESS__)
    limits.memoryBytes = config.renderd.memoryLimit;
#endif
    Running r{job, std::make_unique<WorkerProcess>(argv, limits), std::chrono::steady_clock::now(), archive::systemNow()};
    spdlog::info("job={} exam={} attempt={} started worker pid={}", job.id, job.examCode, job.attempts, r.worker->pid());
    running.emplace(job.id, std::move(r));
  }

  void claimWhileFree(Timestamp now) {
    if (static_cast<int>(running.size()) >= workers || floor.check().below) return;
    const auto lease = std::chrono::duration_cast<std::chrono::milliseconds>(config.renderd.lease);
    while (static_cast<int>(running.size()) < workers) {
      auto job = index.claimRenderJob(options.owner, now, lease);
      if (!job) return;
      start(*job);
    }
  }

  struct Night {
    int done = 0, total = 0;
    std::optional<std::time_t> eta;  // once a job has finished: the mean job time times what is left
  };
  Night night() {
    const auto pending = index.listRenderJobs(JobState::Pending).size();
    Night n;
    n.done = finished + failed;
    n.total = n.done + static_cast<int>(running.size() + pending);
    if (finished > 0) {
      const double perJob = renderSeconds / finished;
      const double left = perJob * static_cast<double>(running.size() + pending) / workers;
      n.eta = std::time(nullptr) + static_cast<std::time_t>(std::lround(left));
    }
    return n;
  }

  void progress() {
    const Night n = night();
    spdlog::info("night: done {}/{} (finished {}, failed {}), estimated end {}", n.done, n.total, finished, failed,
                 n.eta ? clockTime(*n.eta) : "unknown");
  }

  // For GET /health and /metrics of the SCP (renderd has no network): every 5 s.
  void heartbeat(bool open) {
    const auto now = std::chrono::steady_clock::now();
    if (now - lastHeartbeat < std::chrono::seconds(5)) return;
    lastHeartbeat = now;
    const Night n = night();
    archive::Heartbeat beat{options.owner, archive::systemNow(), open, n.done, n.total, std::nullopt, floor.check().below,
                            stageDurations};
    if (n.eta) beat.eta = static_cast<Timestamp>(*n.eta) * 1000;
    try {
      archive::writeHeartbeat(archive::heartbeatPath(config.archive.root, archive::ownerHost(options.owner)), beat);
    } catch (const Error& e) {
      spdlog::warn("heartbeat not written: {}", e.what());
    }
  }

  void settle(Running& r, const WorkerOutcome& outcome, Timestamp now) {
    for (const auto& [stage, stageSeconds] : outcome.stageSeconds) stageDurations[stage].observe(stageSeconds);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - r.started).count();
    if (outcome.success) {
      const std::string attention = publishedAttention(r.job.examCode);
      if (index.finishRenderJob(r.job.id, options.owner, now, attention)) {
        ++finished;
        renderSeconds += seconds;
        if (attention.empty()) {
          spdlog::info("job={} exam={} finished seconds={:.1f}", r.job.id, r.job.examCode, seconds);
        } else {
          attentions.push_back("exam=" + r.job.examCode + " " + attention);
          spdlog::warn("job={} exam={} finished with attention seconds={:.1f}: {}", r.job.id, r.job.examCode, seconds,
                       attention);
        }
      } else {
        spdlog::warn("job={} exam={} rendered but its lease was lost; another daemon owns it now", r.job.id, r.job.examCode);
      }
      return;
    }
    archive::RetryPolicy policy{outcome.permanent ? 0 : config.renderd.retries,
                                std::chrono::duration_cast<std::chrono::milliseconds>(config.renderd.retryBackoff)};
    if (outcome.permanent) policy.retries = r.job.attempts - 1;  // no further attempt: bad input stays bad
    const auto state = index.failRenderJob(r.job.id, options.owner, outcome.reason, now, policy);
    if (state == JobState::Failed) {
      ++failed;
      failures.push_back("exam=" + r.job.examCode + " reason=" + outcome.reason);
      spdlog::error("job={} exam={} failed for good after {} attempt(s): {}", r.job.id, r.job.examCode, r.job.attempts,
                    outcome.reason);
    } else {
      spdlog::warn("job={} exam={} attempt {} failed, will retry: {}", r.job.id, r.job.examCode, r.job.attempts,
                   outcome.reason);
    }
  }

  // What the published exam's manifest says it lacks ("" when complete or unreadable:
  // the worker published it, so a read failure here is logged, not the job's).
  std::string publishedAttention(const std::string& exam) const {
    try {
      return render::attentionOf(protocol::readExamManifest(config.archive.examsDir() / exam).missing);
    } catch (const Error& e) {
      spdlog::error("exam={} published but its manifest cannot be read: {}", exam, e.what());
      return "";
    }
  }

  void pollWorkers(Timestamp now) {
    const auto lease = std::chrono::duration_cast<std::chrono::milliseconds>(config.renderd.lease);
    for (auto it = running.begin(); it != running.end();) {
      Running& r = it->second;
      if (auto outcome = r.worker->poll()) {
        settle(r, *outcome, now);
        it = running.erase(it);
        progress();
        continue;
      }
      if (now - r.lastRenewal > lease.count() / 3) {
        if (!index.renewLease(r.job.id, options.owner, now, lease))
          spdlog::warn("job={} exam={} lease renewal refused", r.job.id, r.job.examCode);
        r.lastRenewal = now;
      }
      ++it;
    }
  }

  void summary() {
    spdlog::info("summary: finished {}, failed {}, with attention {}", finished, failed, attentions.size());
    for (const auto& f : failures) spdlog::info("summary: failed {}", f);
    for (const auto& a : attentions) spdlog::info("summary: attention {}", a);
    finished = failed = 0;
    renderSeconds = 0;
    failures.clear();
    attentions.clear();
  }

  bool workLeft() {
    return !running.empty() || !index.listRenderJobs(JobState::Pending).empty();
  }

  // SIGTERM: no new job; running ones may finish within stop-timeout (published as usual),
  // then the rest are stopped and re-queued (every job is idempotent: it publishes atomically).
  void finishOrRequeueRunning() {
    const auto deadline = std::chrono::steady_clock::now() + config.renderd.stopTimeout;
    if (!running.empty())
      spdlog::info("stopping: {} running job(s) may finish within stop-timeout {} s", running.size(),
                   config.renderd.stopTimeout.count());
    while (!running.empty() && std::chrono::steady_clock::now() < deadline) {
      pollWorkers(archive::systemNow());
      if (!running.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    stopWorkers(archive::systemNow());
  }

  void stopWorkers(Timestamp now) {
    for (auto& [id, r] : running) {
      r.worker->terminate();
      spdlog::warn("job={} exam={} interrupted by shutdown: re-queued", id, r.job.examCode);
    }
    running.clear();
    index.requeueJobsOf(options.owner, now);
  }
};

RenderDaemon::RenderDaemon(const config::Config& config, archive::ArchiveIndex& index, DaemonOptions options)
    : state_(std::make_unique<State>(config, index, std::move(options))) {}

RenderDaemon::~RenderDaemon() = default;

int RenderDaemon::run(const std::atomic<bool>& stopRequested) {
  State& s = *state_;
  const Timestamp t0 = archive::systemNow();
  const std::string host = s.options.owner.substr(0, s.options.owner.rfind(':'));
  if (const int n = render::removeStagingLeftovers(s.config.archive.examsDir()))
    spdlog::warn("removed {} unpublished exam folder(s) left by a worker that died", n);
  // Surfaces and teeth kept for re-renders expire (all of them when the cache is off).
  if (const int n = render::removeStaleEntries(render::stageCacheDir(s.config.archive.root), s.config.renderd.surfaceCache))
    spdlog::info("removed the cached surfaces and teeth of {} exam(s) older than surface-cache", n);
  if (const int n = requeueAbandonedJobs(s.index, host, t0)) spdlog::warn("re-queued {} job(s) left running by a dead daemon", n);
  spdlog::info("renderd owner={} workers={} threads-per-worker={} window={}{}", s.options.owner, s.workers,
               s.threadsPerWorker, s.config.renderd.window.toString(), s.options.once ? " (--now: window ignored)" : "");
  const auto poll = std::chrono::milliseconds(std::chrono::duration_cast<std::chrono::milliseconds>(s.config.renderd.poll));
  auto lastIntake = std::chrono::steady_clock::time_point{};
  if (s.options.onStarted) s.options.onStarted();
  while (!stopRequested) {
    if (s.options.onTurn) s.options.onTurn();
    const Timestamp now = archive::systemNow();
    if (std::chrono::steady_clock::now() - lastIntake >= poll) {
      s.intake(now);
      s.index.requeueExpiredJobs(now);
      lastIntake = std::chrono::steady_clock::now();
    }
    const bool open = s.windowOpen();
    if (open && !s.windowWasOpen) spdlog::info("window open: rendering pending jobs");
    if (!open && s.windowWasOpen) {
      spdlog::info("window closed: running jobs finish, no new job starts");
      s.summary();
    }
    s.windowWasOpen = open;
    if (open) s.claimWhileFree(now);
    else s.noteWaitingJobs();
    s.pollWorkers(archive::systemNow());
    if (!s.options.once) s.heartbeat(open);
    if (s.options.once && !s.workLeft()) break;
    if (s.options.once && s.running.empty() && s.floor.check().below) {
      spdlog::error("--now: pending jobs left, but the archive's free space is below min-free: not started");
      s.failed += static_cast<int>(s.index.listRenderJobs(JobState::Pending).size());
      break;
    }
    if (s.running.empty() && !s.options.once && open && s.options.jobSignal) {
      s.options.jobSignal->wait(std::min(poll, std::chrono::milliseconds(1000)));
      continue;
    }
    std::this_thread::sleep_for(s.running.empty() && !s.options.once ? std::min(poll, std::chrono::milliseconds(1000))
                                                                      : std::chrono::milliseconds(50));
  }
  if (stopRequested) {
    if (s.options.onStopping) s.options.onStopping();
    s.finishOrRequeueRunning();
  }
  const int failed = s.failed;
  s.summary();
  return s.options.once && failed > 0 ? 1 : 0;
}

}  // namespace divitor::renderd
