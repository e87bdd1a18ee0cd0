#pragma once
// A whole node for the operations tests: divitor-scp (DICOM + query endpoint) and, when
// asked, divitor-renderd, on free loopback ports over a temporary archive; optionally
// started inside a mount namespace of their own (a small tmpfs as the archive), in which
// case the test reaches the archive through /proc/PID/root.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#include "tests/testing/testing.h"

namespace divitor::ops::testing {

namespace fs = std::filesystem;
using divitor::testing::Process;
using divitor::testing::RunResult;

struct NodeSettings {
  std::string archiveAttributes;  // extra attributes of <archive>, e.g. min-free="32MiB"
  std::string logAttributes;      // extra attributes of <log>
  std::string tmpfsSize;          // not empty: the archive is a tmpfs of this size in a mount namespace
};

class Node {
 public:
  explicit Node(NodeSettings settings = {})
      : settings_(std::move(settings)), dicomPort_(divitor::testing::freeLoopbackPort()),
        queryPort_(divitor::testing::freeLoopbackPort()) {
    fs::create_directories(archive());
    divitor::testing::writeFile(
        config(), "<divitor>\n  <archive root=\"archive\" " + settings_.archiveAttributes +
                      "/>\n  <scp aet=\"DIVITOR\" bind=\"127.0.0.1\" port=\"" + std::to_string(dicomPort_) +
                      "\" stable-seconds=\"1\" network-timeout=\"10s\" stop-timeout=\"3s\"/>\n  <query bind=\"127.0.0.1\" port=\"" +
                      std::to_string(queryPort_) + "\"/>\n  <renderd workers=\"1\" poll=\"1s\"/>\n  <log level=\"info\" file=\"{program}.log\" " +
                      settings_.logAttributes + "/>\n</divitor>\n");
  }
  ~Node() {
    renderd_.reset();
    scp_.reset();
  }

  // Starts divitor-scp (in a new mount namespace with the tmpfs when asked) and waits for both ports.
  void startScp(const std::vector<std::string>& env = {}) {
    std::vector<std::string> argv{divitor::testing::binaryPath("divitor-scp").string(), "--config", config().string()};
    if (!settings_.tmpfsSize.empty()) {
      // unshare execs sh, sh execs the daemon: the Process's pid is the daemon's.
      argv = {"unshare", "-m", "--propagation", "private", "sh", "-c",
              "mount -t tmpfs -o size=" + settings_.tmpfsSize + " tmpfs '" + archive().string() + "' && exec \"$0\" \"$@\"",
              argv[0], argv[1], argv[2]};
    }
    scp_ = std::make_unique<Process>(argv, env, dir() / "scp-console.log");
    ASSERT_TRUE(divitor::testing::waitForPort(dicomPort_, std::chrono::milliseconds(15000))) << log("scp-console.log");
    ASSERT_TRUE(divitor::testing::waitForPort(queryPort_, std::chrono::milliseconds(15000))) << log("scp-console.log");
  }
  // argv run inside the SCP's mount namespace when it has one (nsenter execs it: same pid).
  std::vector<std::string> inNamespace(std::vector<std::string> argv) const {
    if (!settings_.tmpfsSize.empty() && scp_)
      argv.insert(argv.begin(), {"nsenter", "--mount=/proc/" + std::to_string(scp_->pid()) + "/ns/mnt", "--"});
    return argv;
  }
  // divitor-renderd over the same archive.
  void startRenderd() {
    renderd_ = std::make_unique<Process>(
        inNamespace({divitor::testing::binaryPath("divitor-renderd").string(), "--config", config().string()}),
        std::vector<std::string>{}, dir() / "renderd-console.log");
  }
  int stopRenderd() {
    const int code = renderd_ ? renderd_->stop(std::chrono::milliseconds(15000)) : -1;
    renderd_.reset();
    return code;
  }
  int stopScp() {
    const int code = scp_ ? scp_->stop(std::chrono::milliseconds(15000)) : -1;
    scp_.reset();
    return code;
  }
  Process& scp() { return *scp_; }

