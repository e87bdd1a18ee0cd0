#pragma once
// The DICOM listener. One thread only accepts TCP connections (poll on the listening
// socket) and never talks to a peer: each connection gets its own thread, which waits for
// the A-ASSOCIATE-RQ under the ARTIM timeout (artim-timeout), hands the buffered request
// to DCMTK, runs the association (a DcmThreadSCP, StorageWorker) and tears it down with a
// short grace (association_teardown.h), all on that thread. Connections are counted per
// peer address (max-connections-per-host: beyond, a transient rejection) and in total
// (max-associations plus headroom: beyond, the connection is closed at once and logged).
// With tls-port, a second listening socket speaks DICOM TLS (DCMTK dcmtls): there the
// ARTIM timer covers the start of the TLS handshake, and the handshake and request are read
// by DCMTK under a receive timeout of what is left of it (TLS bytes cannot be peeked at).
// This replaces DcmSCPPool, whose DCMTK 3.6.7 base frees a worker that finishes fast (a
// refused association) while OFThread::start() still writes into it (found with valgrind).
#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmnet/assoc.h>
#include <dcmtk/dcmnet/scpcfg.h>
#include <dcmtk/dcmtls/tlslayer.h>

#include <atomic>
#include <chrono>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "core/config/config.h"
#include "daemon/liveness.h"
#include "scp/storage_service.h"
#include "scp/storage_worker.h"

namespace divitor::scp {

// Uncompressed, then the compressed syntaxes DCMTK decodes (JPEG, JPEG-LS, RLE): stored as received.
std::vector<std::string> acceptedTransferSyntaxes();

class StorageServer {
 public:
  explicit StorageServer(StorageService& service);
  ~StorageServer();
  StorageServer(const StorageServer&) = delete;
  StorageServer& operator=(const StorageServer&) = delete;

  // Opens the port and starts the listener thread. Throws Io when the port cannot be opened.
  void start();
  // start() without the listener thread: the port (and tls-port) opened, the service
  // installed, nothing accepted. For a harness that hands connections in itself (the fuzzer).
  void open();
  // What a plain-port connection's thread runs, on the calling thread: the ARTIM wait, the
  // association request, the association, the teardown. Takes fd (closed on return).
  // Precondition: open() or start(). peer names the connection in the log.
  void serveConnection(int fd, const std::string& peer) { serve(fd, peer, false, false); }
  // Stops accepting; waits for associations in progress up to stopTimeout, then makes
  // them abort at their next command and waits up to graceAfterAbort more. Returns true
  // when every connection finished (false: some are left running; the caller must exit).
  bool stop(std::chrono::milliseconds stopTimeout, std::chrono::milliseconds graceAfterAbort);
  // Beaten on every turn of the listener (at least every 200 ms); before start().
  // stallAfter (fault injection): the listener stops turning that long after start.
  void setLiveness(daemon::Liveness::Loop& loop, std::optional<std::chrono::milliseconds> stallAfter = std::nullopt);

 private:
  struct Connection {
    std::thread thread;
    std::atomic<bool> done{false};
  };
  void listen();
  daemon::Liveness::Loop* liveness_ = nullptr;
  std::optional<std::chrono::milliseconds> stallAfter_;
  // On the connection's thread: ARTIM wait, association request, association, teardown.
  // overHostLimit: refused (transient) once its request is read.
  void serve(int fd, const std::string& peer, bool overHostLimit, bool tls);
  // DCMTK reads the A-ASSOCIATE-RQ from fd (it owns fd afterwards): already buffered on the
  // plain port; on the TLS port after the handshake, bounded by fd's receive timeout.
  // own: the caller's duplicate of fd, to tell whether DCMTK closed fd on a failure.
  T_ASC_Association* receiveRequest(int fd, int own, const std::string& peer, bool tls);
  void startTls();
  // own: the caller's duplicate of the association's socket (the teardown grace uses it).
  void reject(T_ASC_Association* assoc, int own, const std::string& peer, const std::string& why);
  void reapFinished();  // joins finished connection threads (instant: they are done)
  bool waitForConnections(std::chrono::steady_clock::time_point deadline);

  StorageService& service_;
  DcmSCPConfig config_;
  DcmSharedSCPConfig shared_;
  T_ASC_Network* network_ = nullptr;
  int listenFd_ = -1;
  T_ASC_Network* tlsNetwork_ = nullptr;  // tls-port: its own network, with the TLS layer
  int tlsListenFd_ = -1;
  std::unique_ptr<DcmTLSTransportLayer> tlsLayer_;
  std::thread listener_;
  std::atomic<bool> stopping_{false};
  std::atomic<int> running_{0};       // connection threads not yet finished
  std::list<Connection> connections_;  // touched by the listener thread only
  std::mutex hostsMutex_;
  std::map<std::string, int> perHost_;  // open connections per peer address
  std::mutex receiveMutex_;             // dcmExternalSocketHandle is one global
  int maxConnections_ = 0;
};

}  // namespace divitor::scp
