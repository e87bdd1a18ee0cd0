#include "scp/query/query_server.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <map>
#include <mutex>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>

#include "core/archive/open_index.h"
#include "core/error/error.h"
#include "scp/query/burst_log.h"
#include "scp/query/file_range_body.h"
#include "scp/query/segment_body.h"

namespace divitor::scp {

namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = net::ip::tcp;
using protocol::ErrorCode;

using PlainStream = beast::tcp_stream;

constexpr const char* kTls12Ciphers =
    "ECDHE-ECDSA-AES128-GCM-SHA256:ECDHE-RSA-AES128-GCM-SHA256:ECDHE-ECDSA-AES256-GCM-SHA384:"
    "ECDHE-RSA-AES256-GCM-SHA384:ECDHE-ECDSA-CHACHA20-POLY1305:ECDHE-RSA-CHACHA20-POLY1305";

std::string_view view(beast::string_view s) { return {s.data(), s.size()}; }
using TlsStream = beast::ssl_stream<beast::tcp_stream>;

// Connections beyond max-connections answered 503 (then closed); beyond these, dropped.
constexpr int kBusyHeadroom = 64;
// A wrong key's answer is held back longer for each failure of its address's burst.
constexpr std::chrono::milliseconds kFirstKeyDelay{100}, kLongestKeyDelay{2000};

std::chrono::milliseconds keyFailureDelay(int failuresInBurst) {
  if (failuresInBurst <= 1) return std::chrono::milliseconds(0);  // a typo costs nothing
  const int doublings = std::min(failuresInBurst - 2, 5);
  return std::min(kLongestKeyDelay, kFirstKeyDelay * (1 << doublings));
}

// A transport-level answer without the XML protocol (503 busy, 501 unknown coding).
HttpReply plainReply(int status, const std::string& message) {
  HttpReply reply;
  reply.status = status;
  reply.contentType = "text/plain; charset=utf-8";
  reply.body = message + "\n";
  if (status == 503) reply.headers.emplace_back("Retry-After", "5");
  return reply;
}

// What every connection shares.
struct Endpoint {
  Endpoint(config::QueryConfig c, QueryRouter r) : config(std::move(c)), router(std::move(r)) {}
  config::QueryConfig config;
  QueryRouter router;
  std::atomic<int> connections{0};     // every session, busy ones included
  std::atomic<int> busy{0};            // sessions only answering 503
  std::atomic<int> pendingHeaders{0};  // sessions waiting for (the rest of) a request header
  std::mutex hostsMutex;
  std::map<std::string, int> perHost;  // sessions per peer address
  BurstLog keyFailures{"requests with a missing or wrong API key (answered 401, slowed)"};
  BurstLog busyAnswers{"connections answered 503 (busy)"};
  metrics::Registry* registry = nullptr;  // set: every reply counted by status, routed ones timed

  void count(int status) const {
    if (!registry) return;
    registry->counter("divitor_query_requests_total", "query endpoint replies, by HTTP status",
                      {{"code", std::to_string(status)}}).inc();
  }
  void time(std::chrono::steady_clock::duration took) const {
    if (!registry) return;
    registry->histogram("divitor_query_duration_seconds", "query endpoint: request read to reply ready",
                        metrics::latencyBounds()).observe(std::chrono::duration<double>(took).count());
  }
};

template <class Stream>
class Session : public std::enable_shared_from_this<Session<Stream>> {
 public:
  static constexpr bool kTls = std::is_same_v<Stream, TlsStream>;

