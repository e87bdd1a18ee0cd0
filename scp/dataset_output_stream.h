#pragma once
// A DCMTK output stream that hands every byte on to another stream, counts what that stream
// took and fingerprints it: given to DIMSE_receiveDataSetInFile after DIMSE_createFilestream
// wrote the meta header, it tells how many dataset bytes should be in the file (DCMTK
// ignores a failing close: the last buffered bytes lost to a full disk) and the dataset's
// fingerprint for duplicate detection, without reading the file back.
#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcostrma.h>

#include <string>

#include "core/ingest/dataset_fingerprint.h"

namespace divitor::scp {

class DatasetConsumer : public DcmConsumer {
 public:
  explicit DatasetConsumer(DcmOutputStream& target) : target_(target) {}
  OFBool good() const override { return target_.good(); }
  OFCondition status() const override { return target_.status(); }
  OFBool isFlushed() const override { return target_.isFlushed(); }
  offile_off_t avail() const override { return target_.avail(); }
  offile_off_t write(const void* buf, offile_off_t buflen) override;
  void flush() override { target_.flush(); }
  offile_off_t bytes() const { return bytes_; }
  std::string fingerprint() const { return fingerprint_.value(); }

 private:
  DcmOutputStream& target_;
  offile_off_t bytes_ = 0;
  ingest::DatasetFingerprint fingerprint_;
};

namespace detail {
struct DatasetConsumerMember {  // built before the DcmOutputStream base that points at it
  explicit DatasetConsumerMember(DcmOutputStream& target) : consumer(target) {}
  DatasetConsumer consumer;
};
}  // namespace detail

// Precondition: target outlives the stream. bytes() and fingerprint() are final once the
// stream is flushed (DIMSE_receiveDataSetInFile flushes it at the end of the dataset).
class DatasetOutputStream : private detail::DatasetConsumerMember, public DcmOutputStream {
 public:
  explicit DatasetOutputStream(DcmOutputStream& target)
      : detail::DatasetConsumerMember(target), DcmOutputStream(&consumer) {}
  offile_off_t bytes() const { return consumer.bytes(); }  // taken by the target
  std::string fingerprint() const { return consumer.fingerprint(); }
};

}  // namespace divitor::scp
