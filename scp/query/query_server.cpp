#include "scp/query/query_server.h"

#include <spdlog/spdlog.h>

#include <array>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>

#include "core/archive/sqlite_index.h"
#include "core/error/error.h"
#include "scp/query/file_range_body.h"

namespace divitor::scp {

namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = net::ip::tcp;
using protocol::ErrorCode;

using PlainStream = beast::tcp_stream;

std::string_view view(beast::string_view s) { return {s.data(), s.size()}; }
using TlsStream = beast::ssl_stream<beast::tcp_stream>;

// What every connection shares.
struct Endpoint {
  config::QueryConfig config;
  QueryRouter router;
  std::atomic<int> connections{0};
};

template <class Stream>
class Session : public std::enable_shared_from_this<Session<Stream>> {
 public:
  static constexpr bool kTls = std::is_same_v<Stream, TlsStream>;

  template <class... StreamArgs>
  Session(Endpoint& endpoint, std::string remote, StreamArgs&&... args)
      : stream_(std::forward<StreamArgs>(args)...), endpoint_(endpoint), remote_(std::move(remote)) {
    ++endpoint_.connections;
  }
  ~Session() { --endpoint_.connections; }

  void run() {
    if constexpr (kTls) {
      lowest().expires_after(endpoint_.config.requestTimeout);
      stream_.async_handshake(net::ssl::stream_base::server,
                              [self = this->shared_from_this()](beast::error_code ec) {
                                if (ec) return self->logCut("TLS handshake", ec);
                                self->readRequest();
                              });
    } else {
      readRequest();
    }
  }

 private:
  Stream stream_;
  Endpoint& endpoint_;
  std::string remote_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::optional<http::response<http::empty_body>> continue_;
  std::optional<http::response<http::string_body>> textResponse_;
  std::optional<http::response_serializer<http::string_body>> textSerializer_;
  std::optional<http::response<FileRangeBody>> fileResponse_;
  std::optional<http::response_serializer<FileRangeBody>> fileSerializer_;
  bool closeAfterReply_ = false;
  std::array<char, 4096> drain_{};

  beast::tcp_stream& lowest() { return beast::get_lowest_layer(stream_); }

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
    http::async_read_header(stream_, buffer_, *parser_,
                            [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
                              self->onHeader(ec);
                            });
  }

  void onHeader(beast::error_code ec) {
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
    r.remote = remote_;
    r.body = request.body();
    closeAfterReply_ = !request.keep_alive();
    send(endpoint_.router.route(r), request.version());
  }

  template <class Message>
  void setHeaders(Message& message, const HttpReply& reply) {
    message.set(http::field::server, "divitor-scp");
    message.set(http::field::content_type, reply.contentType);
    for (const auto& [name, value] : reply.headers) message.set(name, value);
    message.keep_alive(!closeAfterReply_);
  }

  void send(const HttpReply& reply, unsigned version) {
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
    textResponse_.emplace(static_cast<http::status>(reply.status), version);
    setHeaders(*textResponse_, reply);
    if (reply.file) {  // HEAD of an artifact
      textResponse_->content_length(reply.file->length);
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
  std::vector<std::thread> threads;
  bool running = false;

  Impl(const config::QueryConfig& query, const std::filesystem::path& examsDir, IndexPool::Factory factory)
      : pool(std::make_unique<IndexPool>(std::move(factory))),
        endpoint{query, QueryRouter(*pool, protocol::ServiceOptions{examsDir, query.pageSize, query.maxPageSize})},
        io(query.threads) {}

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
    const std::string remote = describe(socket.remote_endpoint(ec));
    if (endpoint.connections.load() >= endpoint.config.maxConnections) {
      spdlog::warn("query: refused connection from {}: {} connections already open", remote,
                   endpoint.config.maxConnections);
      socket.close(ec);
      return;
    }
    socket.set_option(tcp::no_delay(true), ec);
    if (tls)
      std::make_shared<Session<TlsStream>>(endpoint, remote, std::move(socket), *tls)->run();
    else
      std::make_shared<Session<PlainStream>>(endpoint, remote, std::move(socket))->run();
  }
};

QueryServer::QueryServer(const config::QueryConfig& query, const config::ArchiveConfig& archive)
    : QueryServer(query, archive.examsDir(), [path = archive.indexPath()]() -> std::unique_ptr<archive::ArchiveIndex> {
        return std::make_unique<archive::SqliteIndex>(path);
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
}

int QueryServer::port() const {
  beast::error_code ec;
  return impl_->acceptor.local_endpoint(ec).port();
}

std::unique_ptr<QueryServer> startQueryServer(const config::Config& cfg) {
  if (!cfg.query.enabled) return nullptr;
  auto server = std::make_unique<QueryServer>(cfg.query, cfg.archive);
  server->start();
  spdlog::info("query endpoint listening on {}://{}:{}", cfg.query.tls() ? "https" : "http", cfg.query.bind,
               server->port());
  return server;
}

}  // namespace divitor::scp