  // Precondition: the caller counted the session in endpoint.perHost[address].
  // busyReason non-empty: the session only answers 503 with it.
  template <class... StreamArgs>
  Session(Endpoint& endpoint, std::string remote, std::string address, std::string busyReason, StreamArgs&&... args)
      : stream_(std::forward<StreamArgs>(args)...),
        endpoint_(endpoint),
        remote_(std::move(remote)),
        address_(std::move(address)),
        busyReason_(std::move(busyReason)),
        timer_(stream_.get_executor()) {
    ++endpoint_.connections;
    if (!busyReason_.empty()) ++endpoint_.busy;
  }
  ~Session() {
    setPending(false);
    if (!busyReason_.empty()) --endpoint_.busy;
    --endpoint_.connections;
    std::lock_guard lock(endpoint_.hostsMutex);
    if (--endpoint_.perHost[address_] <= 0) endpoint_.perHost.erase(address_);
  }

  void run() {
    if constexpr (kTls) {
      lowest().expires_after(endpoint_.config.requestTimeout);
      setPending(true);  // a handshake not finished holds a slot as a header does
      stream_.async_handshake(net::ssl::stream_base::server,
                              [self = this->shared_from_this()](beast::error_code ec) {
                                self->setPending(false);
                                if (ec) return self->logCut("TLS handshake", ec);
                                self->start();
                              });
    } else {
      start();
    }
  }

 private:
  Stream stream_;
  Endpoint& endpoint_;
  std::string remote_, address_, busyReason_;
  net::steady_timer timer_;  // holds back the answer to a wrong key
  HttpReply heldReply_;
  unsigned heldVersion_ = 11;
  bool pending_ = false;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::optional<http::response<http::empty_body>> continue_;
  std::optional<http::response<http::string_body>> textResponse_;
  std::optional<http::response_serializer<http::string_body>> textSerializer_;
  std::optional<http::response<FileRangeBody>> fileResponse_;
  std::optional<http::response_serializer<FileRangeBody>> fileSerializer_;
  std::optional<http::response<SegmentBody>> zipResponse_;
  std::optional<http::response_serializer<SegmentBody>> zipSerializer_;
  bool closeAfterReply_ = false;
  std::array<char, 4096> drain_{};

  beast::tcp_stream& lowest() { return beast::get_lowest_layer(stream_); }

  void setPending(bool on) {
    if (on == pending_) return;
    pending_ = on;
    if (on) ++endpoint_.pendingHeaders;
    else --endpoint_.pendingHeaders;
  }

  void start() {
    if (busyReason_.empty()) return readRequest();
    endpoint_.busyAnswers.record(address_, BurstLog::Clock::now());
    closeAfterReply_ = true;
    send(plainReply(503, busyReason_), 11);
  }

  void logCut(const char* stage, beast::error_code ec) {
    if (ec == beast::error::timeout)
      spdlog::warn("query: {} from {} timed out: connection cut", stage, remote_);
    else if (ec != http::error::end_of_stream && ec != net::error::operation_aborted && ec != net::error::eof &&
             ec != net::ssl::error::stream_truncated && ec != net::error::connection_reset)
      spdlog::debug("query: {} from {}: {}", stage, remote_, ec.message());
  }

  void readRequest() {
    parser_.emplace();
    parser_->header_limit(endpoint_.config.maxHeaderBytes);
    parser_->body_limit(endpoint_.config.maxBody);
    buffer_.max_size(static_cast<std::size_t>(endpoint_.config.maxHeaderBytes) + endpoint_.config.maxBody + 4096);
    // One deadline for the whole request: a slow client cannot hold the connection.
    lowest().expires_after(endpoint_.config.requestTimeout);
    setPending(true);
    http::async_read_header(stream_, buffer_, *parser_,
                            [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
                              self->onHeader(ec);
                            });
  }

