#pragma once
// divitor-scp's association handling in this process, for the session fuzzer and its corpus
// test: the same StorageServer, StorageWorker, DurableStore and index the daemon wires up
// (scp/main.cpp), on an archive of its own, with the listener thread left out. Each
// session is one connection: a socket pair whose server end goes to
// StorageServer::serveConnection (the ARTIM wait, the A-ASSOCIATE-RQ, DCMTK's DUL and DIMSE,
// C-ECHO, C-STORE into incoming/, the durable store, the teardown) on the calling thread.
// The given bytes are the peer's side of the conversation: written into the pair and
// half-closed before the server starts (a peer that sends all it has without waiting for
// answers), the answers read once the server has closed, all on the calling thread, so that
// a session costs no thread switch. The socket buffers are set to 4 MiB, which holds the
// fuzzer's inputs and their answers; an input the buffer does not take is played by a peer
// thread (started once, reused) that writes and reads interleaved.
//
// After every session the harness checks what the SCP promises once an association is
// over: nothing left in incoming/, no association still counted against max-associations,
// no file descriptor more than before. Whatever was stored is removed again, so that every
// session starts from an empty archive (series and study rows stay; they only change how a
// later store of the same study is recorded, not whether it is accepted).
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

namespace divitor::fuzz {

struct SessionResult {
  std::vector<std::uint8_t> answer;  // what the server sent, up to 64 KiB
  std::size_t answerBytes = 0;       // all of it
  std::size_t peerBytesTaken = 0;    // how much of the peer's bytes the server read before it closed
  int stored = 0;                    // instances in the archive when the session ended
  std::string violation;             // empty, or which promise was broken
  // The types of the whole PDUs at the start of answer (0x02 A-ASSOCIATE-AC, 0x03 -RJ,
  // 0x04 P-DATA-TF, 0x06 A-RELEASE-RP, 0x07 A-ABORT).
  std::vector<int> answerPduTypes() const;
};

struct SessionOptions {
  int maxDatasetDepth = 64;  // <scp max-dataset-depth>, as shipped
  bool logToStderr = false;  // the SCP's log lines (debug level) on stderr; else formatted and dropped
};

class ScpSession {
 public:
  // root: an empty folder for the config's archive (created when missing). Throws on setup failure.
  explicit ScpSession(const std::filesystem::path& root, const SessionOptions& options = {});
  ~ScpSession();
  ScpSession(const ScpSession&) = delete;
  ScpSession& operator=(const ScpSession&) = delete;

  SessionResult run(std::span<const std::uint8_t> peerBytes);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Open file descriptors of this process (/proc/self/fd, without the one reading it).
int openFileDescriptors();

}  // namespace divitor::fuzz
