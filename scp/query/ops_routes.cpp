#include "scp/query/ops_routes.h"

#include <spdlog/spdlog.h>

#include <atomic>
#include <fstream>
#include <string>
#include <vector>

#include "core/archive/heartbeat.h"
#include "core/archive/records.h"
#include "core/error/error.h"
#include "core/protocol/access_rules.h"

namespace divitor::scp {

namespace {

using protocol::ErrorCode;

constexpr std::string_view kHealth = "/health";
constexpr std::string_view kMetrics = "/metrics";

HttpReply textReply(int status, std::string body, const char* type = "text/plain; charset=utf-8") {
  HttpReply reply;
  reply.status = status;
  reply.contentType = type;
  reply.body = std::move(body);
  reply.headers.emplace_back("Cache-Control", "no-store");
  return reply;
}

// Creates, writes and removes a probe file where received instances are written first (one
// name per request: two checks at once do not share a file; start-up recovery removes any
// left in incoming/ by a crash).
std::string probeWritable(const config::ArchiveConfig& archive) {
  static std::atomic<unsigned> sequence{0};
  const auto probe = archive.incomingDir() / (".health-probe-" + std::to_string(sequence.fetch_add(1)));
  {
    std::ofstream out(probe, std::ios::binary | std::ios::trunc);
    if (!out) return "cannot create " + probe.string();
    out << "ok";
    out.flush();
    if (!out) return "cannot write " + probe.string();
  }
  std::error_code ec;
  std::filesystem::remove(probe, ec);
  if (ec) return "cannot remove " + probe.string() + ": " + ec.message();
  return "";
}

}  // namespace

OpsRoutes::OpsRoutes(IndexPool& pool, protocol::ServiceOptions service, OpsOptions options)
    : pool_(pool), service_(std::move(service)), options_(std::move(options)) {}

std::optional<HttpReply> OpsRoutes::route(const HttpRequestView& request) {
  const std::string_view path = request.target.substr(0, request.target.find('?'));
  if (path != kHealth && path != kMetrics) return std::nullopt;
  if (request.method != "GET") {
    HttpReply reply = QueryRouter::errorReply(ErrorCode::BadRequest, std::string(path) + " answers GET");
    reply.status = 405;
    reply.headers.emplace_back("Allow", "GET");
    return reply;
  }
  try {
    return path == kHealth ? health() : scrape(request);
  } catch (const std::exception& e) {
    spdlog::error("query: {} from {} failed: {}", path, request.remote, e.what());
    return QueryRouter::errorReply(ErrorCode::Internal, "the server could not answer");
  }
}

HttpReply OpsRoutes::health() {
  std::vector<std::pair<std::string, std::string>> checks;  // name, "" or what is wrong
  try {
    const IndexPool::Lease index = pool_.acquire();
    (*index).listRenderJobs(archive::JobState::Running);
    checks.emplace_back("index", "");
  } catch (const std::exception& e) {
    checks.emplace_back("index", std::string("not reachable: ") + e.what());
  }
  checks.emplace_back("archive-writable", probeWritable(options_.archive));
  if (options_.floor) {
    const archive::DiskFloor::State floor = options_.floor->check();
    checks.emplace_back("free-space", floor.below ? std::to_string(floor.free) + " bytes free, below min-free " +
                                                        std::to_string(options_.floor->minFree())
                                                  : "");
  }
  checks.emplace_back("renderd", renderdProblem());

  bool ok = true;
  std::string lines;
  for (const auto& [name, problem] : checks) {
    ok = ok && problem.empty();
    lines += "check " + name + ": " + (problem.empty() ? "ok" : problem) + "\n";
  }
  return textReply(ok ? 200 : 503, (ok ? "ok\n" : "unhealthy\n") + lines);
}

// Healthy when at least one render host beats and starts jobs: a lab's hosts share the
// night, so one host gone (or retired, its file left behind) still renders every exam.
// An unreadable heartbeat file is named: something writes there that should not.
std::string OpsRoutes::renderdProblem() const {
  const std::vector<archive::HeartbeatFile> files = archive::readHeartbeats(options_.archive.root);
  std::string unreadable, stale, held;
  bool working = false;
  for (const archive::HeartbeatFile& f : files) {
    if (!f.beat) {
      unreadable += (unreadable.empty() ? "" : "; ") + f.error;
      continue;
    }
    const auto age = std::chrono::milliseconds(archive::systemNow() - f.beat->at);
    if (age > options_.heartbeatMaxAge)
      stale += (stale.empty() ? "" : ", ") + std::to_string(age.count() / 1000) + " s ago (" + f.beat->owner + ")";
    else if (f.beat->belowFloor)
      held += (held.empty() ? "" : ", ") + f.beat->owner;
    else
      working = true;
  }
  if (!unreadable.empty()) return unreadable;
  if (working) return "";
  if (!held.empty()) return "not starting jobs: free space below min-free (" + held + ")";
  if (!stale.empty()) return "last heartbeat " + stale;
  return "no heartbeat yet (is divitor-renderd running?)";
}

void OpsRoutes::collectIndexGauges(archive::ArchiveIndex& index) {
  metrics::Registry& r = *options_.registry;
  for (archive::JobState state : {archive::JobState::Pending, archive::JobState::Running, archive::JobState::Finished,
                                  archive::JobState::Failed}) {
    r.gauge("divitor_render_jobs", "render jobs in the index, by state", {{"state", archive::jobStateName(state)}})
        .set(static_cast<double>(index.listRenderJobs(state).size()));
  }
  for (const archive::HeartbeatFile& f : archive::readHeartbeats(options_.archive.root)) {
    if (!f.beat) continue;  // /health names it
    const archive::Heartbeat& beat = *f.beat;
    const metrics::Labels host{{"host", archive::ownerHost(beat.owner)}};
    r.gauge("divitor_renderd_heartbeat_timestamp_seconds", "when the render host last wrote its heartbeat", host)
        .set(static_cast<double>(beat.at) / 1000);
    r.gauge("divitor_night_jobs_done", "render jobs ended (finished or failed) since the window opened", host)
        .set(beat.done);
    r.gauge("divitor_night_jobs_total", "render jobs of the night: ended, running and pending", host).set(beat.total);
    r.gauge("divitor_night_eta_timestamp_seconds", "the night's estimated end (0: unknown until a job finished)", host)
        .set(beat.eta ? static_cast<double>(*beat.eta) / 1000 : 0);
    for (const auto& [stage, durations] : beat.stages) {
      r.histogram("divitor_render_stage_duration_seconds",
                  "render stages run by the host since it started, by stage (failed ones included)",
                  archive::stageDurationBounds(), {{"host", host[0].second}, {"stage", stage}})
          .assign(durations.buckets, durations.sum);
    }
  }
}

HttpReply OpsRoutes::scrape(const HttpRequestView& request) {
  if (!options_.registry) return QueryRouter::errorReply(ErrorCode::NotFound, "no such resource");
  const IndexPool::Lease index = pool_.acquire();
  protocol::ExamService service(*index, service_);
  const auto key = protocol::bearerKey(request.authorization);
  const auto caller = key ? service.authenticate(*key) : std::nullopt;
  if (!caller || caller->role != archive::ClinicRole::Lab) {
    spdlog::warn("query: denied GET /metrics from {}: {}", request.remote, caller ? "not a lab key" : "no valid API key");
    return QueryRouter::errorReply(caller ? ErrorCode::Forbidden : ErrorCode::Unauthorized,
                                   "GET /metrics needs a lab key (Authorization: Bearer KEY)");
  }
  try {
    collectIndexGauges(*index);
  } catch (const Error& e) {
    spdlog::warn("query: /metrics: index gauges not updated: {}", e.what());
  }
  return textReply(200, options_.registry->render(), "text/plain; version=0.0.4; charset=utf-8");
}

}  // namespace divitor::scp