  void onHeader(beast::error_code ec) {
    setPending(false);
    if (ec == http::error::header_limit || ec == http::error::buffer_overflow)
      return refuse(ErrorCode::HeadersTooLarge, "header lines larger than " +
                                                   std::to_string(endpoint_.config.maxHeaderBytes) + " bytes");
    if (ec == http::error::body_limit) return refuseTooLarge();
    if (ec == beast::error::timeout || ec == http::error::end_of_stream || ec == net::error::eof ||
        ec == net::error::operation_aborted || ec == net::error::connection_reset || ec == net::ssl::error::stream_truncated)
      return logCut("request", ec);
    if (ec) return refuse(ErrorCode::BadRequest, "malformed HTTP request: " + ec.message());
    const auto& request = parser_->get();
    const auto fields = std::distance(request.begin(), request.end());
    if (fields > endpoint_.config.maxHeaders)
      return refuse(ErrorCode::HeadersTooLarge,
                    "more than " + std::to_string(endpoint_.config.maxHeaders) + " header lines");
    if (const auto length = parser_->content_length(); length && *length > endpoint_.config.maxBody)
      return refuseTooLarge();
    // Only chunked is a transfer coding here; anything else (xchunked, gzip, a list) would
    // leave the body's end to guesswork between us and a proxy: refused, as is chunked
    // together with a Content-Length (request smuggling).
    if (request.count(http::field::transfer_encoding) > 0) {
      const std::string_view coding = view(request[http::field::transfer_encoding]);
      if (request.count(http::field::transfer_encoding) > 1 || !beast::iequals(request[http::field::transfer_encoding], "chunked")) {
        spdlog::warn("query: refused request from {}: Transfer-Encoding '{}' is not supported", remote_, coding);
        closeAfterReply_ = true;
        return send(plainReply(501, "Transfer-Encoding '" + std::string(coding) + "' is not supported"), request.version());
      }
      if (request.count(http::field::content_length) > 0)
        return refuse(ErrorCode::BadRequest, "both Transfer-Encoding and Content-Length");
    }
    if (beast::iequals(request[http::field::expect], "100-continue")) {
      continue_.emplace(http::status::continue_, request.version());
      return http::async_write(stream_, *continue_,
                               [self = this->shared_from_this()](beast::error_code wec, std::size_t) {
                                 if (wec) return self->logCut("100-continue", wec);
                                 self->readBody();
                               });
    }
    readBody();
  }

  void readBody() {
    http::async_read(stream_, buffer_, *parser_, [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec == http::error::body_limit || ec == http::error::buffer_overflow) return self->refuseTooLarge();
      if (ec) return self->logCut("request body", ec);
      self->answer();
    });
  }

  void refuseTooLarge() {
    refuse(ErrorCode::TooLarge, "request body larger than " + std::to_string(endpoint_.config.maxBody) + " bytes");
  }

  // A transport-level refusal: answered, logged, and the connection closed.
  void refuse(ErrorCode code, const std::string& why) {
    spdlog::warn("query: refused request from {}: {}", remote_, why);
    closeAfterReply_ = true;
    send(QueryRouter::errorReply(code, why), 11);
  }

  void answer() {
    const auto& request = parser_->get();
    HttpRequestView r;
    r.method = view(request.method_string());
    r.target = view(request.target());
    r.authorization = view(request[http::field::authorization]);
    r.range = view(request[http::field::range]);
    r.acceptEncoding = view(request[http::field::accept_encoding]);
    r.ifNoneMatch = view(request[http::field::if_none_match]);
    r.remote = remote_;
    r.body = request.body();
    closeAfterReply_ = !request.keep_alive();
    const auto started = std::chrono::steady_clock::now();
    HttpReply reply = endpoint_.router.route(r);
    endpoint_.time(std::chrono::steady_clock::now() - started);
    if (reply.status == 401) {
      const int failures = endpoint_.keyFailures.record(address_, BurstLog::Clock::now());
      const auto delay = keyFailureDelay(failures);
      if (delay.count() > 0) {
        heldReply_ = std::move(reply);
        heldVersion_ = request.version();
        timer_.expires_after(delay);
        return timer_.async_wait([self = this->shared_from_this()](beast::error_code ec) {
          if (ec) return;
          self->send(self->heldReply_, self->heldVersion_);
        });
      }
    }
    send(reply, request.version());
  }

