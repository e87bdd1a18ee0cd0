#include "cli/http_client.h"

#include <chrono>
#include <limits>
#include <thread>

#include <openssl/ssl.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>

#include "core/error/error.h"
#include "core/protocol/request_xml.h"
#include "core/protocol/response_xml.h"

namespace divitor::cli {

namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = net::ip::tcp;

std::string where(const ServerUrl& s) { return std::string(s.tls ? "https://" : "http://") + s.host + ":" + s.port; }

// One request/response exchange over a freshly connected stream (plain or TLS).
template <class Stream>
HttpResult exchange(Stream& stream, http::request<http::string_body>& request,
                    const DownloadSink* sink, std::uint64_t bytesPerSecond) {
  http::write(stream, request);
  beast::flat_buffer buffer;
  http::response_parser<http::buffer_body> parser;
  parser.body_limit(std::numeric_limits<std::uint64_t>::max());
  http::read_header(stream, buffer, parser);
  HttpResult result;
  result.status = static_cast<int>(parser.get().result_int());
  result.contentRange = std::string(parser.get()[http::field::content_range]);
  const bool streamed = sink && (result.status == 200 || result.status == 206);
  if (streamed) sink->begin(result.status, result.contentRange);
  std::vector<char> chunk(65536);
  const auto start = std::chrono::steady_clock::now();
  std::uint64_t received = 0;
  while (!parser.is_done()) {
    parser.get().body().data = chunk.data();
    parser.get().body().size = chunk.size();
    beast::error_code ec;
    http::read(stream, buffer, parser, ec);
    if (ec && ec != http::error::need_buffer) throw beast::system_error(ec);
    const std::size_t n = chunk.size() - parser.get().body().size;
    if (streamed) {
      sink->write(chunk.data(), n);
    } else if (result.body.size() < (16u << 20)) {
      result.body.append(chunk.data(), n);
    }
    received += n;
    if (bytesPerSecond > 0) {  // pace: sleep until `received` bytes are due
      const auto due = start + std::chrono::microseconds(received * 1000000 / bytesPerSecond);
      std::this_thread::sleep_until(due);
    }
  }
  return result;
}

}  // namespace

ServerUrl parseServerUrl(std::string_view url) {
  ServerUrl s;
  std::string_view rest;
  if (url.substr(0, 7) == "http://") {
    rest = url.substr(7);
  } else if (url.substr(0, 8) == "https://") {
    s.tls = true;
    rest = url.substr(8);
  } else {
    throwUsage("--server " + std::string(url) + ": expected http://HOST[:PORT] or https://HOST[:PORT]");
  }
  const std::size_t slash = rest.find('/');
  std::string_view authority = rest.substr(0, slash);
  if (slash != std::string_view::npos) s.basePath = std::string(rest.substr(slash));
  while (!s.basePath.empty() && s.basePath.back() == '/') s.basePath.pop_back();
  if (!authority.empty() && authority.front() == '[') {  // [IPv6]:port
    const std::size_t close = authority.find(']');
    if (close == std::string_view::npos) throwUsage("--server " + std::string(url) + ": unclosed [");
    s.host = std::string(authority.substr(1, close - 1));
    authority.remove_prefix(close + 1);
    if (!authority.empty() && authority.front() == ':') s.port = std::string(authority.substr(1));
  } else {
    const std::size_t colon = authority.rfind(':');
    s.host = std::string(authority.substr(0, colon));
    if (colon != std::string_view::npos) s.port = std::string(authority.substr(colon + 1));
  }
  if (s.host.empty()) throwUsage("--server " + std::string(url) + ": no host");
  if (s.port.empty()) s.port = s.tls ? "443" : "80";
  return s;
}

std::string encodePath(std::string_view path) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (char c : path) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u) || c == '.' || c == '_' || c == '~' || c == '-' || c == '/') {
      out += c;
    } else {
      out += '%';
      out += hex[u >> 4];
      out += hex[u & 15];
    }
  }
  return out;
}

HttpClient::HttpClient(ServerUrl server, TlsOptions tls, std::string apiKey)
    : server_(std::move(server)), tls_(std::move(tls)), apiKey_(std::move(apiKey)) {}

