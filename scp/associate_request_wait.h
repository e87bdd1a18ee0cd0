#pragma once
// The ARTIM timer of an accepted connection (PS3.8 9.1.5): the peer has until a deadline to
// send a whole A-ASSOCIATE-RQ PDU. Waited for by peeking at the socket on the connection's
// own thread, so that DCMTK, which reads the request blocking, is only handed a request
// that is already buffered and never waits on a silent or trickling peer.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>

namespace divitor::scp {

enum class RequestArrival {
  Complete,          // a whole A-ASSOCIATE-RQ PDU is buffered, unread
  TimedOut,          // nothing or only part of it before the deadline
  Closed,            // the peer closed or reset the connection first
  Truncated,         // the peer stopped sending (closed or half-closed) with part of a PDU sent
  NotAssociateRq,    // the first PDU is of another type
  TooLong,           // it announces more than maxBytes
  Malformed,         // a whole A-ASSOCIATE-RQ whose items do not frame (dicom::associateRequestProblem)
  Stopping,          // the server is stopping
};

const char* requestArrivalName(RequestArrival arrival);

// On the TLS port: the peer's first bytes (its ClientHello starting) before the deadline;
// Complete when there are some. TLS bytes cannot be peeked at for a whole request.
RequestArrival waitForFirstBytes(int fd, std::chrono::steady_clock::time_point deadline, const std::atomic<bool>& stopping);

// Precondition: fd is a connected stream socket. maxBytes bounds the PDU (header included);
// stopping is looked at every 200 ms at most. A whole request is checked for its framing
// before Complete is returned; when Malformed, `problem` says what is wrong.
RequestArrival waitForAssociateRequest(int fd, std::chrono::steady_clock::time_point deadline, std::uint32_t maxBytes,
                                       const std::atomic<bool>& stopping, std::string& problem);

}  // namespace divitor::scp
