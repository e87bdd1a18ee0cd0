#pragma once
// A divitor-scp under test: its own temp folder (config, archive, log), a free loopback
// port, started and stopped like the real daemon; plus storescu/echoscu helpers.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "core/archive/sqlite_index.h"
#include "tests/testing/testing.h"

namespace divitor::scp::testing {

namespace fs = std::filesystem;
using divitor::testing::Process;
using divitor::testing::RunResult;

struct ScpSettings {
  std::string scpAttributes = "stable-seconds=\"1\"";  // extra attributes of <scp> (not aet, bind, port, timeouts)
  std::string scpChildren;                             // e.g. <allow calling-aet="CT01"/>
};

class ScpUnderTest {
 public:
  explicit ScpUnderTest(const ScpSettings& settings = {}) : port_(divitor::testing::freeLoopbackPort()) {
    writeConfig(settings);
  }
  ~ScpUnderTest() { process_.reset(); }

  void writeConfig(const ScpSettings& settings) {
    std::ofstream out(config());
    out << "<divitor>\n  <archive root=\"archive\"/>\n  <scp aet=\"DIVITOR\" bind=\"127.0.0.1\" port=\"" << port_
        << "\" network-timeout=\"10s\" stop-timeout=\"3s\" " << settings.scpAttributes << ">"
        << settings.scpChildren << "</scp>\n  <query enabled=\"false\"/>\n  <log level=\"debug\" file=\"scp.log\"/>\n</divitor>\n";
  }

  // Starts the daemon and waits until it accepts connections.
  void start(const std::vector<std::string>& env = {}) {
    process_ = std::make_unique<Process>(
        std::vector<std::string>{divitor::testing::binaryPath("divitor-scp").string(), "--config", config().string()},
        env, dir_.path() / "console.log");
    ASSERT_TRUE(divitor::testing::waitForPort(port_, std::chrono::milliseconds(15000))) << log();
  }
  int stop() {
    const int code = process_ ? process_->stop(std::chrono::milliseconds(15000)) : -1;
    process_.reset();
    return code;
  }
  void kill9() {
    process_->kill(SIGKILL);
    process_->stop(std::chrono::milliseconds(2000));  // reaps it
    process_.reset();
  }
  bool running() { return process_ && process_->running(); }
  int pid() const { return process_ ? process_->pid() : -1; }

  int port() const { return port_; }
  fs::path dir() const { return dir_.path(); }
  fs::path config() const { return dir_.path() / "divitor.xml"; }
  fs::path archive() const { return dir_.path() / "archive"; }
  std::string log() const {
    std::string all;
    for (const char* f : {"console.log", "scp.log"}) {
      if (fs::exists(dir_.path() / f)) all += divitor::testing::readFile(dir_.path() / f);
    }
    return all;
  }
  std::unique_ptr<archive::SqliteIndex> openIndex() const {
    return std::make_unique<archive::SqliteIndex>(archive() / "index.sqlite");
  }

  RunResult storescu(const std::vector<fs::path>& files, const std::vector<std::string>& options = {},
                     const std::string& callingAe = "CT01", const std::string& calledAe = "DIVITOR") const {
    std::vector<std::string> argv{"storescu", "-v", "-aet", callingAe, "-aec", calledAe};
    argv.insert(argv.end(), options.begin(), options.end());
    argv.push_back("127.0.0.1");
    argv.push_back(std::to_string(port_));
    for (const fs::path& f : files) argv.push_back(f.string());
    return divitor::testing::run(argv, std::chrono::seconds(120), {"TCP_NODELAY=1"});
  }
  RunResult echoscu(const std::string& callingAe = "CT01", const std::string& calledAe = "DIVITOR") const {
    return divitor::testing::run({"echoscu", "-v", "-aet", callingAe, "-aec", calledAe, "127.0.0.1", std::to_string(port_)},
                                 std::chrono::seconds(30), {"TCP_NODELAY=1"});
  }

 private:
  divitor::testing::TempDir dir_{"divitor-scp-test"};
  int port_;
  std::unique_ptr<Process> process_;
};

// storescu -v prints one "Received Store Response (STATUS)" per instance, in sending order.
inline std::vector<std::string> storeResponses(const std::string& output) {
  std::vector<std::string> statuses;
  const std::regex re("Received Store Response \\(([^)]*)\\)");
  for (auto it = std::sregex_iterator(output.begin(), output.end(), re); it != std::sregex_iterator(); ++it) {
    statuses.push_back((*it)[1]);
  }
  return statuses;
}

using divitor::testing::countFiles;

using divitor::testing::eventually;

}  // namespace divitor::scp::testing
