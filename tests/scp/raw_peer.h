#pragma once
// A DICOM peer on a raw socket, for what no DCMTK tool does on purpose: connect and say
// nothing, ask for an association and keep the socket after the rejection or the release.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace divitor::scp::testing {

class RawPeer {
 public:
  explicit RawPeer(int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
    timeval tv{10, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~RawPeer() { ::close(fd_); }
  RawPeer(const RawPeer&) = delete;
  RawPeer& operator=(const RawPeer&) = delete;

  bool connected() const { return connected_; }
  // This end's port (the server sees it as the peer's).
  int localPort() const {
    sockaddr_in local{};
    socklen_t length = sizeof local;
    return ::getsockname(fd_, reinterpret_cast<sockaddr*>(&local), &length) == 0 ? ntohs(local.sin_port) : -1;
  }
  bool send(const std::string& bytes) {
    return ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(bytes.size());
  }
  // Half-closes: the server reads the end of what this peer sends (a FIN), and can still answer.
  void finishSending() { ::shutdown(fd_, SHUT_WR); }
  // The type of the next PDU (its body read and dropped); 0 when the connection closed or timed out.
  int receivePduType() {
    unsigned char head[6];
    if (!readExactly(head, 6)) return 0;
    std::uint32_t length = (std::uint32_t{head[2]} << 24) | (std::uint32_t{head[3]} << 16) | (std::uint32_t{head[4]} << 8) | head[5];
    std::string body(length, '\0');
    if (!readExactly(reinterpret_cast<unsigned char*>(body.data()), length)) return 0;
    return head[0];
  }
  // Reads and drops what the server sends until it closes the connection or stays silent for `quiet`.
  void drain(std::chrono::milliseconds quiet) {
    timeval tv{static_cast<long>(quiet.count() / 1000), static_cast<long>((quiet.count() % 1000) * 1000)};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    char buffer[4096];
    while (::recv(fd_, buffer, sizeof buffer, 0) > 0) {
    }
  }
  // True when the server closed the connection (reads EOF) within the timeout.
  bool closedByServerWithin(std::chrono::seconds timeout) {
    timeval tv{static_cast<long>(timeout.count()), 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    char c;
    const ssize_t got = ::recv(fd_, &c, 1, 0);
    return got == 0 || (got < 0 && errno != EAGAIN && errno != EWOULDBLOCK);
  }

  // An A-ASSOCIATE-RQ proposing one abstract syntax (Verification by default) in one
  // transfer syntax (implicit VR little endian by default), as presentation context 1.
  static std::string associateRequest(const std::string& calling, const std::string& called,
                                      const std::string& abstractSyntax = "1.2.840.10008.1.1",
                                      const std::string& transferSyntax = "1.2.840.10008.1.2") {
    const auto ae = [](std::string s) { s.resize(16, ' '); return s; };
    const auto item = [](unsigned char type, const std::string& value) {
      return std::string{static_cast<char>(type), '\0', static_cast<char>(value.size() >> 8),
                         static_cast<char>(value.size() & 0xFF)} + value;
    };
    std::string body = std::string("\x00\x01\x00\x00", 4) + ae(called) + ae(calling) + std::string(32, '\0');
    body += item(0x10, "1.2.840.10008.3.1.1.1");
    body += item(0x20, std::string("\x01\x00\x00\x00", 4) + item(0x30, abstractSyntax) + item(0x40, transferSyntax));
    body += item(0x50, item(0x51, std::string("\x00\x00\x40\x00", 4)) + item(0x52, "1.2.826.0.1.3680043.10.99"));
    return pdu(0x01, body);
  }
  static std::string releaseRequest() { return pdu(0x05, std::string(4, '\0')); }

  // On an accepted association (context 1): a C-STORE-RQ and its dataset (encoded in the
  // context's transfer syntax), sent as the peer wants, without parsing it. Returns the
  // response's status, or -1 when none came.
  int cStore(const std::string& sopClass, const std::string& sopInstance, const std::string& dataset) {
    if (!send(pdv(0x03, cStoreCommand(sopClass, sopInstance)))) return -1;
    constexpr std::size_t kFragment = 16000;
    for (std::size_t at = 0; at < dataset.size(); at += kFragment) {
      const bool last = at + kFragment >= dataset.size();
      if (!send(pdv(last ? 0x02 : 0x00, dataset.substr(at, kFragment)))) return -1;
    }
    unsigned char head[6];
    if (!readExactly(head, 6) || head[0] != 0x04) return -1;
    std::uint32_t length = (std::uint32_t{head[2]} << 24) | (std::uint32_t{head[3]} << 16) | (std::uint32_t{head[4]} << 8) | head[5];
    std::string body(length, '\0');
    if (!readExactly(reinterpret_cast<unsigned char*>(body.data()), length)) return -1;
    const std::size_t at = body.find(std::string("\0\0\0\x09\x02\0\0\0", 8));  // (0000,0900) Status, 2 bytes
    if (at == std::string::npos || at + 10 > body.size()) return -1;
    return static_cast<unsigned char>(body[at + 8]) | (static_cast<unsigned char>(body[at + 9]) << 8);
  }

  // A command set (implicit VR little endian, as every command is) of group 0000 elements
  // given as (element, value), with its (0000,0000) group length first.
  static std::string commandSet(const std::vector<std::pair<std::uint16_t, std::string>>& elements) {
    std::string command;
    for (const auto& [e, value] : elements) {
      command += std::string{'\0', '\0', static_cast<char>(e & 0xFF), static_cast<char>(e >> 8)};
      const auto n = static_cast<std::uint32_t>(value.size());
      command += std::string{static_cast<char>(n & 0xFF), static_cast<char>((n >> 8) & 0xFF), '\0', '\0'} + value;
    }
    const auto n = static_cast<std::uint32_t>(command.size());
    return std::string{'\0', '\0', '\0', '\0', 4, 0, 0, 0, static_cast<char>(n & 0xFF), static_cast<char>((n >> 8) & 0xFF),
                       static_cast<char>((n >> 16) & 0xFF), static_cast<char>(n >> 24)} + command;
  }
  static std::string us(std::uint16_t v) { return std::string{static_cast<char>(v & 0xFF), static_cast<char>(v >> 8)}; }
  static std::string ui(std::string v) {
    if (v.size() % 2) v += '\0';
    return v;
  }
  // A C-STORE-RQ: a dataset follows.
  static std::string cStoreCommand(const std::string& sopClass, const std::string& sopInstance) {
    return commandSet({{0x0002, ui(sopClass)}, {0x0100, us(0x0001)}, {0x0110, us(1)}, {0x0700, us(0)},
                       {0x0800, us(0)}, {0x1000, ui(sopInstance)}});
  }
  // A C-ECHO-RQ: no dataset.
  static std::string cEchoCommand(std::uint16_t messageId = 1) {
    return commandSet({{0x0002, ui("1.2.840.10008.1.1")}, {0x0100, us(0x0030)}, {0x0110, us(messageId)},
                       {0x0800, us(0x0101)}});
  }

  static std::string pdu(unsigned char type, const std::string& body) {
    const auto n = static_cast<std::uint32_t>(body.size());
    return std::string{static_cast<char>(type), '\0', static_cast<char>(n >> 24), static_cast<char>((n >> 16) & 0xFF),
                       static_cast<char>((n >> 8) & 0xFF), static_cast<char>(n & 0xFF)} + body;
  }
  // One P-DATA-TF with one PDV on context 1; control: bit 0 command, bit 1 last fragment.
  static std::string pdv(unsigned char control, const std::string& value) {
    const auto n = static_cast<std::uint32_t>(value.size() + 2);
    return pdu(0x04, std::string{static_cast<char>(n >> 24), static_cast<char>((n >> 16) & 0xFF),
                                 static_cast<char>((n >> 8) & 0xFF), static_cast<char>(n & 0xFF), 1,
                                 static_cast<char>(control)} + value);
  }

 private:
  bool readExactly(unsigned char* out, std::size_t n) {
    std::size_t got = 0;
    while (got < n) {
      const ssize_t r = ::recv(fd_, out + got, n - got, 0);
      if (r <= 0) return false;
      got += static_cast<std::size_t>(r);
    }
    return true;
  }

  int fd_ = -1;
  bool connected_ = false;
};

}  // namespace divitor::scp::testing
