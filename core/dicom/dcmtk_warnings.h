#pragma once
// What DCMTK says while it decodes: its codecs report trouble only as log warnings
// ("RLE decoder is finished but has produced insufficient data for this stripe, filling
// remaining pixels") and return success, so a frame with made-up pixels would pass as an
// image. A capture collects, on its own thread, every warning or error DCMTK logs while it
// is alive; the decoder turns any of them into a divitor::Error. Messages still reach
// DCMTK's console appender as configured (OFLog::configure) when their level allows.
#include <string>
#include <vector>

namespace divitor::dicom {

class DcmtkWarningCapture {
 public:
  DcmtkWarningCapture();
  ~DcmtkWarningCapture();
  DcmtkWarningCapture(const DcmtkWarningCapture&) = delete;
  DcmtkWarningCapture& operator=(const DcmtkWarningCapture&) = delete;

  // Warnings and errors logged by DCMTK on this thread since construction, in order.
  const std::vector<std::string>& messages() const { return messages_; }

 private:
  std::vector<std::string> messages_;
  std::vector<std::string>* previous_;
};

}  // namespace divitor::dicom
