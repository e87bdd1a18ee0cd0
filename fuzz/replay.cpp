// Replays fuzzer inputs through the same harnesses in an ordinary build (no sanitizers,
// no libFuzzer): what an input does to the SCP as shipped, how long it takes, how much
// memory the process reached.
//   divitor-fuzz-replay scp-session|received-dataset FILE...
// Prints one line per file; exits 1 when a session broke a promise (the harness's check).
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz/fuzz_root.h"
#include "fuzz/received_dataset.h"
#include "fuzz/scp_session.h"

namespace {

std::vector<std::uint8_t> bytesOf(const char* file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

long maxRssKib() {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3 || (std::strcmp(argv[1], "scp-session") != 0 && std::strcmp(argv[1], "received-dataset") != 0)) {
    std::fprintf(stderr, "usage: divitor-fuzz-replay scp-session|received-dataset FILE...\n");
    return 2;
  }
  const bool session = std::strcmp(argv[1], "scp-session") == 0;
  divitor::fuzz::SessionOptions options;
  options.logToStderr = std::getenv("DIVITOR_FUZZ_LOG") != nullptr;
  std::unique_ptr<divitor::fuzz::ScpSession> scp;
  std::unique_ptr<divitor::fuzz::ReceivedDataset> dataset;
  if (session) scp = std::make_unique<divitor::fuzz::ScpSession>(divitor::fuzz::fuzzRoot("replay"), options);
  else dataset = std::make_unique<divitor::fuzz::ReceivedDataset>(divitor::fuzz::fuzzRoot("replay"));
  int broken = 0;
  for (int i = 2; i < argc; ++i) {
    const std::vector<std::uint8_t> bytes = bytesOf(argv[i]);
    const auto start = std::chrono::steady_clock::now();
    std::string what, violation;
    if (session) {
      const divitor::fuzz::SessionResult r = scp->run(bytes);
      what = std::to_string(r.answerBytes) + " bytes answered, " + std::to_string(r.stored) + " stored";
      violation = r.violation;
    } else {
      const divitor::fuzz::DatasetResult r = dataset->run(bytes);
      what = r.outcome + (r.message.empty() ? "" : ": " + r.message);
      violation = r.violation;
    }
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    std::printf("%s: %.1f ms, max RSS %ld KiB: %s%s%s\n", argv[i], ms, maxRssKib(), what.c_str(),
                violation.empty() ? "" : "; BROKEN: ", violation.c_str());
    if (!violation.empty()) ++broken;
  }
  return broken == 0 ? 0 : 1;
}
