// libFuzzer target over divitor-scp's network input: the input is the peer's side of one
// connection (A-ASSOCIATE-RQ, P-DATA-TF with DIMSE commands and datasets, A-RELEASE-RQ,
// A-ABORT, or anything else), played into the SCP's own association handling
// (fuzz/scp_session.h). A crash, a sanitizer report, a hang (-timeout), or a broken
// promise after the association (incoming/ not empty, an association still counted, a
// file descriptor leaked) is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "fuzz/fuzz_root.h"
#include "fuzz/scp_session.h"

namespace {
divitor::fuzz::ScpSession* session = nullptr;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  divitor::fuzz::SessionOptions options;
  options.logToStderr = std::getenv("DIVITOR_FUZZ_LOG") != nullptr;
  session = new divitor::fuzz::ScpSession(divitor::fuzz::fuzzRoot("scp-session-fuzz"), options);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const divitor::fuzz::SessionResult result = session->run({data, size});
  if (!result.violation.empty()) {
    std::fprintf(stderr, "scp-session-fuzz: %s\n", result.violation.c_str());
    std::abort();
  }
  return 0;
}
