#include "scp/storage_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/stat.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmnet/diutil.h>
#include <dcmtk/dcmnet/dul.h>
#include <dcmtk/dcmnet/dulstruc.h>
#include <spdlog/spdlog.h>

#include "core/error/error.h"
#include "scp/acceptor_network.h"
#include "scp/associate_request_wait.h"
#include "scp/association_teardown.h"

namespace divitor::scp {

namespace {
constexpr const char* kProfile = "DIVITOR";
// Connection threads beyond max-associations (requests being read, refusals, teardowns),
// so that refusals are ours and logged; beyond these a connection is closed unanswered.
constexpr int kConnectionHeadroom = 32;
// An A-ASSOCIATE-RQ is a few hundred bytes per presentation context: 64 KiB is ~200 of them.
constexpr std::uint32_t kMaxAssociateRequest = 1 << 16;
constexpr time_t kTlsHandshakeReadLimit = 2;  // seconds per read of a TLS handshake / request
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
  config_.setACSETimeout(static_cast<Uint32>(scp.networkTimeout.count()));
  config_.setDIMSEBlockingMode(DIMSE_NONBLOCKING);
  // DcmSCP waits this long for the next command: an idle association ends after idle-timeout.
  config_.setDIMSETimeout(static_cast<Uint32>(scp.idleTimeout.count()));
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
  maxConnections_ = scp.maxAssociations + kConnectionHeadroom;
}

StorageServer::~StorageServer() {
  if (listener_.joinable()) stop(std::chrono::milliseconds(0), std::chrono::milliseconds(0));
  if (network_) ASC_dropNetwork(&network_);
  if (tlsNetwork_) ASC_dropNetwork(&tlsNetwork_);
}

void StorageServer::startTls() {
  const config::ScpConfig& scp = service_.scp();
  const std::string where = "scp " + scp.bind + ":" + std::to_string(scp.tlsPort) + " (TLS)";
  tlsLayer_ = std::make_unique<DcmTLSTransportLayer>(NET_ACCEPTOR, nullptr, OFTrue);
  // BCP 195 non-downgrading: TLS 1.2 or newer, ECDHE with AEAD ciphers only.
  OFCondition cond = tlsLayer_->setTLSProfile(TSP_Profile_BCP195_ND);
  if (cond.good()) cond = tlsLayer_->activateCipherSuites();
  if (cond.good()) cond = tlsLayer_->setPrivateKeyFile(scp.tlsKey.c_str(), DCF_Filetype_PEM);
  if (cond.good()) cond = tlsLayer_->setCertificateFile(scp.tlsCert.c_str(), DCF_Filetype_PEM);
  if (cond.bad()) throwIo(where, "cannot load tls-cert " + scp.tlsCert.string() + " / tls-key " + scp.tlsKey.string() + ": " + cond.text());
  if (!tlsLayer_->checkPrivateKeyMatchesCertificate()) throwIo(where, "tls-key does not match tls-cert");
  if (!scp.tlsCa.empty()) {
    cond = tlsLayer_->addTrustedCertificateFile(scp.tlsCa.c_str(), DCF_Filetype_PEM);
    if (cond.bad()) throwIo(where, "cannot load tls-ca " + scp.tlsCa.string() + ": " + cond.text());
    tlsLayer_->setCertificateVerification(DCV_requireCertificate);
  } else {
    tlsLayer_->setCertificateVerification(DCV_ignoreCertificate);
  }
  tlsNetwork_ = openAcceptorNetwork(scp.bind, scp.tlsPort, static_cast<int>(scp.networkTimeout.count()));
  cond = ASC_setTransportLayer(tlsNetwork_, tlsLayer_.get(), 0);
  if (cond.bad()) throwIo(where, std::string("DCMTK refuses the TLS layer: ") + cond.text());
  tlsListenFd_ = static_cast<PRIVATE_NETWORKKEY*>(tlsNetwork_->network)->networkSpecific.TCP.listenSocket;
  spdlog::info("DICOM TLS on {}:{}{}", scp.bind, scp.tlsPort, scp.tlsCa.empty() ? "" : " (client certificates required)");
}

void StorageServer::open() {
  service_.install();
  dcmDisableGethostbyaddr.set(OFTrue);
  network_ = openAcceptorNetwork(service_.scp().bind, service_.scp().port,
                                 static_cast<int>(service_.scp().networkTimeout.count()));
  listenFd_ = static_cast<PRIVATE_NETWORKKEY*>(network_->network)->networkSpecific.TCP.listenSocket;
  if (service_.scp().tlsPort != 0) startTls();
}

void StorageServer::start() {
  open();
  listener_ = std::thread([this] { listen(); });
  spdlog::info("listening as AE '{}' on {}:{} (max-associations {}, max-connections-per-host {}, artim-timeout {} s, idle-timeout {} s)",
               service_.scp().aet, service_.scp().bind, service_.scp().port, service_.scp().maxAssociations,
               service_.scp().maxConnectionsPerHost, service_.scp().artimTimeout.count(),
               service_.scp().idleTimeout.count());
}

void StorageServer::setLiveness(daemon::Liveness::Loop& loop, std::optional<std::chrono::milliseconds> stallAfter) {
  liveness_ = &loop;
  stallAfter_ = stallAfter;
}

void StorageServer::listen() {
  const auto started = std::chrono::steady_clock::now();
  while (!stopping_.load()) {
    if (stallAfter_ && std::chrono::steady_clock::now() - started >= *stallAfter_) {
      spdlog::warn("fault injection: the DICOM listener stalls (stall-listener-after-ms)");
      while (!stopping_.load()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      break;
    }
    if (liveness_) liveness_->beat();
    reapFinished();
    pollfd p[2] = {{listenFd_, POLLIN, 0}, {tlsListenFd_, POLLIN, 0}};
    if (::poll(p, tlsListenFd_ >= 0 ? 2 : 1, 200) <= 0) continue;  // 200 ms: a stop is seen promptly
    const bool tls = (p[0].revents & POLLIN) == 0;
    sockaddr_in from{};
    socklen_t fromLength = sizeof from;
    const int fd = ::accept4(tls ? tlsListenFd_ : listenFd_, reinterpret_cast<sockaddr*>(&from), &fromLength, SOCK_CLOEXEC);
    if (fd < 0) continue;
    char text[INET_ADDRSTRLEN] = "?";
    ::inet_ntop(AF_INET, &from.sin_addr, text, sizeof text);
    const std::string peer = text;
    if (static_cast<int>(connections_.size()) >= maxConnections_) {
      spdlog::warn("connection from {} closed unanswered: {} connections open (max-associations + {})", peer,
                   connections_.size(), kConnectionHeadroom);
      ::close(fd);
      continue;
    }
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    bool overHostLimit = false;
    {
      std::lock_guard lock(hostsMutex_);
      overHostLimit = ++perHost_[peer] > service_.scp().maxConnectionsPerHost;
    }
    Connection& connection = connections_.emplace_back();
    running_.fetch_add(1);
    connection.thread = std::thread([this, &connection, fd, peer, overHostLimit, tls] {
      try {
        serve(fd, peer, overHostLimit, tls);
      } catch (const std::exception& e) {
        spdlog::error("connection from {}: {}", peer, e.what());
      }
      {
        std::lock_guard lock(hostsMutex_);
        if (--perHost_[peer] <= 0) perHost_.erase(peer);
      }
      connection.done.store(true);
      running_.fetch_sub(1);
    });
  }
}

void StorageServer::serve(int fd, const std::string& peer, bool overHostLimit, bool tls) {
  const auto deadline = std::chrono::steady_clock::now() + service_.scp().artimTimeout;
  std::string problem;
  const RequestArrival arrival = tls ? waitForFirstBytes(fd, deadline, stopping_)
                                     : waitForAssociateRequest(fd, deadline, kMaxAssociateRequest, stopping_, problem);
  if (arrival == RequestArrival::Malformed) {
    // Never handed to DCMTK. The request is read off first (it is buffered, at most
    // kMaxAssociateRequest), so that the close after the A-ABORT (service provider, invalid
    // PDU parameter value) is a FIN, not a reset that could overtake the abort.
    unsigned char sink[4096];
    for (std::size_t taken = 0; taken < kMaxAssociateRequest;) {
      const ssize_t n = ::recv(fd, sink, sizeof sink, MSG_DONTWAIT);
      if (n <= 0) break;
      taken += static_cast<std::size_t>(n);
    }
    const unsigned char abort[10] = {0x07, 0, 0, 0, 0, 4, 0, 0, 2, 6};
    (void)!::send(fd, abort, sizeof abort, MSG_NOSIGNAL | MSG_DONTWAIT);
  }
  if (arrival != RequestArrival::Complete) {
    spdlog::warn("{}connection from {} closed before any association: {}{}{}", tls ? "TLS " : "", peer,
                 requestArrivalName(arrival), problem.empty() ? "" : ": ", problem);
    ::close(fd);
    return;
  }
  // Our own descriptor of the socket, for the teardown grace: DCMTK closes fd itself when
  // the peer aborts or drops, and the listener may hand the number to a new connection at
  // once, so a poll or shutdown on fd afterwards could hit another association's socket.
  const int own = ::fcntl(fd, F_DUPFD_CLOEXEC, 0);
  if (own < 0) {
    spdlog::warn("connection from {} closed before any association: cannot duplicate its socket: {}", peer,
                 std::strerror(errno));
    ::close(fd);
    return;
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closeOwn{own};
  T_ASC_Association* assoc = receiveRequest(fd, own, peer, tls);
  if (assoc == nullptr) return;
  if (overHostLimit) {
    reject(assoc, own, peer,
           "more than " + std::to_string(service_.scp().maxConnectionsPerHost) +
               " connections from this address (max-connections-per-host)");
    return;
  }
  if (stopping_.load()) {
    reject(assoc, own, peer, "stopping");
    return;
  }
  auto worker = std::make_unique<StorageWorker>();
  worker->setSharedConfig(shared_);
  worker->setSocket(own);
  worker->run(assoc);
  worker.reset();  // here, not on the listener: a drop that waits waits on this thread
}

T_ASC_Association* StorageServer::receiveRequest(int fd, int own, const std::string& peer, bool tls) {
  T_ASC_Association* assoc = nullptr;
  OFCondition cond = EC_Normal;
  if (tls) {
    // The handshake and the request are read blocking, under the lock that the plain port
    // needs too: each read is bounded by kTlsHandshakeReadLimit (taken off again for the
    // association itself), so a TLS peer that stalls delays other requests by that at most.
    const timeval limit{kTlsHandshakeReadLimit, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &limit, sizeof limit);
    {
      std::lock_guard lock(receiveMutex_);
      dcmExternalSocketHandle.set(fd);
      cond = ASC_receiveAssociation(tlsNetwork_, &assoc, static_cast<long>(service_.scp().maxPdu), nullptr, nullptr,
                                    OFTrue, DUL_NOBLOCK, 1);
      dcmExternalSocketHandle.set(-1);
    }
    const timeval none{0, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &none, sizeof none);
  } else {
    // DCMTK takes an accepted socket through this global; the request is already buffered,
    // so the lock is held for microseconds.
    std::lock_guard lock(receiveMutex_);
    dcmExternalSocketHandle.set(fd);
    cond = ASC_receiveAssociation(network_, &assoc, static_cast<long>(service_.scp().maxPdu), nullptr, nullptr, OFFalse,
                                  DUL_NOBLOCK, 1);
    dcmExternalSocketHandle.set(-1);
  }
  if (cond.good()) return assoc;
  spdlog::warn("connection from {} dropped before any association: {}", peer, cond.text());
  // DCMTK closes fd once it made its transport connection over it (here, or in the drop).
  // When it failed before that (a getpeername, setsockopt or TLS setup that failed, e.g. on
  // a connection the peer reset after sending its request), fd is still open and ours to
  // close: it is then still the socket `own` duplicates (no other thread closes fd, so its
  // number cannot have been reused meanwhile by one that did).
  if (assoc != nullptr) {
    ASC_dropAssociation(assoc);
    ASC_destroyAssociation(&assoc);
  }
  struct stat mine{}, still{};
  if (::fstat(own, &mine) == 0 && ::fstat(fd, &still) == 0 && mine.st_dev == still.st_dev && mine.st_ino == still.st_ino)
    ::close(fd);
  return nullptr;
}

void StorageServer::reject(T_ASC_Association* assoc, int own, const std::string& peer, const std::string& why) {
  spdlog::warn("association from {} refused (transient, local limit exceeded): {}", peer, why);
  T_ASC_RejectParameters rej{ASC_RESULT_REJECTEDTRANSIENT, ASC_SOURCE_SERVICEPROVIDER_PRESENTATION_RELATED,
                             ASC_REASON_SP_PRES_LOCALLIMITEXCEEDED};
  ASC_rejectAssociation(assoc, &rej);
  closeAfterGrace(own);
  ASC_dropAssociation(assoc);
  ASC_destroyAssociation(&assoc);
}

void StorageServer::reapFinished() {
  for (auto it = connections_.begin(); it != connections_.end();) {
    if (!it->done.load()) {
      ++it;
      continue;
    }
    it->thread.join();
    it = connections_.erase(it);
  }
}

bool StorageServer::waitForConnections(std::chrono::steady_clock::time_point deadline) {
  while (running_.load() > 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return running_.load() == 0;
}

bool StorageServer::stop(std::chrono::milliseconds stopTimeout, std::chrono::milliseconds graceAfterAbort) {
  if (!listener_.joinable()) return true;
  stopping_.store(true);
  listener_.join();  // within the 200 ms accept poll
  bool finished = waitForConnections(std::chrono::steady_clock::now() + stopTimeout);
  if (!finished) {
    spdlog::warn("stop: {} connection(s) still running after stop-timeout; aborting them at their next command",
                 running_.load());
    service_.requestAbortInFlight();
    finished = waitForConnections(std::chrono::steady_clock::now() + graceAfterAbort);
  }
  if (!finished) {
    // Stuck mid-PDU: the caller exits without them. Their objects are left alive (never
    // freed) because their threads may still touch them.
    auto* abandoned = new std::list<Connection>;
    abandoned->splice(abandoned->end(), connections_);
    for (Connection& c : *abandoned) {
      if (c.done.load()) c.thread.join();
      else c.thread.detach();
    }
    return false;
  }
  reapFinished();
  return true;
}

}  // namespace divitor::scp
