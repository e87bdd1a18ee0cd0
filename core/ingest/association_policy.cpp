#include "core/ingest/association_policy.h"

namespace divitor::ingest {

namespace {

std::string trimmed(const std::string& s) {
  const size_t first = s.find_first_not_of(' ');
  if (first == std::string::npos) return {};
  return s.substr(first, s.find_last_not_of(' ') - first + 1);
}

}  // namespace

std::optional<RefusalDecision> checkAssociation(const config::ScpConfig& scp, const AssociationRequest& request) {
  const std::string called = trimmed(request.calledAe), calling = trimmed(request.callingAe);
  if (called != scp.aet) {
    return RefusalDecision{Refusal::CalledAeNotRecognized,
                           "called AE '" + called + "' is not ours ('" + scp.aet + "')"};
  }
  if (scp.allow.empty()) return std::nullopt;
  bool aeKnown = false;
  for (const config::AllowEntry& entry : scp.allow) {
    const bool aeMatches = entry.callingAet.empty() || entry.callingAet == calling;
    const bool hostMatches = entry.host.empty() || entry.host == request.peerAddress;
    if (aeMatches && hostMatches) return std::nullopt;
    aeKnown = aeKnown || (aeMatches && !entry.callingAet.empty());
  }
  if (aeKnown) {
    return RefusalDecision{Refusal::HostNotAllowed,
                           "calling AE '" + calling + "' is not allowed from host " + request.peerAddress};
  }
  return RefusalDecision{Refusal::CallingAeNotAllowed,
                         "calling AE '" + calling + "' from host " + request.peerAddress + " is not in the allow list"};
}

}  // namespace divitor::ingest