  fs::path dir() const { return tmp_.path(); }
  fs::path config() const { return dir() / "divitor.xml"; }
  fs::path archive() const { return dir() / "archive"; }
  // The archive as the daemons see it (through the SCP's mount namespace when it has one).
  fs::path archiveSeen() const {
    if (settings_.tmpfsSize.empty() || !scp_) return archive();
    return fs::path("/proc/" + std::to_string(scp_->pid()) + "/root") / archive().relative_path();
  }
  int dicomPort() const { return dicomPort_; }
  int queryPort() const { return queryPort_; }
  std::string log(const std::string& name) const {
    for (const fs::path& p : {dir() / name, archiveSeen().parent_path() / name})
      if (fs::exists(p)) return divitor::testing::readFile(p);
    return "";
  }
  std::string logs() const {
    return log("scp-console.log") + log("divitor-scp.log") + log("renderd-console.log") + log("divitor-renderd.log");
  }

  RunResult storescu(const std::vector<fs::path>& files) const {
    std::vector<std::string> argv{"storescu", "-v", "-nh", "-aet", "CT01", "-aec", "DIVITOR", "127.0.0.1",
                                  std::to_string(dicomPort_)};
    for (const fs::path& f : files) argv.push_back(f.string());
    return divitor::testing::run(argv, std::chrono::seconds(120), {"TCP_NODELAY=1"});
  }
  RunResult echoscu() const {
    return divitor::testing::run({"echoscu", "-aet", "CT01", "-aec", "DIVITOR", "127.0.0.1", std::to_string(dicomPort_)},
                                 std::chrono::seconds(30), {"TCP_NODELAY=1"});
  }
  // `divitor clinic add [--lab] NAME`: the key it printed.
  std::string addKey(const std::string& name, bool lab) const {
    std::vector<std::string> argv{divitor::testing::binaryPath("divitor").string(), "clinic", "add", name, "--config",
                                  config().string()};
    if (lab) argv.push_back("--lab");
    RunResult r = divitor::testing::run(inNamespace(argv), std::chrono::seconds(30));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    while (!r.out.empty() && (r.out.back() == '\n' || r.out.back() == '\r')) r.out.pop_back();
    return r.out;
  }

  struct Http {
    int status = 0;
    std::string body;
  };
  Http get(const std::string& path, const std::string& key = "") const {
    const fs::path body = dir() / "http.body";
    fs::remove(body);
    std::vector<std::string> argv{"curl", "-sS", "--max-time", "20", "-o", body.string(), "-w", "%{http_code}"};
    if (!key.empty()) argv.insert(argv.end(), {"-H", "Authorization: Bearer " + key});
    argv.push_back("http://127.0.0.1:" + std::to_string(queryPort_) + path);
    const RunResult r = divitor::testing::run(argv, std::chrono::seconds(30));
    Http h;
    h.status = std::atoi(r.out.c_str());
    if (fs::exists(body)) h.body = divitor::testing::readFile(body);
    return h;
  }

 private:
  divitor::testing::TempDir tmp_{"divitor-ops"};
  NodeSettings settings_;
  int dicomPort_, queryPort_;
  std::unique_ptr<Process> scp_, renderd_;
};

// The value of one sample line "NAME{LABELS} VALUE" of a Prometheus text page; -1 when absent.
inline double sample(const std::string& page, const std::string& series) {
  const std::string prefix = "\n" + series + " ";
  const std::string text = "\n" + page;
  const auto at = text.find(prefix);
  if (at == std::string::npos) return -1;
  return std::stod(text.substr(at + prefix.size()));
}

// storescu -v prints one "Received Store Response (STATUS)" per instance, in sending order.
inline std::vector<std::string> storeStatuses(const RunResult& r) {
  const std::string output = r.out + r.err;
  std::vector<std::string> statuses;
  const std::regex re("Received Store Response \\(([^)]*)\\)");
  for (auto it = std::sregex_iterator(output.begin(), output.end(), re); it != std::sregex_iterator(); ++it)
    statuses.push_back((*it)[1]);
  return statuses;
}

}  // namespace divitor::ops::testing
