#pragma once
// A DCMTK output stream that hands every byte on to another stream and hashes what that
// stream took: given to DIMSE_receiveDataSetInFile after DIMSE_createFilestream wrote the
// meta header, it yields the SHA-256 of the dataset as received (the bytes
// ingest::datasetSha256 reads back from the file), without reading the file again.
#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcostrma.h>

#include <string>

#include "core/archive/sha256.h"

namespace divitor::scp {

class HashingConsumer : public DcmConsumer {
 public:
  explicit HashingConsumer(DcmOutputStream& target) : target_(target) {}
  OFBool good() const override { return target_.good(); }
  OFCondition status() const override { return target_.status(); }
  OFBool isFlushed() const override { return target_.isFlushed(); }
  offile_off_t avail() const override { return target_.avail(); }
  offile_off_t write(const void* buf, offile_off_t buflen) override;
  void flush() override { target_.flush(); }
  std::string hexDigest() { return hash_.hexDigest(); }
  offile_off_t bytes() const { return bytes_; }

 private:
  DcmOutputStream& target_;
  archive::Sha256 hash_;
  offile_off_t bytes_ = 0;
};

namespace detail {
struct HashingConsumerMember {  // built before the DcmOutputStream base that points at it
  explicit HashingConsumerMember(DcmOutputStream& target) : consumer(target) {}
  HashingConsumer consumer;
};
}  // namespace detail

// Precondition: target outlives the stream; hexDigest() once, after the last write.
class HashingOutputStream : private detail::HashingConsumerMember, public DcmOutputStream {
 public:
  explicit HashingOutputStream(DcmOutputStream& target)
      : detail::HashingConsumerMember(target), DcmOutputStream(&consumer) {}
  std::string hexDigest() { return consumer.hexDigest(); }
  offile_off_t bytes() const { return consumer.bytes(); }  // taken by the target
};

}  // namespace divitor::scp
