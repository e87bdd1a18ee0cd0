#include "scp/associate_request_wait.h"

#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <string>
#include <utility>
#include <vector>

namespace divitor::scp {

namespace {

std::uint32_t be16(std::span<const unsigned char> b, std::size_t at) { return (std::uint32_t{b[at]} << 8) | b[at + 1]; }

std::string where(const char* what, std::size_t offset) { return std::string(what) + " at byte " + std::to_string(offset); }

// Items of a 1-byte type, a reserved byte and a 2-byte big endian length, tiling [begin, end)
// of the PDU exactly; each one's value handed to check (its type, value offset, value length).
template <typename Check>
std::optional<std::string> tile(std::span<const unsigned char> pdu, std::size_t begin, std::size_t end, const char* what,
                                Check&& check) {
  std::size_t at = begin;
  while (at < end) {
    if (end - at < 4) return where((std::string(what) + ": an item header cut short").c_str(), at);
    const std::size_t length = be16(pdu, at + 2);
    if (length > end - at - 4) {
      return where((std::string(what) + ": item 0x" + "0123456789ABCDEF"[pdu[at] >> 4] + "0123456789ABCDEF"[pdu[at] & 15] +
                    " of length " + std::to_string(length) + " runs past its container").c_str(), at);
    }
    if (auto wrong = check(pdu[at], at + 4, length)) return wrong;
    at += 4 + length;
  }
  return std::nullopt;
}

// A value of 2-byte-length-prefixed fields, then fixed bytes: fills exactly its length.
bool prefixedFieldsFill(std::span<const unsigned char> pdu, std::size_t value, std::size_t length, int fields,
                        std::size_t fixedAfter) {
  std::size_t at = 0;
  for (int f = 0; f < fields; ++f) {
    if (length - at < 2) return false;
    const std::size_t n = be16(pdu, value + at);
    if (n > length - at - 2) return false;
    at += 2 + n;
  }
  return length - at == fixedAfter;
}

std::optional<std::string> userInformationDefect(std::span<const unsigned char> pdu, unsigned type, std::size_t value,
                                                 std::size_t length) {
  bool fits = true;
  switch (type) {
    case 0x51: fits = length == 4; break;                                           // maximum length
    case 0x53: fits = length == 4; break;                                           // asynchronous operations window
    case 0x54: fits = prefixedFieldsFill(pdu, value, length, 1, 2); break;          // role selection: UID, 2 roles
    case 0x56: fits = length >= 2 && be16(pdu, value) + 2 <= length; break;         // SOP class extended: UID, info
    case 0x57: fits = prefixedFieldsFill(pdu, value, length, 3, 0); break;         // common extended: SOP, service, related
    case 0x58: {                                                                    // user identity: type, response, 2 fields
      if (length < 2) fits = false;
      else fits = prefixedFieldsFill(pdu, value + 2, length - 2, 2, 0);
      break;
    }
    default: break;  // implementation class UID and version name (0x52, 0x55) and others: any length
  }
  if (fits) return std::nullopt;
  return where((std::string("user information sub-item 0x") + "0123456789ABCDEF"[type >> 4] + "0123456789ABCDEF"[type & 15] +
                " of length " + std::to_string(length) + ": its fields do not fill it").c_str(), value - 4);
}

}  // namespace

std::optional<std::string> associateRequestDefect(std::span<const unsigned char> pdu) {
  constexpr std::size_t kFixed = 6 + 68;  // the PDU header, then version, reserved, AE titles, reserved
  if (pdu.size() < kFixed) return "shorter than the fixed fields of an A-ASSOCIATE-RQ (" + std::to_string(pdu.size()) + " bytes)";
  // The AE titles: 16 characters of ISO 646 without control characters or backslash, not
  // all spaces (PS3.8 9.3.2, PS3.5 AE).
  for (const auto& [offset, name] : {std::pair<std::size_t, const char*>{10, "called"}, {26, "calling"}}) {
    bool blank = true;
    for (std::size_t i = offset; i < offset + 16; ++i) {
      if (pdu[i] < 0x20 || pdu[i] > 0x7E || pdu[i] == '\\')
        return where((std::string("the ") + name + " AE title holds byte 0x" + "0123456789ABCDEF"[pdu[i] >> 4] +
                      "0123456789ABCDEF"[pdu[i] & 15]).c_str(), i);
      if (pdu[i] != ' ') blank = false;
    }
    if (blank) return where((std::string("the ") + name + " AE title is all spaces").c_str(), offset);
  }
  int applicationContexts = 0, userInformation = 0;
  const auto uidLength = [](const char* what, std::size_t value, std::size_t length) -> std::optional<std::string> {
    if (length >= 1 && length <= 64) return std::nullopt;
    return where((std::string(what) + " of " + std::to_string(length) + " characters (1 to 64)").c_str(), value - 4);
  };
  std::optional<std::string> wrong =
      tile(pdu, kFixed, pdu.size(), "A-ASSOCIATE-RQ", [&](unsigned type, std::size_t value, std::size_t length)
                                                          -> std::optional<std::string> {
        switch (type) {
          case 0x10:
            ++applicationContexts;
            return uidLength("an application context name", value, length);
          case 0x20: {
            if (length < 4) return where("presentation context item shorter than its 4 fixed bytes", value - 4);
            // One abstract syntax, then one or more transfer syntaxes (PS3.8 9.3.2.2).
            int seen = 0;
            std::optional<std::string> inner = tile(pdu, value + 4, value + length, "presentation context",
                                                    [&](unsigned sub, std::size_t v, std::size_t n) -> std::optional<std::string> {
              if ((seen == 0 && sub != 0x30) || (seen > 0 && sub != 0x40)) {
                return where("presentation context: a sub-item other than one abstract syntax then transfer syntaxes", v - 4);
              }
              ++seen;
              return uidLength(sub == 0x30 ? "an abstract syntax" : "a transfer syntax", v, n);
            });
            if (!inner && seen < 2) return where("presentation context without a transfer syntax", value - 4);
            return inner;
          }
          case 0x50:
            ++userInformation;
            return tile(pdu, value, value + length, "user information", [&](unsigned sub, std::size_t v, std::size_t n) {
              return userInformationDefect(pdu, sub, v, n);
            });
          default:
            return where("an item of a type an A-ASSOCIATE-RQ does not have", value - 4);
        }
      });
  if (wrong) return wrong;
  if (applicationContexts > 1 || userInformation > 1) {
    return std::to_string(applicationContexts) + " application context and " + std::to_string(userInformation) +
           " user information items (at most one each)";
  }
  return std::nullopt;
}

const char* requestArrivalName(RequestArrival arrival) {
  switch (arrival) {
    case RequestArrival::Complete: return "complete";
    case RequestArrival::TimedOut: return "no whole A-ASSOCIATE-RQ before the ARTIM timeout";
    case RequestArrival::Closed: return "closed by the peer before an A-ASSOCIATE-RQ";
    case RequestArrival::Truncated: return "the peer stopped sending in the middle of its A-ASSOCIATE-RQ";
    case RequestArrival::NotAssociateRq: return "not an A-ASSOCIATE-RQ";
    case RequestArrival::TooLong: return "an A-ASSOCIATE-RQ longer than accepted";
    case RequestArrival::Malformed: return "a malformed A-ASSOCIATE-RQ";
    case RequestArrival::Stopping: return "the server is stopping";
  }
  return "?";
}

RequestArrival waitForFirstBytes(int fd, std::chrono::steady_clock::time_point deadline, const std::atomic<bool>& stopping) {
  for (;;) {
    unsigned char byte = 0;
    const ssize_t got = ::recv(fd, &byte, 1, MSG_PEEK | MSG_DONTWAIT);
    if (got == 1) return RequestArrival::Complete;
    if (got == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) return RequestArrival::Closed;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return RequestArrival::TimedOut;
    if (stopping.load()) return RequestArrival::Stopping;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 200))) < 0 && errno != EINTR)
      return RequestArrival::Closed;
  }
}