HttpResult HttpClient::postXml(const std::string& xml) {
  return perform(static_cast<int>(http::verb::post), "/v1/xml", xml, std::nullopt, nullptr, 0);
}

HttpResult HttpClient::download(const std::string& path, std::optional<std::uint64_t> rangeFrom,
                                const DownloadSink& sink, std::uint64_t bytesPerSecond) {
  return perform(static_cast<int>(http::verb::get), path, {}, rangeFrom, &sink, bytesPerSecond);
}

HttpResult HttpClient::perform(int verb, const std::string& path, const std::string& body,
                               std::optional<std::uint64_t> rangeFrom,
                               const DownloadSink* sink, std::uint64_t bytesPerSecond) {
  http::request<http::string_body> request(static_cast<http::verb>(verb), server_.basePath + encodePath(path), 11);
  request.set(http::field::host, server_.host);
  request.set(http::field::user_agent, "divitor");
  request.set(http::field::authorization, "Bearer " + apiKey_);
  if (rangeFrom) request.set(http::field::range, "bytes=" + std::to_string(*rangeFrom) + "-");
  if (verb == static_cast<int>(http::verb::post)) {
    request.set(http::field::content_type, "application/xml");
    request.body() = body;
  }
  request.keep_alive(false);
  request.prepare_payload();
  try {
    net::io_context io;
    tcp::resolver resolver(io);
    const auto endpoints = resolver.resolve(server_.host, server_.port);
    if (!server_.tls) {
      beast::tcp_stream stream(io);
      stream.connect(endpoints);
      HttpResult result = exchange(stream, request, sink, bytesPerSecond);
      beast::error_code ignored;
      stream.socket().shutdown(tcp::socket::shutdown_both, ignored);
      return result;
    }
    net::ssl::context context(net::ssl::context::tls_client);
    if (tls_.insecure) {
      context.set_verify_mode(net::ssl::verify_none);
    } else {
      context.set_verify_mode(net::ssl::verify_peer);
      if (tls_.caFile.empty())
        context.set_default_verify_paths();
      else
        context.load_verify_file(tls_.caFile);
    }
    beast::ssl_stream<beast::tcp_stream> stream(io, context);
    // SNI and host name (or IP address) verification by OpenSSL.
    if (!SSL_set_tlsext_host_name(stream.native_handle(), server_.host.c_str()))
      throwIo(where(server_), "cannot set the TLS server name");
    if (!tls_.insecure && !SSL_set1_host(stream.native_handle(), server_.host.c_str()))
      throwIo(where(server_), "cannot set the expected TLS host name");
    beast::get_lowest_layer(stream).connect(endpoints);
    stream.handshake(net::ssl::stream_base::client);
    HttpResult result = exchange(stream, request, sink, bytesPerSecond);
    beast::error_code ignored;
    stream.shutdown(ignored);
    return result;
  } catch (const beast::system_error& e) {
    errno = 0;
    throwIo(where(server_), e.code().message());
  }
}

HttpClient clientFromArgs(const Args& args) {
  ServerUrl server = parseServerUrl(args.required("server"));
  std::string key;
  if (auto k = args.value("key")) {
    key = *k;
  } else if (const char* env = std::getenv("DIVITOR_API_KEY")) {
    key = env;
  }
  if (key.empty()) throwUsage("--key KEY (or DIVITOR_API_KEY) is required");
  TlsOptions tls;
  tls.caFile = args.value("cacert").value_or("");
  tls.insecure = args.has("insecure");
  return HttpClient(std::move(server), std::move(tls), std::move(key));
}

protocol::Response sendRequest(HttpClient& client, const protocol::Request& request) {
  const HttpResult result = client.postXml(protocol::requestXml(request));
  const std::string from = "server (HTTP " + std::to_string(result.status) + ")";
  protocol::Response response;
  try {
    response = protocol::parseResponse(result.body, from);
  } catch (const Error&) {
    throwBadInput(from, "the answer is not a DIVITOR protocol response");
  }
  if (const auto* e = std::get_if<protocol::ErrorResponse>(&response))
    throwBadInput(from, std::string(protocol::errorCodeName(e->code)) + ": " + e->message);
  return response;
}

}  // namespace divitor::cli
