// libFuzzer target for the DICOM reader: any bytes go through InstanceFile::fromBuffer
// and every frame through decodeHu. Anything but a divitor::Error (a crash, a sanitizer
// report, another exception type, a hang) is a finding.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <dcmtk/oflog/oflog.h>

#include "core/dicom/instance_file.h"
#include "core/error/error.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  OFLog::configure(OFLogger::FATAL_LOG_LEVEL);  // DCMTK's warnings would flood the fuzzer's output
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const auto file = divitor::dicom::InstanceFile::fromBuffer(std::span<const uint8_t>(data, size), "fuzz.dcm");
    // Cap the work per input: a valid header may declare many large frames. Frames over
    // 16 Mpixel are not decoded here (the caller's output buffer alone would pass the
    // fuzzer's malloc limit); the reader's own buffers are not touched before decoding.
    const size_t frames = std::min<size_t>(file.frameCount(), 4);
    for (size_t f = 0; f < frames; ++f) {
      const auto& pixel = file.header().instances[f].pixel;
      const size_t pixels = static_cast<size_t>(pixel.rows) * static_cast<size_t>(pixel.columns);
      if (pixels > 4096u * 4096u) continue;
      std::vector<int16_t> hu(pixels);
      file.decodeHu(f, hu);
    }
  } catch (const divitor::Error&) {
    // refused with a clear error: the expected outcome for most inputs
  }
  return 0;
}