RequestArrival waitForAssociateRequest(int fd, std::chrono::steady_clock::time_point deadline, std::uint32_t maxBytes,
                                       const std::atomic<bool>& stopping, std::string* defect) {
  std::vector<unsigned char> buf(6);
  std::size_t want = 6;  // the PDU header first (type, reserved, 4-byte big endian length), then all of it
  bool header = false;
  // Set once poll saw the peer's end of sending (FIN or reset): every byte it sent is then
  // buffered, so a PDU still incomplete at the next peek never completes. Without this,
  // poll reports the socket readable at once on every turn and the wait spins until the deadline.
  bool peerFinished = false;
  for (;;) {
    const ssize_t got = ::recv(fd, buf.data(), want, MSG_PEEK | MSG_DONTWAIT);
    if (got == 0) return RequestArrival::Closed;
    if (got < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return RequestArrival::Closed;
    if (!header && got >= 6) {
      if (buf[0] != 0x01) return RequestArrival::NotAssociateRq;
      const std::uint64_t length = (std::uint64_t{buf[2]} << 24) | (std::uint64_t{buf[3]} << 16) |
                                   (std::uint64_t{buf[4]} << 8) | std::uint64_t{buf[5]};
      if (length + 6 > maxBytes) return RequestArrival::TooLong;
      want = static_cast<std::size_t>(length) + 6;
      buf.resize(want);
      header = true;
      continue;
    }
    if (header && got > 0 && static_cast<std::size_t>(got) == want) {
      const std::optional<std::string> wrong = associateRequestDefect(buf);
      if (!wrong) return RequestArrival::Complete;
      if (defect) *defect = *wrong;
      return RequestArrival::Malformed;
    }
    if (peerFinished) return got > 0 ? RequestArrival::Truncated : RequestArrival::Closed;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return RequestArrival::TimedOut;
    if (stopping.load()) return RequestArrival::Stopping;
    // Readable wakes on new bytes; more bytes already peeked do not, so a partial PDU is re-polled every 50 ms.
    pollfd p{fd, POLLIN | POLLRDHUP, 0};
    const int timeout = static_cast<int>(std::min<long long>(left.count(), got > 0 ? 50 : 200));
    const int ready = ::poll(&p, 1, timeout);
    if (ready < 0 && errno != EINTR) return RequestArrival::Closed;
    if (ready > 0 && (p.revents & (POLLRDHUP | POLLHUP | POLLERR)) != 0) peerFinished = true;
  }
}

}  // namespace divitor::scp