  template <class Message>
  void setHeaders(Message& message, const HttpReply& reply) {
    message.set(http::field::server, "divitor-scp");
    message.set(http::field::content_type, reply.contentType);
    for (const auto& [name, value] : reply.headers) message.set(name, value);
    message.keep_alive(!closeAfterReply_);
  }

  void send(const HttpReply& reply, unsigned version) {
    endpoint_.count(reply.status);
    if (reply.file && !reply.headOnly) {
      FileRangeBody::value_type body;
      beast::error_code ec;
      body.file.open(reply.file->path.c_str(), beast::file_mode::scan, ec);
      if (ec) {
        spdlog::error("query: cannot open {}: {}", reply.file->path.string(), ec.message());
        return send(QueryRouter::errorReply(ErrorCode::Internal, "the file could not be read"), version);
      }
      body.offset = reply.file->offset;
      body.length = reply.file->length;
      fileResponse_.emplace(static_cast<http::status>(reply.status), version);
      setHeaders(*fileResponse_, reply);
      fileResponse_->body() = std::move(body);
      fileResponse_->prepare_payload();
      fileSerializer_.emplace(*fileResponse_);
      return writeSome(*fileSerializer_);
    }
    if (reply.zip && !reply.headOnly) {
      zipResponse_.emplace(static_cast<http::status>(reply.status), version);
      setHeaders(*zipResponse_, reply);
      zipResponse_->body() = SegmentBody::value_type{reply.zip->zip, reply.zip->offset, reply.zip->length};
      zipResponse_->prepare_payload();
      zipSerializer_.emplace(*zipResponse_);
      return writeSome(*zipSerializer_);
    }
    textResponse_.emplace(static_cast<http::status>(reply.status), version);
    setHeaders(*textResponse_, reply);
    if (reply.status == 304) {
      // no body and no Content-Length of a body that is not sent
    } else if (reply.file) {  // HEAD of an artifact
      textResponse_->content_length(reply.file->length);
    } else if (reply.zip) {  // HEAD of an exam's ZIP
      textResponse_->content_length(reply.zip->length);
    } else {
      textResponse_->body() = reply.body;
      textResponse_->prepare_payload();
    }
    textSerializer_.emplace(*textResponse_);
    writeSome(*textSerializer_);
  }

  // Written piece by piece, each piece under its own deadline: a big download goes on as
  // long as the client keeps reading, a client that stops reading is cut off.
  template <class Serializer>
  void writeSome(Serializer& serializer) {
    lowest().expires_after(endpoint_.config.requestTimeout);
    http::async_write_some(stream_, serializer,
                           [self = this->shared_from_this(), &serializer](beast::error_code ec, std::size_t) {
                             if (ec) return self->logCut("response", ec);
                             if (!serializer.is_done()) return self->writeSome(serializer);
                             self->afterReply();
                           });
  }

  void afterReply() {
    fileSerializer_.reset();
    fileResponse_.reset();
    zipSerializer_.reset();
    zipResponse_.reset();
    textSerializer_.reset();
    textResponse_.reset();
    if (!closeAfterReply_) return readRequest();
    if constexpr (kTls) {
      lowest().expires_after(std::chrono::seconds(5));
      stream_.async_shutdown([self = this->shared_from_this()](beast::error_code) {});
    } else {
      beast::error_code ec;
      lowest().socket().shutdown(tcp::socket::shutdown_send, ec);
      // Read what the client still sends (e.g. the rest of a refused body) for a moment:
      // closing with unread data would reset the connection before it reads our answer.
      lowest().expires_after(std::chrono::seconds(2));
      drain();
    }
  }

  void drain() {
    lowest().async_read_some(net::buffer(drain_), [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
      if (!ec) self->drain();
    });
  }
};

std::string describe(const tcp::endpoint& e) { return e.address().to_string() + ":" + std::to_string(e.port()); }

}  // namespace

