#pragma once
// The ARTIM timer of an accepted connection (PS3.8 9.1.5): the peer has until a deadline to
// send a whole A-ASSOCIATE-RQ PDU. Waited for by peeking at the socket on the connection's
// own thread, so that DCMTK, which reads the request blocking, is only handed a request
// that is already buffered and never waits on a silent or trickling peer.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

namespace divitor::scp {

enum class RequestArrival {
  Complete,          // a whole A-ASSOCIATE-RQ PDU is buffered, unread
  TimedOut,          // nothing or only part of it before the deadline
  Closed,            // the peer closed or reset the connection first
  Truncated,         // the peer stopped sending (closed or half-closed) with part of a PDU sent
  NotAssociateRq,    // the first PDU is of another type
  TooLong,           // it announces more than maxBytes
  Malformed,         // a whole A-ASSOCIATE-RQ whose items do not nest (associateRequestDefect)
  Stopping,          // the server is stopping
};

const char* requestArrivalName(RequestArrival arrival);

// On the TLS port: the peer's first bytes (its ClientHello starting) before the deadline;
// Complete when there are some. TLS bytes cannot be peeked at for a whole request.
RequestArrival waitForFirstBytes(int fd, std::chrono::steady_clock::time_point deadline, const std::atomic<bool>& stopping);

// Precondition: fd is a connected stream socket. maxBytes bounds the PDU (header included);
// stopping is looked at every 200 ms at most. Malformed: defect (when given) says why.
RequestArrival waitForAssociateRequest(int fd, std::chrono::steady_clock::time_point deadline, std::uint32_t maxBytes,
                                       const std::atomic<bool>& stopping, std::string* defect = nullptr);

// Why a whole A-ASSOCIATE-RQ PDU (header included) cannot be handed to DCMTK, or nothing:
// both AE titles printable ISO 646 without backslash and not all spaces; its variable items (PS3.8 9.3.2) must tile the PDU exactly and be at most one application
// context, presentation contexts and at most one user information item; each
// presentation context (past its 4 fixed bytes) one abstract syntax then one or more
// transfer syntaxes, tiling it exactly, each name 1 to 64 characters; the user information
// sub-items must tile their item, and those whose layout PS3.7 D.3.3 fixes (maximum length,
// asynchronous operations, role selection, SOP class extended and common extended
// negotiation, user identity) fill their own length exactly. DCMTK 3.6.7 refuses such
// requests too, but leaks the lists it built so far when it does (found by the session
// fuzzer), so that a peer repeating one would grow the server by every attempt.
std::optional<std::string> associateRequestDefect(std::span<const unsigned char> pdu);

}  // namespace divitor::scp
