#include "scp/storage_worker.h"

#include <dcmtk/dcmdata/dcostrmf.h>
#include <dcmtk/dcmnet/cond.h>
#include <dcmtk/dcmnet/dimse.h>
#include <dcmtk/dcmnet/diutil.h>
#include <dcmtk/dcmnet/dulstruc.h>
#include <sys/socket.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <system_error>

#include "core/ingest/association_policy.h"
#include "scp/association_teardown.h"
#include "scp/dataset_output_stream.h"
#include "scp/storage_service.h"

namespace divitor::scp {

namespace {

DcmRefuseReasonType refuseReason(ingest::Refusal refusal) {
  switch (refusal) {
    case ingest::Refusal::CalledAeNotRecognized: return DCMSCP_CALLED_AE_TITLE_NOT_RECOGNIZED;
    case ingest::Refusal::CallingAeNotAllowed: return DCMSCP_CALLING_AE_TITLE_NOT_RECOGNIZED;
    case ingest::Refusal::HostNotAllowed: return DCMSCP_CALLING_HOST_NOT_ALLOWED;
  }
  return DCMSCP_INTERNAL_ERROR;
}

}  // namespace

OFCondition StorageWorker::run(T_ASC_Association* incomingAssoc) {
  assoc_ = incomingAssoc;
  return DcmThreadSCP::run(incomingAssoc);
}

std::string StorageWorker::tag() const { return "assoc " + std::to_string(id_) + " " + callingAe_ + "@" + peer_; }

OFCondition StorageWorker::processAssociationRQ() {
  StorageService& service = StorageService::current();
  id_ = service.nextAssociationId();
  callingAe_ = getPeerAETitle().c_str();
  peer_ = getPeerIP().c_str();
  admitted_ = false;
  commandFailed_ = false;
  stored_ = duplicates_ = failed_ = 0;
  lastSeries_.clear();

  const ingest::AssociationRequest request{getCalledAETitle().c_str(), callingAe_, peer_};
  if (const auto refusal = ingest::checkAssociation(service.scp(), request)) {
    spdlog::warn("{}: association refused (permanent): {}", tag(), refusal->reason);
    service.metrics().associationsRefused.inc();
    refuseAssociation(refuseReason(refusal->refusal));
    return EC_Normal;
  }
  if (!service.admit()) {
    spdlog::warn("{}: association refused (transient, local limit exceeded): {} associations in progress (max-associations)",
                 tag(), service.scp().maxAssociations);
    service.metrics().associationsRefused.inc();
    refuseAssociation(DCMSCP_TOO_MANY_ASSOCIATIONS);
    return EC_Normal;
  }
  admitted_ = true;
  service.metrics().associationsAccepted.inc();
  spdlog::info("{}: association request from '{}' to '{}'", tag(), callingAe_, request.calledAe);
  return DcmThreadSCP::processAssociationRQ();
}

void StorageWorker::notifyReleaseRequest() {
  dropPreparedFile();
  spdlog::debug("{}: release requested", tag());
}

void StorageWorker::notifyAbortRequest() { spdlog::warn("{}: aborted by the peer", tag()); }

void StorageWorker::notifyDIMSEError(const OFCondition& cond) {
  if (cond == DIMSE_NODATAAVAILABLE && !commandFailed_) {
    spdlog::warn("{}: no command for {} s (idle-timeout): aborting the association", tag(),
                 StorageService::current().scp().idleTimeout.count());
    return;
  }
  spdlog::warn("{}: association ended on an error: {}", tag(), cond.text());
}

void StorageWorker::notifyAssociationTermination() {
  // DcmSCP calls this just before its drop, which waits up to 180 s for the peer to close:
  // the peer gets a short grace, then our side is shut down and the drop returns at once.
  if (isConnected()) {
    // DCMTK's DUL deletes its transport connection when it closes the socket itself.
    const auto* key = reinterpret_cast<const PRIVATE_ASSOCIATIONKEY*>(assoc_ != nullptr ? assoc_->DULassociation : nullptr);
    if (key != nullptr && key->connection != nullptr) closeAfterGrace(socket_);
    else if (socket_ >= 0) ::shutdown(socket_, SHUT_RDWR);  // DCMTK has closed its descriptor: the connection ends now
  }
  dropPreparedFile();  // aborts and errors end here too
  if (!admitted_) return;
  admitted_ = false;
  StorageService::current().release();
  spdlog::info("{}: association ended: {} stored, {} duplicates, {} refused or failed{}", tag(), stored_, duplicates_,
               failed_, lastSeries_.empty() ? "" : "; last series " + lastSeries_);
}

OFCondition StorageWorker::handleIncomingCommand(T_DIMSE_Message* message, const DcmPresentationContextInfo& info) {
  if (StorageService::current().abortInFlight()) {
    spdlog::warn("{}: stopping: stop-timeout passed, aborting the association", tag());
    return DIMSE_ILLEGALASSOCIATION;
  }
  const OFCondition cond = message->CommandField == DIMSE_C_STORE_RQ
                              ? handleStore(message->msg.CStoreRQ, info.presentationContextID)
                              : DcmThreadSCP::handleIncomingCommand(message, info);
  commandFailed_ = cond.bad();  // a timeout then is a dataset's (network-timeout), not an idle one
  return cond;
}

OFCondition StorageWorker::handleStore(T_DIMSE_C_StoreRQ& request, T_ASC_PresentationContextID presId) {
  StorageService& service = StorageService::current();
  ScpMetrics& metrics = service.metrics();
  if (service.floor().check().below) {
    // Refused before a byte is written: the rest of the disk stays for what is in flight.
    ++failed_;
    metrics.storeFailed(STATUS_STORE_Refused_OutOfResources);
    DIC_UL bytes = 0, pdvs = 0;
    const int timeout = static_cast<int>(service.scp().networkTimeout.count());
    const OFCondition drained = DIMSE_ignoreDataSet(assoc_, getDIMSEBlockingMode(), timeout, &bytes, &pdvs);
    if (drained.bad()) return drained;
    spdlog::debug("{}: C-STORE {}: free space below min-free → A700", tag(), request.AffectedSOPInstanceUID);
    return sendSTOREResponse(presId, request, STATUS_STORE_Refused_OutOfResources);
  }
  const auto started = std::chrono::steady_clock::now();
  ingest::DurableStore& store = service.store();
  std::filesystem::path incoming = nextIncoming_.take();
  if (incoming.empty()) incoming = store.newIncomingPath();
  std::string fingerprint;
  const OFCondition received = receiveIntoFile(request, presId, incoming.string(), fingerprint);
  if (received.bad()) {
    std::error_code ec;
    std::filesystem::remove(incoming, ec);
    if (received.module() == OFM_dcmnet && received.code() == DIMSEC_OUTOFRESOURCES) {
      // DCMTK drained the rest of the dataset: the association is intact, answer A700.
      ++failed_;
      metrics.storeFailed(STATUS_STORE_Refused_OutOfResources);
      spdlog::error("{}: C-STORE {}: cannot write {}: {} → A700", tag(), request.AffectedSOPInstanceUID,
                    incoming.string(), received.text());
      return sendSTOREResponse(presId, request, STATUS_STORE_Refused_OutOfResources);
    }
    spdlog::warn("{}: C-STORE {}: receiving failed: {}", tag(), request.AffectedSOPInstanceUID, received.text());
    return received;
  }
  std::error_code sizeError;
  const std::uintmax_t receivedBytes = std::filesystem::file_size(incoming, sizeError);
  const ingest::StoreResult result =
      store.store({incoming, request.AffectedSOPClassUID, request.AffectedSOPInstanceUID, callingAe_, fingerprint});
  const std::uint16_t status = ingest::dimseStatus(result.outcome);
  if (!result.seriesUid.empty()) lastSeries_ = result.seriesUid;
  switch (result.outcome) {
    case ingest::StoreOutcome::Stored:
    case ingest::StoreOutcome::Replaced:
      metrics.instancesStored.inc();
      if (!sizeError) metrics.bytesStored.inc(static_cast<double>(receivedBytes));
      break;
    case ingest::StoreOutcome::DuplicateIdentical:
      metrics.duplicates.inc();
      break;
    default:
      metrics.storeFailed(status);
      break;
  }
  switch (result.outcome) {
    case ingest::StoreOutcome::Stored:
      ++stored_;
      spdlog::debug("{}: C-STORE {} series {}: stored", tag(), request.AffectedSOPInstanceUID, result.seriesUid);
      break;
    case ingest::StoreOutcome::DuplicateIdentical:
      ++duplicates_;
      spdlog::info("{}: {}", tag(), result.message);
      break;
    case ingest::StoreOutcome::Replaced:
      ++stored_;
      spdlog::warn("{}: {}", tag(), result.message);
      break;
    case ingest::StoreOutcome::OutOfResources:
      ++failed_;
      spdlog::error("{}: C-STORE {}: {} → A700", tag(), request.AffectedSOPInstanceUID, result.message);
      break;
    default:
      ++failed_;
      spdlog::warn("{}: C-STORE {}: {}: {} → {:04X}", tag(), request.AffectedSOPInstanceUID,
                   ingest::storeOutcomeName(result.outcome), result.message, status);
      break;
  }
  const OFCondition sent = sendSTOREResponse(presId, request, status);
  metrics.storeSeconds.observe(std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  if (sent.good()) {
    try {
      nextIncoming_ = store.prepareIncoming();  // while the sender reads its next file
    } catch (const std::exception& e) {
      spdlog::debug("{}: cannot prepare the next incoming file: {}", tag(), e.what());  // the next store reports it
    }
  }
  return sent;
}

OFCondition StorageWorker::receiveIntoFile(T_DIMSE_C_StoreRQ& request, T_ASC_PresentationContextID presId,
                                           const std::string& file, std::string& fingerprint) {
  if (assoc_ == nullptr) return DIMSE_ILLEGALASSOCIATION;
  if (request.DataSetType == DIMSE_DATASET_NULL) {
    spdlog::warn("{}: C-STORE {} announces no dataset", tag(), request.AffectedSOPInstanceUID);
    return DIMSE_BADMESSAGE;
  }
  const T_DIMSE_BlockingMode blocking = getDIMSEBlockingMode();
  // The dataset's PDUs: network-timeout (DcmSCP's DIMSE timeout is the idle-timeout between commands).
  const int timeout = static_cast<int>(StorageService::current().scp().networkTimeout.count());
  DcmOutputFileStream* fileStream = nullptr;
  if (DIMSE_createFilestream(file.c_str(), &request, assoc_, presId, OFTrue, &fileStream).bad()) {
    delete fileStream;
    // As DcmSCP does: drain the dataset so that the association can carry the A700.
    DIC_UL bytes = 0, pdvs = 0;
    const OFCondition drained = DIMSE_ignoreDataSet(assoc_, blocking, timeout, &bytes, &pdvs);
    if (drained.bad()) return drained;
    return makeDcmnetCondition(DIMSEC_OUTOFRESOURCES, OF_error, ("cannot create file " + file).c_str());
  }
  T_ASC_PresentationContextID datasetPresId = presId;
  const offile_off_t metaBytes = fileStream->tell();
  offile_off_t datasetBytes = 0;
  OFCondition cond = EC_Normal;
  {
    DatasetOutputStream dataset(*fileStream);
    cond = DIMSE_receiveDataSetInFile(assoc_, blocking, timeout, &datasetPresId, &dataset, nullptr, nullptr);
    datasetBytes = dataset.bytes();
    fingerprint = dataset.fingerprint();
  }
  delete fileStream;  // flushes and closes: the bytes are in the file before it is synced
  if (cond.bad()) return cond;
  if (datasetPresId != presId) {
    return makeDcmnetCondition(DIMSEC_INVALIDPRESENTATIONCONTEXTID, OF_error,
                               "DIMSE: Presentation Contexts of Command and Data Set differ");
  }
  // DCMTK ignores a failing close (the last buffered bytes lost to a full disk): the size says.
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (ec || size != static_cast<std::uintmax_t>(metaBytes + datasetBytes)) {
    return makeDcmnetCondition(DIMSEC_OUTOFRESOURCES, OF_error,
                               ("incomplete write of " + file + " (disk full?)").c_str());
  }
  return cond;
}

}  // namespace divitor::scp
