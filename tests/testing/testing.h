#pragma once
// Helpers shared by the tests: where the shared data is, temporary folders, free
// loopback ports, and child processes that are always cleaned up.
#include <chrono>
#include <thread>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace divitor::testing {

// ../shared/data relative to the repository root, or nullopt when absent.
std::optional<std::filesystem::path> sharedDataDir();
// True when the run is CI's (CI=true): there, missing shared data fails instead of skipping.
bool inCi();
// data / sub, or data itself for an empty sub.
std::filesystem::path sharedSub(const std::filesystem::path& data, const std::string& sub);
// The shared-data folder `sub` ("" for ../shared/data itself) as `var`; absent, the test
// skips with a clear message, or fails under CI (a suite must not pass by skipping there).
#define DIVITOR_REQUIRE_SHARED(var, sub)                                                          \
  const auto var##_opt = ::divitor::testing::sharedDataDir();                                     \
  if (!var##_opt || !std::filesystem::is_directory(::divitor::testing::sharedSub(*var##_opt, sub))) { \
    if (::divitor::testing::inCi()) FAIL() << "../shared/data/" << (sub) << " is absent under CI";  \
    GTEST_SKIP() << "../shared/data/" << (sub) << " is absent: real-file tests not run";           \
  }                                                                                               \
  const std::filesystem::path var = ::divitor::testing::sharedSub(*var##_opt, sub)
#define DIVITOR_REQUIRE_SHARED_DATA(var) DIVITOR_REQUIRE_SHARED(var, "")

std::filesystem::path sourceDir();
std::filesystem::path binaryDir();
// A built binary of this project, e.g. "divitor", "divitor-scp".
std::filesystem::path binaryPath(const std::string& name);

// A fresh directory under the system temp dir, removed with everything in it on destruction.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "divitor-test");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// A TCP port on 127.0.0.1 that was free a moment ago (bind to port 0, read it back).
int freeLoopbackPort();

struct RunResult {
  int exitCode = -1;  // -1 when killed by a signal or timed out
  std::string out, err;
};
// Runs a command to completion (argv[0] looked up in PATH), with a time limit after
// which it is killed. extraEnv entries are "NAME=value".
RunResult run(const std::vector<std::string>& argv, std::chrono::seconds timeout = std::chrono::seconds(120),
              const std::vector<std::string>& extraEnv = {});

// A background process (a server under test). Killed (SIGTERM, then SIGKILL) on destruction.
class Process {
 public:
  Process(const std::vector<std::string>& argv, const std::vector<std::string>& extraEnv = {},
          const std::filesystem::path& logFile = {});
  ~Process();
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  int pid() const { return pid_; }
  bool running();
  void kill(int signal);
  // Sends SIGTERM and waits up to timeout; returns the exit code (-1 if it had to be killed).
  int stop(std::chrono::milliseconds timeout = std::chrono::milliseconds(10000));

 private:
  int pid_ = -1;
  std::optional<int> status_;
};

// Polls pred() every 100 ms until it holds or the timeout passes; returns its last value.
template <class Pred>
bool eventually(Pred pred, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return pred();
}

// Polls until a TCP connection to 127.0.0.1:port succeeds or the timeout passes.
bool waitForPort(int port, std::chrono::milliseconds timeout = std::chrono::milliseconds(10000));

std::string readFile(const std::filesystem::path& path);
// Regular files under dir, recursively (with extension, e.g. ".dcm": only those); 0 when dir is absent.
size_t countFiles(const std::filesystem::path& dir, const std::string& extension = "");
void writeFile(const std::filesystem::path& path, const std::string& bytes);

}  // namespace divitor::testing
