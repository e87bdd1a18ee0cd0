#pragma once
// A DCMTK output stream that hands every byte on to another stream and counts what that
// stream took: given to DIMSE_receiveDataSetInFile after DIMSE_createFilestream wrote the
// meta header, it tells how many dataset bytes should be in the file, because DCMTK
// ignores a failing close (the last buffered bytes lost to a full disk).
//
// The dataset is not hashed here: hashing while receiving held the receiving thread up by
// ~0.45 ms per 0.5 MB instance even on a thread of its own (2 cores, the sender on one);
// the durable store hashes the file from the page cache while the disk syncs it.
#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcostrma.h>

namespace divitor::scp {

class CountingConsumer : public DcmConsumer {
 public:
  explicit CountingConsumer(DcmOutputStream& target) : target_(target) {}
  OFBool good() const override { return target_.good(); }
  OFCondition status() const override { return target_.status(); }
  OFBool isFlushed() const override { return target_.isFlushed(); }
  offile_off_t avail() const override { return target_.avail(); }
  offile_off_t write(const void* buf, offile_off_t buflen) override;
  void flush() override { target_.flush(); }
  offile_off_t bytes() const { return bytes_; }

 private:
  DcmOutputStream& target_;
  offile_off_t bytes_ = 0;
};

namespace detail {
struct CountingConsumerMember {  // built before the DcmOutputStream base that points at it
  explicit CountingConsumerMember(DcmOutputStream& target) : consumer(target) {}
  CountingConsumer consumer;
};
}  // namespace detail

// Precondition: target outlives the stream.
class CountingOutputStream : private detail::CountingConsumerMember, public DcmOutputStream {
 public:
  explicit CountingOutputStream(DcmOutputStream& target)
      : detail::CountingConsumerMember(target), DcmOutputStream(&consumer) {}
  offile_off_t bytes() const { return consumer.bytes(); }  // taken by the target
};

}  // namespace divitor::scp
