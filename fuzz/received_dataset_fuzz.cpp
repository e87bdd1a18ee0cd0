// libFuzzer target over the received-dataset path (fuzz/received_dataset.h): the bytes of
// a received instance through the bounds scanner, DCMTK's parse, the header's validation,
// the durable store and its duplicate check. A crash (a parser stack overflow included), a
// sanitizer report, a hang, or a broken promise (an incoming file left behind, a stored
// instance missing, the same bytes not taken as an identical duplicate) is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "fuzz/fuzz_root.h"
#include "fuzz/received_dataset.h"

namespace {
divitor::fuzz::ReceivedDataset* target = nullptr;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  target = new divitor::fuzz::ReceivedDataset(divitor::fuzz::fuzzRoot("received-dataset-fuzz"));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const divitor::fuzz::DatasetResult result = target->run({data, size});
  if (!result.violation.empty()) {
    std::fprintf(stderr, "received-dataset-fuzz: %s\n", result.violation.c_str());
    std::abort();
  }
  return 0;
}
