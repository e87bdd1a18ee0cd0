#include "scp/hashing_output_stream.h"

namespace divitor::scp {

offile_off_t HashingConsumer::write(const void* buf, offile_off_t buflen) {
  const offile_off_t written = target_.write(buf, buflen);
  if (written > 0) {
    hash_.update(buf, static_cast<std::size_t>(written));
    bytes_ += written;
  }
  return written;
}

}  // namespace divitor::scp
