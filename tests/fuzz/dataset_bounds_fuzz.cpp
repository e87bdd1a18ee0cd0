// libFuzzer target for the received-dataset gate: any bytes go through
// checkDatasetBounds (as a Part 10 file or a bare dataset, as the SCP receives them), and
// what it lets through is parsed by DCMTK on a thread with the stack sized for the limits,
// as readReceivedInstance does. A crash in either (a stack overflow included), a sanitizer
// report, a hang or another exception type is a finding: the bounds did not hold.
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>
#include <vector>

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcistrmb.h>
#include <dcmtk/oflog/oflog.h>

#include "core/error/error.h"
#include "core/ingest/dataset_bounds.h"
#include "core/ingest/deep_stack_call.h"

namespace {

// Small limits, so that the fuzzer reaches them; the sanitizers' larger frames are covered
// by parserStackBytes' margin (4 KiB per level against DCMTK's ~1.5 KiB).
divitor::ingest::DatasetLimits fuzzLimits() {
  divitor::ingest::DatasetLimits limits;
  limits.maxDepth = 24;
  limits.maxElements = 20000;
  limits.maxValueLength = 1 << 20;
  return limits;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  OFLog::configure(OFLogger::FATAL_LOG_LEVEL);  // DCMTK's warnings would flood the fuzzer's output
  return 0;
}

// The input's first byte chooses: high bit set, the rest is a whole file (meta header
// included, to fuzz its reading too); else the rest is a dataset behind a valid meta header
// in the transfer syntax the low bits pick, as DCMTK writes every received file.
std::vector<uint8_t> fileOf(const uint8_t* data, size_t size) {
  if (size == 0) return {};
  if ((data[0] & 0x80) != 0) return {data + 1, data + size};
  static const char* const syntaxes[] = {"1.2.840.10008.1.2", "1.2.840.10008.1.2.1", "1.2.840.10008.1.2.2",
                                         "1.2.840.10008.1.2.1.99", "1.2.840.10008.1.2.5", "1.2.840.10008.1.2.4.70"};
  std::string ts = syntaxes[data[0] % 6];
  if (ts.size() % 2) ts += '\0';
  std::vector<uint8_t> file(128, 0);
  const auto put = [&](std::initializer_list<int> bytes) { for (int b : bytes) file.push_back(static_cast<uint8_t>(b)); };
  put({'D', 'I', 'C', 'M', 0x02, 0x00, 0x00, 0x00, 'U', 'L', 0x04, 0x00, static_cast<int>(8 + ts.size()), 0, 0, 0});
  put({0x02, 0x00, 0x10, 0x00, 'U', 'I', static_cast<int>(ts.size()), 0});
  file.insert(file.end(), ts.begin(), ts.end());
  file.insert(file.end(), data + 1, data + size);
  return file;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* input, size_t inputSize) {
  static const divitor::ingest::DatasetLimits limits = fuzzLimits();
  const std::vector<uint8_t> bytes = fileOf(input, inputSize);
  const uint8_t* data = bytes.data();
  const size_t size = bytes.size();
  try {
    divitor::ingest::checkDatasetBounds(std::span<const uint8_t>(data, size), limits, "fuzz");
  } catch (const divitor::Error&) {
    return 0;  // refused with a clear error: DCMTK never sees it
  }
  divitor::ingest::callOnStack(divitor::ingest::parserStackBytes(limits), [&] {
    DcmInputBufferStream in;
    in.setBuffer(data, static_cast<offile_off_t>(size));
    in.setEos();
    DcmFileFormat file;
    file.transferInit();
    (void)file.read(in, EXS_Unknown, EGL_noChange, DCM_MaxReadLength);
    file.transferEnd();
  });
  return 0;
}
