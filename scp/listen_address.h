#pragma once
// DCMTK 3.6.7 listens on every interface (ASC_initializeNetwork has no address). To
// honour <scp bind=...>, the listening socket DCMTK opened is swapped, under the same
// descriptor number, for one bound to the configured IPv4 address.
#include <string>

namespace divitor::scp {

// Call right after ASC_initializeNetwork(port) and before the first accept. Returns
// false (nothing changed) for 0.0.0.0 or a non-IPv4 address; throws Io when the
// listening socket cannot be found or the address cannot be bound.
bool restrictListenerToAddress(int port, const std::string& bindAddress);

}  // namespace divitor::scp