struct QueryServer::Impl {
  std::unique_ptr<IndexPool> pool;  // before endpoint: its router borrows from it
  Endpoint endpoint;
  std::optional<net::ssl::context> tls;
  // Declared after what its handlers use, so that it is destroyed (with them) first.
  net::io_context io;
  tcp::acceptor acceptor{io};
  net::steady_timer flushTimer{io};
  std::vector<std::thread> threads;
  daemon::Liveness::Loop* liveness = nullptr;
  bool running = false;

  Impl(const config::QueryConfig& query, const std::filesystem::path& examsDir, IndexPool::Factory factory)
      : pool(std::make_unique<IndexPool>(std::move(factory))),
        endpoint{query, QueryRouter(*pool, protocol::ServiceOptions{examsDir, query.pageSize, query.maxPageSize}, query.web)},
        io(query.threads) {
    endpoint.router.setLogKeyFailures(false);
  }

  void accept() {
    acceptor.async_accept(net::make_strand(io), [this](beast::error_code ec, tcp::socket socket) {
      if (ec == net::error::operation_aborted) return;
      if (ec) {
        spdlog::warn("query: accept failed: {}", ec.message());
      } else {
        onConnection(std::move(socket));
      }
      accept();
    });
  }

  void onConnection(tcp::socket socket) {
    beast::error_code ec;
    const tcp::endpoint peer = socket.remote_endpoint(ec);
    const std::string remote = describe(peer), address = peer.address().to_string();
    const config::QueryConfig& c = endpoint.config;
    if (endpoint.connections.load() >= c.maxConnections + kBusyHeadroom) {
      endpoint.busyAnswers.record(address, BurstLog::Clock::now());
      socket.close(ec);  // beyond even the busy answers: dropped (counted with them)
      return;
    }
    std::string busy;
    int fromHost = 0;
    {
      std::lock_guard lock(endpoint.hostsMutex);
      fromHost = endpoint.perHost[address]++;
    }
    if (fromHost >= c.maxConnectionsPerHost)
      busy = "too many connections from " + address + " (max-connections-per-host " +
             std::to_string(c.maxConnectionsPerHost) + ")";
    else if (endpoint.connections.load() - endpoint.busy.load() >= c.maxConnections)
      busy = "too many connections (max-connections " + std::to_string(c.maxConnections) + ")";
    else if (endpoint.pendingHeaders.load() >= c.maxPendingHeaders)
      busy = "too many connections still sending their request (max-pending-headers " +
             std::to_string(c.maxPendingHeaders) + ")";
    socket.set_option(tcp::no_delay(true), ec);
    if (tls)
      std::make_shared<Session<TlsStream>>(endpoint, remote, address, busy, std::move(socket), *tls)->run();
    else
      std::make_shared<Session<PlainStream>>(endpoint, remote, address, busy, std::move(socket))->run();
  }

  // Once a second: the bursts that ended, one line each; and a beat of the I/O threads.
  void flushBursts() {
    flushTimer.expires_after(std::chrono::seconds(1));
    flushTimer.async_wait([this](beast::error_code ec) {
      if (ec) return;
      if (liveness) liveness->beat();
      logBursts(false);
      flushBursts();
    });
  }
  void logBursts(bool all) {
    const auto now = BurstLog::Clock::now();
    for (BurstLog* log : {&endpoint.keyFailures, &endpoint.busyAnswers}) {
      for (const std::string& line : all ? log->takeAll() : log->takeFinished(now)) spdlog::warn("query: {}", line);
    }
  }
};

QueryServer::QueryServer(const config::QueryConfig& query, const config::ArchiveConfig& archive)
    : QueryServer(query, archive.examsDir(), [archive]() -> std::unique_ptr<archive::ArchiveIndex> {
        return archive::openIndex(archive);
      }) {}

QueryServer::QueryServer(const config::QueryConfig& query, const std::filesystem::path& examsDir,
                         IndexPool::Factory factory)
    : impl_(std::make_unique<Impl>(query, examsDir, std::move(factory))) {}

QueryServer::~QueryServer() { stop(); }

