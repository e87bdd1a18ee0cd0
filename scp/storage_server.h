#pragma once
// The DICOM listener: one thread accepts associations (DCMTK ASC_receiveAssociation,
// 1 s poll so that a stop is seen promptly) and runs each on its own worker thread
// (a DcmThreadSCP, StorageWorker). This is DcmSCPPool's design, written here because
// DCMTK 3.6.7's DcmBaseSCPPool frees a worker that finishes fast (a refused association)
// while OFThread::start() still writes into it (a use-after-free found with valgrind).
// Up to max-associations are admitted by the workers; beyond max-associations + a few
// threads of headroom the listener itself refuses (transient, local limit exceeded).
#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmnet/assoc.h>
#include <dcmtk/dcmnet/scpcfg.h>

#include <atomic>
#include <chrono>
#include <list>
#include <memory>
#include <thread>

#include "core/config/config.h"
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
  // Stops accepting; waits for associations in progress up to stopTimeout, then makes
  // them abort at their next command and waits up to graceAfterAbort more. Returns true
  // when every worker finished (false: some are left running; the caller must exit).
  bool stop(std::chrono::milliseconds stopTimeout, std::chrono::milliseconds graceAfterAbort);

 private:
  struct Worker {
    std::unique_ptr<StorageWorker> scp;
    std::thread thread;
    std::atomic<bool> done{false};
  };
  void listen();
  void dispatch(T_ASC_Association* assoc);
  // Joins and destroys finished workers (on the listener thread, where they were made).
  void reapFinished();
  bool waitForWorkers(std::chrono::steady_clock::time_point deadline);

  StorageService& service_;
  DcmSCPConfig config_;
  DcmSharedSCPConfig shared_;
  T_ASC_Network* network_ = nullptr;
  std::thread listener_;
  std::atomic<bool> stopping_{false};
  std::atomic<int> running_{0};  // worker threads not yet finished
  std::list<Worker> workers_;    // touched by the listener thread only
  int maxWorkers_ = 0;
};

}  // namespace divitor::scp
