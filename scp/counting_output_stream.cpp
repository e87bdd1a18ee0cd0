#include "scp/counting_output_stream.h"

namespace divitor::scp {

offile_off_t CountingConsumer::write(const void* buf, offile_off_t buflen) {
  const offile_off_t written = target_.write(buf, buflen);
  if (written > 0) bytes_ += written;
  return written;
}

}  // namespace divitor::scp
