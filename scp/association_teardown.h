#pragma once
// The end of an association that has said its last PDU (a release acknowledged, a
// rejection, an abort): DCMTK's ASC_dropSCPAssociation then waits up to 180 s for the peer
// to close its socket. Here the peer gets a short grace to close, then the socket is shut
// down on our side, which ends that wait at once: a peer that holds its socket holds
// nothing of ours beyond the grace.
#include <chrono>

namespace divitor::scp {

constexpr std::chrono::milliseconds kTeardownGrace{2000};

// fd: the association's socket, not yet closed by DCMTK (its drop closes it); -1 is a no-op.
void closeAfterGrace(int fd, std::chrono::milliseconds grace = kTeardownGrace);

}  // namespace divitor::scp
