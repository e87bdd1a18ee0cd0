#pragma once
// One association, on one of DcmSCPPool's worker threads: admission (max-associations,
// called AE, allow list, each refusal logged with its reason), C-ECHO, and C-STORE
// received straight into an incoming/ file (bit-preserving: the dataset as sent, in the
// transfer syntax sent, hashed on the way) and handed to the durable store before the
// response goes out.
#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmnet/scpthrd.h>

#include <cstdint>
#include <string>

#include "core/ingest/prepared_incoming.h"

namespace divitor::scp {

class StorageWorker : public DcmThreadSCP {
 public:
  StorageWorker() = default;
  OFCondition run(T_ASC_Association* incomingAssoc) override;  // keeps the association for receiving
  // A descriptor of the association's socket that the caller owns and closes after run():
  // DCMTK keeps its own private and closes it itself on an abort or a dropped connection.
  // For the teardown grace.
  void setSocket(int fd) { socket_ = fd; }

 protected:
  OFCondition processAssociationRQ() override;
  OFCondition handleIncomingCommand(T_DIMSE_Message* message, const DcmPresentationContextInfo& info) override;
  void notifyAssociationTermination() override;
  void notifyReleaseRequest() override;
  void notifyAbortRequest() override;
  void notifyDIMSEError(const OFCondition& cond) override;

 private:
  OFCondition handleStore(T_DIMSE_C_StoreRQ& request, T_ASC_PresentationContextID presId);
  // DcmSCP::receiveSTORERequest(filename) with the dataset bytes counted and fingerprinted
  // as they are written; the same conditions (DIMSEC_OUTOFRESOURCES once the rest was drained).
  OFCondition receiveIntoFile(T_DIMSE_C_StoreRQ& request, T_ASC_PresentationContextID presId,
                              const std::string& file, std::string& fingerprint);
  // Drops an unused prepared file: before a release is acknowledged (so that the sender
  // never sees incoming/ holding anything once its association is over) and at termination.
  void dropPreparedFile() { nextIncoming_ = {}; }
  std::string tag() const;  // "assoc 12 CT01@127.0.0.1" for every log line

  T_ASC_Association* assoc_ = nullptr;  // DcmSCP's own is private
  int socket_ = -1;
  std::uint64_t id_ = 0;
  std::string callingAe_, peer_;
  bool admitted_ = false;
  bool commandFailed_ = false;  // the association ends on a command's error, not between commands
  std::uint64_t stored_ = 0, duplicates_ = 0, failed_ = 0;
  std::string lastSeries_;
  ingest::PreparedIncoming nextIncoming_;  // for the next C-STORE, made after each response
};

}  // namespace divitor::scp
