#include "fuzz/scp_session.h"

#include <dirent.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <dcmtk/config/osconfig.h>
#include <dcmtk/oflog/oflog.h>
#include <spdlog/sinks/null_sink.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "core/archive/disk_floor.h"
#include "core/archive/sqlite_index.h"
#include "core/config/config.h"
#include "core/ingest/durable_store.h"
#include "core/metrics/registry.h"
#include "scp/scp_metrics.h"
#include "scp/storage_server.h"
#include "scp/storage_service.h"
#include "fuzz/fuzz_archive.h"

namespace divitor::fuzz {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kAnswerKept = 64 * 1024;
// The peer gives up on a server that neither reads nor answers for this long; the fuzzer's
// own -timeout (a hang) is the finding then, not this.
constexpr int kPeerPatienceMs = 60000;
constexpr int kSocketBuffer = 4 << 20;  // net.core.wmem_max's default; the kernel caps it there

bool emptyFolder(const fs::path& folder) {
  std::error_code ec;
  return fs::directory_iterator(folder, ec) == fs::directory_iterator();
}

std::string describeFolder(const fs::path& folder) {
  std::string names;
  std::error_code ec;
  for (const auto& entry : fs::recursive_directory_iterator(folder, ec)) names += " " + entry.path().filename().string();
  return names;
}

}  // namespace

int openFileDescriptors() {
  DIR* dir = ::opendir("/proc/self/fd");
  if (dir == nullptr) return -1;
  int count = 0;
  while (const dirent* entry = ::readdir(dir)) {
    if (entry->d_name[0] != '.') ++count;
  }
  ::closedir(dir);
  return count - 1;  // the directory's own descriptor
}

std::vector<int> SessionResult::answerPduTypes() const {
  std::vector<int> types;
  std::size_t at = 0;
  while (at + 6 <= answer.size()) {
    const std::uint64_t length = (std::uint64_t{answer[at + 2]} << 24) | (std::uint64_t{answer[at + 3]} << 16) |
                                 (std::uint64_t{answer[at + 4]} << 8) | answer[at + 5];
    if (at + 6 + length > answer.size()) break;
    types.push_back(answer[at]);
    at += 6 + static_cast<std::size_t>(length);
  }
  return types;
}

// The peer's side: one thread for the harness's life, handed one connection at a time.
class Peer {
 public:
  Peer() : thread_([this] { loop(); }) {}
  ~Peer() {
    {
      std::lock_guard lock(mutex_);
      quit_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }

  void begin(int fd, std::span<const std::uint8_t> bytes, SessionResult& result) {
    std::lock_guard lock(mutex_);
    fd_ = fd;
    bytes_ = bytes;
    result_ = &result;
    busy_ = true;
    wake_.notify_all();
  }
  void wait() {
    std::unique_lock lock(mutex_);
    wake_.wait(lock, [this] { return !busy_; });
  }

  // After the server closed its end: what it left in the socket.
  static void readAnswer(int fd, SessionResult& result) {
    unsigned char buffer[16384];
    for (;;) {
      const ssize_t n = ::recv(fd, buffer, sizeof buffer, MSG_DONTWAIT);
      if (n <= 0) return;
      keep(result, buffer, static_cast<std::size_t>(n));
    }
  }
  static void keep(SessionResult& result, const unsigned char* data, std::size_t n) {
    result.answerBytes += n;
    const std::size_t room = kAnswerKept - result.answer.size();
    result.answer.insert(result.answer.end(), data, data + std::min(n, room));
  }

 private:
  void loop() {
    for (;;) {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return busy_ || quit_; });
      if (quit_) return;
      const int fd = fd_;
      const std::span<const std::uint8_t> bytes = bytes_;
      SessionResult& result = *result_;
      lock.unlock();
      converse(fd, bytes, result);
      ::close(fd);
      lock.lock();
      busy_ = false;
      wake_.notify_all();
    }
  }

  // Writes every byte (or until the server stops reading), half-closes, and reads the
  // server's answers until it closes: reading and writing interleaved, so that neither side
  // waits on a full socket buffer.
  static void converse(int fd, std::span<const std::uint8_t> bytes, SessionResult& result) {
    std::size_t sent = 0;
    bool writing = true;
    if (bytes.empty()) {
      ::shutdown(fd, SHUT_WR);
      writing = false;
    }
    unsigned char buffer[16384];
    for (;;) {
      pollfd p{fd, static_cast<short>(POLLIN | (writing ? POLLOUT : 0)), 0};
      const int ready = ::poll(&p, 1, kPeerPatienceMs);
      if (ready < 0 && errno == EINTR) continue;
      if (ready <= 0) break;
      if (writing && (p.revents & (POLLOUT | POLLERR | POLLHUP)) != 0) {
        const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
        if (n > 0) sent += static_cast<std::size_t>(n);
        if ((n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) || sent == bytes.size()) {
          ::shutdown(fd, SHUT_WR);
          writing = false;
        }
      }
      if ((p.revents & (POLLIN | POLLERR | POLLHUP)) != 0) {
        const ssize_t n = ::recv(fd, buffer, sizeof buffer, MSG_DONTWAIT);
        if (n == 0) break;
        if (n < 0) {
          if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) continue;
          break;  // reset by the server
        }
        keep(result, buffer, static_cast<std::size_t>(n));
      }
    }
    result.peerBytesTaken = sent;
  }

  std::mutex mutex_;
  std::condition_variable wake_;
  bool busy_ = false, quit_ = false;
  int fd_ = -1;
  std::span<const std::uint8_t> bytes_;
  SessionResult* result_ = nullptr;
  std::thread thread_;
};