void QueryServer::start() {
  Impl& s = *impl_;
  const config::QueryConfig& cfg = s.endpoint.config;
  const std::string where = "query " + cfg.bind + ":" + std::to_string(cfg.port);
  if (cfg.tls()) {
    try {
      s.tls.emplace(net::ssl::context::tls_server);
      s.tls->set_options(net::ssl::context::default_workarounds | net::ssl::context::no_sslv2 |
                         net::ssl::context::no_sslv3 | net::ssl::context::no_tlsv1 | net::ssl::context::no_tlsv1_1);
      // TLS 1.3 (preferred: OpenSSL picks the highest both speak; all its suites are AEAD
      // with forward secrecy), or TLS 1.2 with ECDHE and an AEAD cipher only: no static-RSA
      // key exchange (AES128-SHA, AES128-SHA256) and no CBC (ECDHE-RSA-AES128-SHA).
      SSL_CTX* ctx = s.tls->native_handle();
      SSL_CTX_set_min_proto_version(ctx, TLS1_2_VERSION);
      SSL_CTX_set_options(ctx, SSL_OP_CIPHER_SERVER_PREFERENCE | SSL_OP_NO_RENEGOTIATION);
      if (SSL_CTX_set_cipher_list(ctx, kTls12Ciphers) != 1) throwIo(where, "OpenSSL refuses the TLS 1.2 cipher list");
      s.tls->use_certificate_chain_file(cfg.tlsCert.string());
      s.tls->use_private_key_file(cfg.tlsKey.string(), net::ssl::context::pem);
    } catch (const boost::system::system_error& e) {
      throwIo(where, "cannot load tls-cert " + cfg.tlsCert.string() + " / tls-key " + cfg.tlsKey.string() + ": " +
                         e.code().message());
    }
  }
  beast::error_code ec;
  const net::ip::address address = net::ip::make_address(cfg.bind, ec);
  if (ec) throwBadInput(where, "bind is not a numeric address");
  const tcp::endpoint at(address, static_cast<unsigned short>(cfg.port));
  s.acceptor.open(at.protocol(), ec);
  if (!ec) s.acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) s.acceptor.bind(at, ec);
  if (!ec) s.acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) throwIo(where, "cannot listen: " + ec.message());
  s.accept();
  s.flushBursts();
  s.running = true;
  for (int i = 0; i < cfg.threads; ++i) s.threads.emplace_back([&s] { s.io.run(); });
}

void QueryServer::stop() {
  Impl& s = *impl_;
  if (!s.running) return;
  s.running = false;
  net::post(s.acceptor.get_executor(), [&s] {
    beast::error_code ec;
    s.acceptor.close(ec);
  });
  s.io.stop();
  for (std::thread& t : s.threads) t.join();
  s.threads.clear();
  s.logBursts(true);
}

int QueryServer::port() const {
  beast::error_code ec;
  return impl_->acceptor.local_endpoint(ec).port();
}

void QueryServer::enableOps(const OpsOptions& options) {
  Impl& s = *impl_;
  s.endpoint.registry = options.registry;
  s.endpoint.router.setOps(std::make_shared<OpsRoutes>(
      *s.pool, protocol::ServiceOptions{options.archive.examsDir(), s.endpoint.config.pageSize, s.endpoint.config.maxPageSize},
      options));
}

void QueryServer::setLiveness(daemon::Liveness::Loop& loop) { impl_->liveness = &loop; }

std::unique_ptr<QueryServer> startQueryServer(const config::Config& cfg, const OpsOptions* ops,
                                              daemon::Liveness::Loop* liveness) {
  if (!cfg.query.enabled) return nullptr;
  auto server = std::make_unique<QueryServer>(cfg.query, cfg.archive);
  if (ops) server->enableOps(*ops);
  if (liveness) server->setLiveness(*liveness);
  server->start();
  spdlog::info("query endpoint listening on {}://{}:{}", cfg.query.tls() ? "https" : "http", cfg.query.bind,
               server->port());
  return server;
}

}  // namespace divitor::scp
