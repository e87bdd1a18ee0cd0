// The query endpoint under attack: slow connections from one address, a burst of
// wrong keys, unknown transfer codings, weak TLS suites. The real divitor-scp, curl and
// openssl s_client, and raw sockets for the slow clients.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "core/protocol/request_xml.h"
#include "tests/query/live_archive.h"

namespace divitor::testing {
namespace {

// A connected socket from `source` (any address of 127/8 is this machine), or -1.
int connectFrom(const char* source, int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in from{};
  from.sin_family = AF_INET;
  ::inet_pton(AF_INET, source, &from.sin_addr);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&from), sizeof from) != 0 ||
      ::connect(fd, reinterpret_cast<sockaddr*>(&to), sizeof to) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// What the server sent within the timeout (until it closed or stopped sending).
std::string readAnswer(int fd, std::chrono::milliseconds timeout) {
  std::string out;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    char buf[1024];
    const ssize_t got = ::recv(fd, buf, sizeof buf, 0);
    if (got <= 0) break;
    out.append(buf, static_cast<std::size_t>(got));
  }
  return out;
}

std::string rawRequest(int port, const std::string& request) {
  const int fd = connectFrom("127.0.0.1", port);
  if (fd < 0) return {};
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string answer = readAnswer(fd, std::chrono::milliseconds(3000));
  ::close(fd);
  return answer;
}

std::size_t countLines(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

const std::string kQuery = protocol::requestXml(protocol::QueryExamsRequest{});

TEST(QueryAttack, ThreeHundredSlowConnectionsFromOneAddressDoNotStopAnotherClient) {
  LiveArchive live;
  const std::string key = live.addKey("clinic-a");
  live.start();
  // 300 connections from 127.0.0.2, each stopping half-way through its header.
  std::vector<int> slow;
  for (int i = 0; i < 300; ++i) {
    const int fd = connectFrom("127.0.0.2", live.port());
    ASSERT_GE(fd, 0) << "connection " << i;
    const std::string partial = "POST /v1/xml HTTP/1.1\r\nHost: x\r\n";
    ::send(fd, partial.data(), partial.size(), MSG_NOSIGNAL);
    slow.push_back(fd);
  }
  // Another client (127.0.0.1) is served while they hang (before: 9 of 14 such requests failed).
  for (int i = 0; i < 5; ++i) EXPECT_EQ(live.post(key, kQuery).status, 200) << "request " << i;
  // Those beyond the per-address limit were answered 503, not dropped.
  const std::string last = readAnswer(slow.back(), std::chrono::milliseconds(2000));
  EXPECT_EQ(last.rfind("HTTP/1.1 503", 0), 0u) << last;
  for (int fd : slow) ::close(fd);
  // One line for the burst of 503s, with its count.
  const auto logged = [&] { return readFile(live.log()).find("connections answered 503 (busy) from 127.0.0.2") != std::string::npos; };
  for (int i = 0; i < 100 && !logged(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_TRUE(logged()) << readFile(live.log());
  EXPECT_EQ(countLines(readFile(live.log()), "answered 503 (busy) from 127.0.0.2"), 1u) << readFile(live.log());
}

TEST(QueryAttack, ABurstOfWrongKeysIsSlowedAndLoggedOnceWithACount) {
  LiveArchive live;
  const std::string key = live.addKey("clinic-a");
  live.start();
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < 8; ++i) EXPECT_EQ(live.post("0123456789abcdef", kQuery).status, 401);
  // Held back longer for each failure of the burst (0, 0.1, 0.2 ... 2 s): at least 3 s for 8.
  EXPECT_GE(std::chrono::steady_clock::now() - start, std::chrono::seconds(3));
  const std::string line = "8 requests with a missing or wrong API key (answered 401, slowed) from 127.0.0.1";
  const auto logged = [&] { return readFile(live.log()).find(line) != std::string::npos; };
  for (int i = 0; i < 100 && !logged(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_TRUE(logged()) << readFile(live.log());
  const std::string log = readFile(live.log());
  EXPECT_EQ(countLines(log, "missing or wrong API key"), 1u) << log;
  EXPECT_EQ(countLines(log, "unknown or revoked API key"), 0u) << log;  // before: one line per attempt
  EXPECT_EQ(live.post(key, kQuery).status, 200);  // the right key is not slowed
}

TEST(QueryAttack, UnknownTransferCodingsAreRefused) {
  LiveArchive live;
  live.start();
  const std::string xchunked = rawRequest(live.port(),
                                          "POST /v1/xml HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: xchunked\r\n"
                                          "Content-Length: 5\r\n\r\nhello");
  EXPECT_EQ(xchunked.rfind("HTTP/1.1 501", 0), 0u) << xchunked;
  const std::string both = rawRequest(live.port(),
                                      "POST /v1/xml HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n"
                                      "Content-Length: 5\r\n\r\n5\r\nhello\r\n0\r\n\r\n");
  EXPECT_EQ(both.rfind("HTTP/1.1 400", 0), 0u) << both;
  EXPECT_NE(readFile(live.log()).find("Transfer-Encoding 'xchunked' is not supported"), std::string::npos);
}

TEST(QueryAttack, TlsOffersOnlyForwardSecretAeadSuitesAndPrefersTls13) {
  TempDir certs("divitor-tls");
  const RunResult made = run({"openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1", "-subj",
                              "/CN=127.0.0.1", "-keyout", (certs / "key.pem").string(), "-out",
                              (certs / "cert.pem").string()});
  ASSERT_EQ(made.exitCode, 0) << made.err;
  LiveArchive live("tls-cert=\"" + (certs / "cert.pem").string() + "\" tls-key=\"" + (certs / "key.pem").string() + "\"");
  live.start();
  const auto handshake = [&](std::vector<std::string> options) {
    std::vector<std::string> argv{"openssl", "s_client", "-connect", "127.0.0.1:" + std::to_string(live.port())};
    argv.insert(argv.end(), options.begin(), options.end());
    // s_client reads stdin: sh gives it an empty one, so it ends after the handshake.
    std::string command;
    for (const std::string& a : argv) command += "'" + a + "' ";
    return run({"sh", "-c", command + "</dev/null"}, std::chrono::seconds(20));
  };
  for (const char* weak : {"AES128-SHA", "AES128-SHA256", "ECDHE-RSA-AES128-SHA"}) {
    const RunResult r = handshake({"-tls1_2", "-cipher", weak});
    EXPECT_NE(r.exitCode, 0) << weak << "\n" << r.out;
    EXPECT_EQ(r.out.find(std::string("Cipher is ") + weak), std::string::npos) << weak << "\n" << r.out;
  }
  const RunResult aead = handshake({"-tls1_2", "-cipher", "ECDHE-RSA-AES128-GCM-SHA256"});
  EXPECT_EQ(aead.exitCode, 0) << aead.out << aead.err;
  EXPECT_NE(aead.out.find("Cipher is ECDHE-RSA-AES128-GCM-SHA256"), std::string::npos) << aead.out;
  const RunResult preferred = handshake({});
  EXPECT_NE(preferred.out.find("TLSv1.3"), std::string::npos) << preferred.out;
  const RunResult old = handshake({"-tls1_1"});
  EXPECT_NE(old.exitCode, 0) << old.out;
}

}  // namespace
}  // namespace divitor::testing