struct ScpSession::Impl {
  Impl(const fs::path& root, const SessionOptions& options)
      : archive(fuzzArchive(root)),
        index(archive.indexPath()),
        store(archive, index, config::DuplicatePolicy::Reject),
        metrics(registry),
        floor(archive.root, 0),
        service(scpConfig(options), store, metrics, floor),
        server(service) {
    store.setDatasetLimits({scp().maxDatasetDepth, scp().maxDatasetElements, scp().maxElementLength, scp().maxInflatedSize});
    store.recover();  // creates incoming/ and dicom/
    server.open();
  }

  static config::ScpConfig scpConfig(const SessionOptions& options) {
    config::ScpConfig s;
    s.aet = "DIVITOR";
    s.bind = "127.0.0.1";
    s.port = 0;  // an ephemeral port nobody connects to: the harness hands connections in
    s.sopClasses = config::defaultSopClasses();
    s.maxDatasetDepth = options.maxDatasetDepth;
    // The peer half-closes after its last byte, so no wait below ends on a timeout unless
    // the server failed to notice the end; then the fuzzer's -timeout reports it.
    s.artimTimeout = std::chrono::seconds(5);
    s.networkTimeout = std::chrono::seconds(5);
    s.idleTimeout = std::chrono::seconds(5);
    return s;
  }
  const config::ScpConfig& scp() const { return service.scp(); }

  // Leaves the archive as it was before the session.
  void removeStored() {
    if (!emptyFolder(archive.dicomDir())) removeStoredInstances(index, archive);
  }

  config::ArchiveConfig archive;
  archive::SqliteIndex index;
  ingest::DurableStore store;
  metrics::Registry registry;
  scp::ScpMetrics metrics;
  archive::DiskFloor floor;
  scp::StorageService service;
  scp::StorageServer server;
  Peer peer;  // last: its thread stops before the server goes
};

ScpSession::ScpSession(const fs::path& root, const SessionOptions& options) {
  // Nagle means nothing on a socket pair, and DCMTK fails the association's setup when its
  // setsockopt(TCP_NODELAY) is refused there (the daemon sets TCP_NODELAY=1; tests do too).
  ::unsetenv("TCP_NODELAY");
  OFLog::configure(OFLogger::FATAL_LOG_LEVEL);  // DCMTK's own warnings would flood the output
  std::shared_ptr<spdlog::sinks::sink> sink;
  if (options.logToStderr) sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
  else sink = std::make_shared<spdlog::sinks::null_sink_mt>();
  auto logger = std::make_shared<spdlog::logger>("divitor-scp", sink);
  logger->set_level(spdlog::level::debug);  // every log line is formatted, as in the daemon at debug
  spdlog::set_default_logger(logger);
  impl_ = std::make_unique<Impl>(root, options);
}

ScpSession::~ScpSession() = default;

SessionResult ScpSession::run(std::span<const std::uint8_t> peerBytes) {
  SessionResult result;
  const int fdsBefore = openFileDescriptors();
  int pair[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, pair) != 0) {
    throw std::runtime_error(std::string("socketpair: ") + std::strerror(errno));
  }
  // The socket buffers take the whole input and the server's answers (16-64 KiB inputs:
  // answers are of the same order): the peer's bytes and its half-close are written before
  // the server starts, and the answers read after it is done, all on this thread, so that a
  // session needs no thread switch. An input the buffer does not take goes to the peer thread.
  const int buffer = kSocketBuffer;
  ::setsockopt(pair[0], SOL_SOCKET, SO_SNDBUF, &buffer, sizeof buffer);
  ::setsockopt(pair[1], SOL_SOCKET, SO_SNDBUF, &buffer, sizeof buffer);
  std::size_t sent = 0;
  while (sent < peerBytes.size()) {
    const ssize_t n = ::send(pair[1], peerBytes.data() + sent, peerBytes.size() - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  if (sent == peerBytes.size()) {
    ::shutdown(pair[1], SHUT_WR);
    impl_->server.serveConnection(pair[0], "fuzz-peer");
    Peer::readAnswer(pair[1], result);
    result.peerBytesTaken = sent;
    ::close(pair[1]);
  } else {
    impl_->peer.begin(pair[1], peerBytes, result);
    impl_->server.serveConnection(pair[0], "fuzz-peer");
    impl_->peer.wait();
  }

  std::error_code ec;
  int stored = 0;
  for (auto it = fs::recursive_directory_iterator(impl_->archive.dicomDir(), ec); it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (it->is_regular_file()) ++stored;
  }
  result.stored = stored;
  if (!emptyFolder(impl_->archive.incomingDir())) {
    result.violation = "incoming/ is not empty after the association ended:" + describeFolder(impl_->archive.incomingDir());
  } else if (impl_->service.active() != 0) {
    result.violation = std::to_string(impl_->service.active()) + " association(s) still counted against max-associations";
  }
  impl_->removeStored();
  if (!emptyFolder(impl_->archive.incomingDir())) {  // so that one finding does not cascade
    fs::remove_all(impl_->archive.incomingDir());
    fs::create_directories(impl_->archive.incomingDir());
  }
  const int fdsAfter = openFileDescriptors();
  if (result.violation.empty() && fdsAfter != fdsBefore) {
    result.violation = "file descriptors: " + std::to_string(fdsBefore) + " before the session, " + std::to_string(fdsAfter) + " after";
  }
  return result;
}

}  // namespace divitor::fuzz
