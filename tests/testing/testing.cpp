#include "tests/testing/testing.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace divitor::testing {

namespace fs = std::filesystem;

namespace {
// DCMTK clients and servers started by the tests wait ~40 ms per C-STORE on a delayed
// ACK without it; set once for every child process.
[[maybe_unused]] const bool kNoDelay = [] { return ::setenv("TCP_NODELAY", "1", 0) == 0; }();
}  // namespace

// The environment overrides the folders compiled in (e.g. to run a copied test binary).
fs::path sourceDir() {
  const char* dir = std::getenv("DIVITOR_SOURCE_DIR");
  return dir ? fs::path(dir) : fs::path(DIVITOR_SOURCE_DIR_DEFAULT);
}

fs::path binaryDir() {
  const char* dir = std::getenv("DIVITOR_BINARY_DIR");
  return dir ? fs::path(dir) : fs::path(DIVITOR_BINARY_DIR_DEFAULT);
}

fs::path binaryPath(const std::string& name) {
  for (const char* sub : {"cli", "scp", "renderd", ""}) {
    fs::path p = binaryDir() / sub / name;
    if (fs::exists(p)) return p;
  }
  throw std::runtime_error("binary not built: " + name);
}

std::optional<fs::path> sharedDataDir() {
  fs::path p = sourceDir() / ".." / "shared" / "data";
  if (!fs::is_directory(p)) return std::nullopt;
  return fs::canonical(p);
}

bool inCi() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

fs::path sharedSub(const fs::path& data, const std::string& sub) { return sub.empty() ? data : data / sub; }

TempDir::TempDir(const std::string& prefix) {
  std::string templ = (fs::temp_directory_path() / (prefix + "-XXXXXX")).string();
  if (!mkdtemp(templ.data())) throw std::runtime_error("mkdtemp failed: " + templ);
  path_ = templ;
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

int freeLoopbackPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::runtime_error("socket() failed");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    throw std::runtime_error("bind() to 127.0.0.1:0 failed");
  }
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  ::close(fd);
  return ntohs(addr.sin_port);
}

namespace {

std::vector<char*> cStrings(std::vector<std::string>& strings) {
  std::vector<char*> out;
  for (auto& s : strings) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

std::vector<std::string> environmentWith(const std::vector<std::string>& extraEnv) {
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) env.emplace_back(*e);
  for (const auto& extra : extraEnv) {
    const std::string name = extra.substr(0, extra.find('=') + 1);
    std::erase_if(env, [&](const std::string& s) { return s.rfind(name, 0) == 0; });
    env.push_back(extra);
  }
  return env;
}

void readAvailable(int fd, std::string& into, bool& open) {
  char buf[65536];
  const ssize_t n = ::read(fd, buf, sizeof buf);
  if (n > 0) into.append(buf, static_cast<size_t>(n));
  else if (n == 0 || (n < 0 && errno != EINTR && errno != EAGAIN)) open = false;
}

}  // namespace

RunResult run(const std::vector<std::string>& argvIn, std::chrono::seconds timeout,
              const std::vector<std::string>& extraEnv) {
  int outPipe[2], errPipe[2];
  if (::pipe(outPipe) != 0 || ::pipe(errPipe) != 0) throw std::runtime_error("pipe() failed");
  std::vector<std::string> argv = argvIn;
  std::vector<std::string> env = environmentWith(extraEnv);
  auto cArgv = cStrings(argv);
  auto cEnv = cStrings(env);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork() failed");
  if (pid == 0) {
    ::dup2(outPipe[1], 1);
    ::dup2(errPipe[1], 2);
    ::close(outPipe[0]);
    ::close(errPipe[0]);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, 0);
    ::execvpe(cArgv[0], cArgv.data(), cEnv.data());
    std::fprintf(stderr, "exec %s: %s\n", cArgv[0], std::strerror(errno));
    ::_exit(127);
  }
  ::close(outPipe[1]);
  ::close(errPipe[1]);
  RunResult result;
  bool outOpen = true, errOpen = true;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  bool timedOut = false;
  while (outOpen || errOpen) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timedOut = true;
      ::kill(pid, SIGKILL);
      break;
    }
    pollfd fds[2] = {{outPipe[0], POLLIN, 0}, {errPipe[0], POLLIN, 0}};
    if (!outOpen) fds[0].fd = -1;
    if (!errOpen) fds[1].fd = -1;
    if (::poll(fds, 2, static_cast<int>(std::min<long>(left.count(), 1000))) <= 0) continue;
    if (fds[0].revents) readAvailable(outPipe[0], result.out, outOpen);
    if (fds[1].revents) readAvailable(errPipe[0], result.err, errOpen);
  }
  ::close(outPipe[0]);
  ::close(errPipe[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!timedOut && WIFEXITED(status)) result.exitCode = WEXITSTATUS(status);
  if (timedOut) result.err += "\n[timed out after " + std::to_string(timeout.count()) + " s]";
  return result;
}

Process::Process(const std::vector<std::string>& argvIn, const std::vector<std::string>& extraEnv,
                 const fs::path& logFile) {
  std::vector<std::string> argv = argvIn;
  std::vector<std::string> env = environmentWith(extraEnv);
  auto cArgv = cStrings(argv);
  auto cEnv = cStrings(env);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork() failed");
  if (pid == 0) {
    if (!logFile.empty()) {
      const int fd = ::open(logFile.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
      }
    }
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, 0);
    ::execvpe(cArgv[0], cArgv.data(), cEnv.data());
    ::_exit(127);
  }
  pid_ = pid;
}

Process::~Process() {
  if (pid_ > 0 && !status_) stop(std::chrono::milliseconds(5000));
}

bool Process::running() {
  if (status_) return false;
  int status = 0;
  if (::waitpid(pid_, &status, WNOHANG) == pid_) {
    status_ = status;
    return false;
  }
  return true;
}

void Process::kill(int signal) {
  if (running()) ::kill(pid_, signal);
}

int Process::stop(std::chrono::milliseconds timeout) {
  if (running()) {
    ::kill(pid_, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (running() && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (running()) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
      status_ = status;
      return -1;
    }
  }
  if (!status_) return -1;
  return WIFEXITED(*status_) ? WEXITSTATUS(*status_) : -1;
}

bool waitForPort(int port, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = htons(static_cast<uint16_t>(port));
    const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
    ::close(fd);
    if (ok) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  return false;
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

size_t countFiles(const fs::path& dir, const std::string& extension) {
  size_t n = 0;
  if (!fs::exists(dir)) return 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file() && (extension.empty() || e.path().extension() == extension)) ++n;
  }
  return n;
}

void writeFile(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace divitor::testing
