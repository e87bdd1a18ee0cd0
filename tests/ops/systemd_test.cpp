// The daemons under a service manager: READY=1 once listening, WATCHDOG=1 while alive,
// STOPPING=1 at SIGTERM (sd_notify over NOTIFY_SOCKET, as systemd's Type=notify reads it);
// SIGHUP reopens the log file; under the journal, console lines carry <N> priorities.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <thread>

#include "tests/ops/ops_node.h"

namespace divitor::ops::testing {
namespace {

// A datagram socket where the daemon's sd_notify messages arrive.
class NotifySocket {
 public:
  explicit NotifySocket(const std::filesystem::path& path) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", path.c_str());
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0) << path;
    timeval tv{0, 200000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~NotifySocket() {
    ::close(fd_);
    std::filesystem::remove(path_);
  }
  // Every message received until `until` holds for the collected ones or the timeout passes.
  template <class Pred>
  std::vector<std::string> collect(Pred until, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline && !until(messages_)) {
      char buf[4096];
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n > 0) messages_.emplace_back(buf, static_cast<std::size_t>(n));
    }
    return messages_;
  }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  std::vector<std::string> messages_;
};

std::size_t countStarting(const std::vector<std::string>& messages, const std::string& prefix) {
  std::size_t n = 0;
  for (const auto& m : messages) n += m.rfind(prefix, 0) == 0 ? 1 : 0;
  return n;
}

TEST(Systemd, ScpNotifiesReadyWatchdogAndStoppingAndLogsForTheJournal) {
  Node node;
  const auto socketPath = node.dir() / "notify.sock";
  NotifySocket notify(socketPath);
  // JOURNAL_STREAM names the console file the daemon's stderr goes to, as systemd does.
  divitor::testing::writeFile(node.dir() / "scp-console.log", "");
  struct stat st {};
  ASSERT_EQ(::stat((node.dir() / "scp-console.log").c_str(), &st), 0);
  node.startScp({"NOTIFY_SOCKET=" + socketPath.string(), "WATCHDOG_USEC=4000000",
                 "JOURNAL_STREAM=" + std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino)});
  const auto messages = notify.collect(
      [](const std::vector<std::string>& m) { return countStarting(m, "WATCHDOG=1") >= 2; }, std::chrono::seconds(10));
  ASSERT_GE(countStarting(messages, "READY=1"), 1u) << node.logs();
  EXPECT_GE(countStarting(messages, "WATCHDOG=1"), 2u);
  EXPECT_LT(std::find_if(messages.begin(), messages.end(), [](const std::string& m) { return m.rfind("READY=1", 0) == 0; }) -
                messages.begin(),
            std::find_if(messages.begin(), messages.end(), [](const std::string& m) { return m == "WATCHDOG=1"; }) -
                messages.begin());

  // SIGHUP after logrotate moved the file: a new file, and the daemon says it reloaded.
  std::filesystem::rename(node.dir() / "divitor-scp.log", node.dir() / "divitor-scp.log.1");
  ::kill(node.scp().pid(), SIGHUP);
  const auto reloaded = notify.collect(
      [](const std::vector<std::string>& m) { return countStarting(m, "RELOADING=1") >= 1 && countStarting(m, "READY=1") >= 2; },
      std::chrono::seconds(10));
  EXPECT_GE(countStarting(reloaded, "RELOADING=1"), 1u);
  ASSERT_EQ(node.echoscu().exitCode, 0);
  const std::string reopened = node.log("divitor-scp.log");
  EXPECT_NE(reopened.find("SIGHUP: log file reopened"), std::string::npos) << reopened;
  EXPECT_NE(reopened.find("association request from 'CT01'"), std::string::npos) << reopened;
  EXPECT_EQ(reopened.find("listen DICOM C-STORE"), std::string::npos) << "the old lines went to the new file";
  EXPECT_NE(node.log("divitor-scp.log.1").find("listen DICOM C-STORE"), std::string::npos);

  EXPECT_EQ(node.stopScp(), 0);
  const auto stopped = notify.collect(
      [](const std::vector<std::string>& m) { return countStarting(m, "STOPPING=1") >= 1; }, std::chrono::seconds(5));
  EXPECT_EQ(countStarting(stopped, "STOPPING=1"), 1u);

  // Console lines for the journal: "<N>level message", no timestamp; the file keeps its timestamps.
  const std::string console = node.log("scp-console.log");
  EXPECT_NE(console.find("<6>info divitor-scp "), std::string::npos) << console;
  EXPECT_NE(console.find("<4>warning listen DICOM C-STORE: 127.0.0.1:"), std::string::npos) << console;
  EXPECT_EQ(console.find("\n20"), std::string::npos) << "a timestamp in the journal's lines: " << console;
  EXPECT_TRUE(std::regex_search(reopened, std::regex("^20[0-9]{2}-[0-9]{2}-[0-9]{2}T"))) << reopened;
}

