#pragma once
// DCMTK 3.6.7 has no listen address: ASC_initializeNetwork(NET_ACCEPTOR) opens the port on
// every interface. To honour <scp bind=...> from the first instant, the SCP opens its own
// listening socket on the configured address and hands it to DCMTK's network, which then
// accepts on it as on its own (and closes it in ASC_dropNetwork).
#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmnet/assoc.h>

#include <string>

namespace divitor::scp {

// An acceptor network listening on bindAddress:port only (IPv4; 0.0.0.0 is every
// interface). Throws Io naming the address when it is not IPv4, cannot be bound, or DCMTK
// refuses the network. timeoutSeconds is DCMTK's ACSE timeout.
T_ASC_Network* openAcceptorNetwork(const std::string& bindAddress, int port, int timeoutSeconds);

}  // namespace divitor::scp
