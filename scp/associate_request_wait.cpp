#include "scp/associate_request_wait.h"

#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <string>
#include <vector>

#include "core/dicom/associate_request.h"

namespace divitor::scp {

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
                                       const std::atomic<bool>& stopping, std::string& problem) {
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
      problem = dicom::associateRequestProblem(buf);
      return problem.empty() ? RequestArrival::Complete : RequestArrival::Malformed;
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
