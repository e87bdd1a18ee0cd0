#include "scp/dataset_output_stream.h"

namespace divitor::scp {

offile_off_t DatasetConsumer::write(const void* buf, offile_off_t buflen) {
  const offile_off_t written = target_.write(buf, buflen);
  if (written > 0) {
    bytes_ += written;
    fingerprint_.update(buf, static_cast<std::size_t>(written));
  }
  return written;
}

}  // namespace divitor::scp
