#pragma once
// The operations routes of the query endpoint, beside the protocol's:
//   GET /health  — unauthenticated: 200 "ok" or 503 with the failing checks (the index
//                  answers, the archive is writable, free space is above min-free,
//                  renderd's heartbeat is recent), one "check NAME: ok|reason" line each;
//   GET /metrics — Prometheus text format, for a lab key only (Authorization: Bearer KEY).
#include <chrono>
#include <optional>

#include "core/archive/disk_floor.h"
#include "core/config/config.h"
#include "core/metrics/registry.h"
#include "core/protocol/exam_service.h"
#include "scp/query/index_pool.h"
#include "scp/query/query_router.h"

namespace divitor::scp {

struct OpsOptions {
  config::ArchiveConfig archive;
  metrics::Registry* registry = nullptr;  // null: no /metrics
  archive::DiskFloor* floor = nullptr;    // null: no free-space check
  // renderd writes its heartbeat every 5 s; older than this, it is taken as stopped or stuck.
  std::chrono::seconds heartbeatMaxAge{60};
};

class OpsRoutes {
 public:
  OpsRoutes(IndexPool& pool, protocol::ServiceOptions service, OpsOptions options);
  // The reply when the request is for /health or /metrics, else nullopt. Never throws.
  std::optional<HttpReply> route(const HttpRequestView& request);

 private:
  IndexPool& pool_;
  protocol::ServiceOptions service_;
  OpsOptions options_;

  HttpReply health();
  HttpReply scrape(const HttpRequestView& request);
  void collectIndexGauges(archive::ArchiveIndex& index);
  std::string renderdProblem() const;  // "" when a render host beats and starts jobs
};

}  // namespace divitor::scp
