#pragma once
// The HTTP(S) query endpoint of divitor-scp (Boost.Asio + Beast, OpenSSL when
// tls-cert/tls-key are configured), on its own io_context and threads.
//
// Wiring in scp/main.cpp (the whole of it):
//   auto query = scp::startQueryServer(cfg);   // nullptr when <query enabled="false">
//   ... wait for SIGTERM ...
//   if (query) query->stop();
//
// Limits against hostile clients come from <query>: max-body (413), max-headers and
// max-header-bytes (431), request-timeout (a request must arrive whole within it, and a
// download may not stall longer; the connection is cut), max-connections (more are closed).
#include <atomic>
#include <filesystem>
#include <memory>
#include <thread>
#include <vector>

#include "core/config/config.h"
#include "daemon/liveness.h"
#include "scp/query/index_pool.h"
#include "scp/query/ops_routes.h"
#include "scp/query/query_router.h"

namespace divitor::scp {

class QueryServer {
 public:
  // Opens one index connection (archive::openIndex) per concurrent request.
  QueryServer(const config::QueryConfig& query, const config::ArchiveConfig& archive);
  // For tests: any index (port 0 in `query` binds an ephemeral port).
  QueryServer(const config::QueryConfig& query, const std::filesystem::path& examsDir, IndexPool::Factory factory);
  ~QueryServer();
  QueryServer(const QueryServer&) = delete;
  QueryServer& operator=(const QueryServer&) = delete;

  // GET /health and /metrics, and request counts and latencies in options.registry;
  // before start().
  void enableOps(const OpsOptions& options);
  // Beaten once a second from the I/O threads (the watchdog's proof that they turn); before start().
  void setLiveness(daemon::Liveness::Loop& loop);

  // Binds and starts the I/O threads. Throws Io when the address cannot be bound or the
  // TLS certificate/key cannot be loaded.
  void start();
  // Closes the listener and every connection, joins the threads. Idempotent.
  void stop();
  int port() const;  // the bound port (after start)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Builds and starts the endpoint described by cfg.query; nullptr when it is disabled.
// Throws Io when it cannot listen (the daemon should then exit with the message).
std::unique_ptr<QueryServer> startQueryServer(const config::Config& cfg, const OpsOptions* ops = nullptr,
                                              daemon::Liveness::Loop* liveness = nullptr);

}  // namespace divitor::scp
