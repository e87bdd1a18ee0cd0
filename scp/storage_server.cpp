#include "scp/storage_server.h"

#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmnet/diutil.h>
#include <dcmtk/dcmnet/dul.h>
#include <spdlog/spdlog.h>

#include "core/error/error.h"
#include "scp/acceptor_network.h"

namespace divitor::scp {

namespace {
constexpr const char* kProfile = "DIVITOR";
constexpr int kWorkerHeadroom = 4;  // threads beyond max-associations, so refusals are ours and logged
}  // namespace

std::vector<std::string> acceptedTransferSyntaxes() {
  return {
      UID_LittleEndianExplicitTransferSyntax, UID_LittleEndianImplicitTransferSyntax,
      UID_BigEndianExplicitTransferSyntax,    UID_DeflatedExplicitVRLittleEndianTransferSyntax,
      UID_JPEGProcess1TransferSyntax,         UID_JPEGProcess2_4TransferSyntax,
      UID_JPEGProcess14TransferSyntax,        UID_JPEGProcess14SV1TransferSyntax,
      UID_JPEGLSLosslessTransferSyntax,       UID_JPEGLSLossyTransferSyntax,
      UID_RLELosslessTransferSyntax,
  };
}

StorageServer::StorageServer(StorageService& service) : service_(service) {
  const config::ScpConfig& scp = service.scp();
  config_.setAETitle(scp.aet.c_str());
  config_.setPort(static_cast<Uint16>(scp.port));
  config_.setMaxReceivePDULength(scp.maxPdu);
  const auto timeout = static_cast<Uint32>(scp.networkTimeout.count());
  config_.setACSETimeout(timeout);
  config_.setDIMSEBlockingMode(DIMSE_NONBLOCKING);
  config_.setDIMSETimeout(timeout);
  config_.setHostLookupEnabled(OFFalse);  // numeric peer addresses: no DNS per association
  config_.setRespondWithCalledAETitle(OFFalse);

  OFList<OFString> syntaxes;
  for (const std::string& ts : acceptedTransferSyntaxes()) syntaxes.push_back(ts.c_str());
  OFList<OFString> echoSyntaxes;
  echoSyntaxes.push_back(UID_LittleEndianExplicitTransferSyntax);
  echoSyntaxes.push_back(UID_LittleEndianImplicitTransferSyntax);
  echoSyntaxes.push_back(UID_BigEndianExplicitTransferSyntax);
  OFCondition cond = config_.addPresentationContext(UID_VerificationSOPClass, echoSyntaxes, ASC_SC_ROLE_DEFAULT, kProfile);
  for (const std::string& sopClass : scp.sopClasses) {
    if (cond.bad()) break;
    cond = config_.addPresentationContext(sopClass.c_str(), syntaxes, ASC_SC_ROLE_DEFAULT, kProfile);
  }
  if (cond.good()) cond = config_.setAndCheckAssociationProfile(kProfile);
  if (cond.bad()) throw Error(ErrorKind::Internal, "divitor-scp", std::string("presentation contexts: ") + cond.text());
  shared_ = DcmSharedSCPConfig(config_);
  maxWorkers_ = scp.maxAssociations + kWorkerHeadroom;
}

StorageServer::~StorageServer() {
  if (listener_.joinable()) stop(std::chrono::milliseconds(0), std::chrono::milliseconds(0));
  if (network_) ASC_dropNetwork(&network_);
}

void StorageServer::start() {
  service_.install();
  dcmDisableGethostbyaddr.set(OFTrue);
  network_ = openAcceptorNetwork(service_.scp().bind, service_.scp().port,
                                 static_cast<int>(service_.scp().networkTimeout.count()));
  listener_ = std::thread([this] { listen(); });
  spdlog::info("listening as AE '{}' on {}:{} (max-associations {})", service_.scp().aet, service_.scp().bind,
               service_.scp().port,
               service_.scp().maxAssociations);
}

void StorageServer::listen() {
  while (!stopping_.load()) {
    T_ASC_Association* assoc = nullptr;
    const OFCondition cond = ASC_receiveAssociation(network_, &assoc, static_cast<long>(service_.scp().maxPdu), nullptr,
                                                    nullptr, OFFalse, DUL_NOBLOCK, 1);
    if (cond.good()) {
      dispatch(assoc);
    } else {
      if (cond != DUL_NOASSOCIATIONREQUEST) {
        // Garbage, a malformed A-ASSOCIATE-RQ, a peer that connected and said nothing.
        spdlog::warn("connection dropped before any association: {}", cond.text());
        ASC_dropAssociation(assoc);
      }
      ASC_destroyAssociation(&assoc);
    }
    reapFinished();
  }
}

void StorageServer::dispatch(T_ASC_Association* assoc) {
  if (static_cast<int>(workers_.size()) >= maxWorkers_) {
    spdlog::warn("association from {} refused (transient, local limit exceeded): {} associations in progress",
                 assoc->params->DULparams.callingPresentationAddress, workers_.size());
    T_ASC_RejectParameters rej{ASC_RESULT_REJECTEDTRANSIENT, ASC_SOURCE_SERVICEPROVIDER_PRESENTATION_RELATED,
                               ASC_REASON_SP_PRES_LOCALLIMITEXCEEDED};
    ASC_rejectAssociation(assoc, &rej);
    ASC_dropAssociation(assoc);
    ASC_destroyAssociation(&assoc);
    return;
  }
  Worker& worker = workers_.emplace_back();
  worker.scp = std::make_unique<StorageWorker>();
  worker.scp->setSharedConfig(shared_);
  running_.fetch_add(1);
  worker.thread = std::thread([this, &worker, assoc] {
    worker.scp->run(assoc);  // the association is dropped when the worker is destroyed
    worker.done.store(true);
    running_.fetch_sub(1);
  });
}

void StorageServer::reapFinished() {
  for (auto it = workers_.begin(); it != workers_.end();) {
    if (!it->done.load()) {
      ++it;
      continue;
    }
    it->thread.join();
    it = workers_.erase(it);
  }
}

bool StorageServer::waitForWorkers(std::chrono::steady_clock::time_point deadline) {
  while (running_.load() > 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return running_.load() == 0;
}

bool StorageServer::stop(std::chrono::milliseconds stopTimeout, std::chrono::milliseconds graceAfterAbort) {
  if (!listener_.joinable()) return true;
  stopping_.store(true);
  listener_.join();  // within the 1 s accept poll (or one ACSE timeout for a request being read)
  bool finished = waitForWorkers(std::chrono::steady_clock::now() + stopTimeout);
  if (!finished) {
    spdlog::warn("stop: {} association(s) still running after stop-timeout; aborting them at their next command",
                 running_.load());
    service_.requestAbortInFlight();
    finished = waitForWorkers(std::chrono::steady_clock::now() + graceAfterAbort);
  }
  if (!finished) {
    // Stuck mid-PDU: the caller exits without them. Their objects are left alive (never
    // freed) because their threads may still touch them.
    auto* abandoned = new std::list<Worker>;
    abandoned->splice(abandoned->end(), workers_);
    for (Worker& w : *abandoned) {
      if (w.done.load()) w.thread.join();
      else w.thread.detach();
    }
    return false;
  }
  reapFinished();
  return true;
}

}  // namespace divitor::scp
