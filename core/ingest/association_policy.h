#pragma once
// Whether an association request is accepted: the called AE must be ours, and when the
// config lists <allow> entries, the calling AE and peer host must match one of them.
// Pure logic, so that every refusal reason is tested without a network.
#include <optional>
#include <string>

#include "core/config/config.h"

namespace divitor::ingest {

enum class Refusal { CalledAeNotRecognized, CallingAeNotAllowed, HostNotAllowed };

struct AssociationRequest {
  std::string calledAe, callingAe, peerAddress;  // AE titles as received (padding trimmed here)
};

struct RefusalDecision {
  Refusal refusal;
  std::string reason;  // for the log: names the AE titles / address
};

// nullopt: accept. With several <allow> entries, a calling AE listed for another host is
// refused as HostNotAllowed (the AE is known, the host is not).
std::optional<RefusalDecision> checkAssociation(const config::ScpConfig& scp, const AssociationRequest& request);

}  // namespace divitor::ingest