// The watchdog vouches for the DICOM listener, not only for the thread that sends it: a
// listener that stops turning (injected) stops the WATCHDOG=1 messages, and says why.
TEST(Systemd, ScpWithholdsTheWatchdogWhenItsDicomListenerIsStuck) {
  Node node;
  const auto socketPath = node.dir() / "notify.sock";
  NotifySocket notify(socketPath);
  // WatchdogSec 4 s: pings every 0.5 s, a loop is stuck after 2 s without a turn.
  node.startScp({"NOTIFY_SOCKET=" + socketPath.string(), "WATCHDOG_USEC=4000000",
                 "DIVITOR_FAULT=stall-listener-after-ms:3000"});
  const auto before = notify.collect(
      [](const std::vector<std::string>& m) { return countStarting(m, "WATCHDOG=1") >= 3; }, std::chrono::seconds(10));
  ASSERT_GE(countStarting(before, "WATCHDOG=1"), 3u) << node.logs();
  ASSERT_TRUE(divitor::testing::eventually(
      [&] { return node.log("divitor-scp.log").find("watchdog: not vouching") != std::string::npos; },
      std::chrono::seconds(15)))
      << node.logs();
  const std::string log = node.log("divitor-scp.log");
  EXPECT_NE(log.find("stuck dicom-listener for "), std::string::npos) << log;
  EXPECT_EQ(log.find("stuck query-endpoint"), std::string::npos) << "only the stalled loop is named: " << log;
  // What was sent before the line is read now (the socket's 200 ms receive timeout ends
  // the drain); from here on, no ping: 3 s of silence where 6 were due.
  const std::size_t pings = countStarting(notify.collect([](const auto&) { return false; }, std::chrono::milliseconds(500)),
                                          "WATCHDOG=1");
  const auto after = notify.collect([](const auto&) { return false; }, std::chrono::seconds(3));
  EXPECT_EQ(countStarting(after, "WATCHDOG=1"), pings) << "a ping while the listener is stuck";
  EXPECT_EQ(node.stopScp(), 0) << node.logs();
}

TEST(Systemd, WithoutAServiceManagerNothingIsSentAndConsoleLinesKeepTheirTime) {
  Node node;
  node.startScp();
  ASSERT_EQ(node.echoscu().exitCode, 0);
  EXPECT_EQ(node.stopScp(), 0);
  const std::string console = node.log("scp-console.log");
  EXPECT_TRUE(std::regex_search(console, std::regex("^20[0-9]{2}-[0-9]{2}-[0-9]{2}T[0-9:.]+ info divitor-scp "))) << console;
  EXPECT_EQ(console.find("<6>"), std::string::npos) << console;
  EXPECT_EQ(console.find("sd_notify"), std::string::npos) << console;
}

TEST(Systemd, RenderdNotifiesReadyAndWatchdogFromItsLoop) {
  Node node;
  const auto socketPath = node.dir() / "notify.sock";
  NotifySocket notify(socketPath);
  auto env = std::vector<std::string>{"NOTIFY_SOCKET=" + socketPath.string(), "WATCHDOG_USEC=2000000"};
  divitor::testing::Process renderd({divitor::testing::binaryPath("divitor-renderd").string(), "--config",
                                     node.config().string()},
                                    env, node.dir() / "renderd-console.log");
  const auto messages = notify.collect(
      [](const std::vector<std::string>& m) { return countStarting(m, "WATCHDOG=1") >= 3; }, std::chrono::seconds(10));
  EXPECT_EQ(countStarting(messages, "READY=1"), 1u) << node.logs();
  EXPECT_GE(countStarting(messages, "WATCHDOG=1"), 3u) << node.logs();
  EXPECT_EQ(renderd.stop(std::chrono::milliseconds(10000)), 0);
  const auto stopped = notify.collect(
      [](const std::vector<std::string>& m) { return countStarting(m, "STOPPING=1") >= 1; }, std::chrono::seconds(3));
  EXPECT_EQ(countStarting(stopped, "STOPPING=1"), 1u);
}

}  // namespace
}  // namespace divitor::ops::testing
