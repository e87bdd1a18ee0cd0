#pragma once
// The query endpoint's client side for `divitor query` and `divitor pull`: a small
// synchronous HTTP/1.1 client (Beast), https:// through OpenSSL with certificate and
// host name verification (--cacert FILE for a private CA, --insecure to skip it).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cli/args.h"
#include "core/protocol/messages.h"

namespace divitor::cli {

struct ServerUrl {
  bool tls = false;
  std::string host, port;
  std::string basePath;  // without a trailing '/', usually empty
};
// http://HOST[:PORT][/PATH] or https://...; throws Usage naming the URL.
ServerUrl parseServerUrl(std::string_view url);

struct TlsOptions {
  std::string caFile;     // empty: the system's trusted CAs
  bool insecure = false;  // no certificate verification
};

// Where a download's body goes: begin() once with the status (200 or 206) and the
// Content-Range, then write() for every chunk.
struct DownloadSink {
  std::function<void(int status, const std::string& contentRange)> begin;
  std::function<void(const char* data, std::size_t size)> write;
};

struct HttpResult {
  int status = 0;
  std::string body;
  std::string contentRange;  // Content-Range of a 206
};

class HttpClient {
 public:
  HttpClient(ServerUrl server, TlsOptions tls, std::string apiKey);

  // POST the XML to basePath + /v1/xml. Throws Io for network and TLS failures.
  HttpResult postXml(const std::string& xml);
  // GET path (below basePath), streaming the body to `sink` when the answer is 200 or 206
  // (other answers' bodies are returned in the result). rangeFrom: send "Range: bytes=N-".
  // bytesPerSecond > 0 paces the download. Throws Io (also when the connection breaks
  // in the middle: what was written to the sink stays written).
  HttpResult download(const std::string& path, std::optional<std::uint64_t> rangeFrom, const DownloadSink& sink,
                      std::uint64_t bytesPerSecond = 0);

 private:
  ServerUrl server_;
  TlsOptions tls_;
  std::string apiKey_;

  HttpResult perform(int verb, const std::string& path, const std::string& body, std::optional<std::uint64_t> rangeFrom,
                     const DownloadSink* sink, std::uint64_t bytesPerSecond);
};

// The options every client verb shares: --server URL, --key KEY (or the environment
// variable DIVITOR_API_KEY), --cacert FILE, --insecure.
inline const char* kClientOptionsUsage =
    "  --server URL     http://HOST:PORT or https://HOST:PORT of the lab's divitor-scp\n"
    "  --key KEY        the clinic's API key (default: environment variable DIVITOR_API_KEY)\n"
    "  --cacert FILE    trust this CA (PEM) for https, e.g. the lab's own certificate\n"
    "  --insecure       https without verifying the certificate (tests only)\n";
HttpClient clientFromArgs(const Args& args);

// Sends one request; returns the response, or throws BadInput "SERVER: CODE: message" when
// the server answered with an <error> (or not with a protocol document).
protocol::Response sendRequest(HttpClient& client, const protocol::Request& request);

// "%2F"-style encoding of one path segment: everything outside [A-Za-z0-9._~-] except '/'.
std::string encodePath(std::string_view path);

}  // namespace divitor::cli
