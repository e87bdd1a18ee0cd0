#pragma once
// A Beast body that sends [offset, offset + length) of a concatenation of segments (literal
// bytes or whole files, protocol::StoredZip), in 64 KiB pieces: the exam's ZIP streamed
// from the files themselves, whole or one byte range, never copied.
#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <boost/asio/buffer.hpp>
#include <boost/beast/core/file.hpp>
#include <boost/beast/http/error.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/optional.hpp>

#include "core/protocol/stored_zip.h"

namespace divitor::scp {

struct SegmentBody {
  struct value_type {
    std::shared_ptr<const protocol::StoredZip> zip;
    std::uint64_t offset = 0, length = 0;
  };

  static std::uint64_t size(const value_type& body) { return body.length; }

  class writer {
   public:
    using const_buffers_type = boost::asio::const_buffer;

    template <bool isRequest, class Fields>
    writer(boost::beast::http::header<isRequest, Fields>&, value_type& body) : body_(body) {}

    void init(boost::beast::error_code& ec) {
      ec = {};
      remain_ = body_.length;
      // The segment holding the first byte, and where in it.
      std::uint64_t skip = body_.offset;
      for (segment_ = 0; segment_ < body_.zip->segments.size(); ++segment_) {
        const std::uint64_t size = body_.zip->segments[segment_].size;
        if (skip < size) break;
        skip -= size;
      }
      within_ = skip;
    }

    boost::optional<std::pair<const_buffers_type, bool>> get(boost::beast::error_code& ec) {
      ec = {};
      const auto& segments = body_.zip->segments;
      while (remain_ > 0 && segment_ < segments.size() && within_ >= segments[segment_].size) {
        ++segment_;
        within_ = 0;
        if (file_.is_open()) file_.close(ec);
      }
      if (remain_ == 0 || segment_ >= segments.size()) return boost::none;
      const protocol::ZipSegment& s = segments[segment_];
      const std::size_t amount =
          static_cast<std::size_t>(std::min<std::uint64_t>({remain_, s.size - within_, buffer_.size()}));
      const char* data = nullptr;
      std::size_t n = 0;
      if (s.file.empty()) {
        data = s.bytes.data() + within_;
        n = amount;
      } else {
        if (!file_.is_open()) {
          file_.open(s.file.c_str(), boost::beast::file_mode::scan, ec);
          if (!ec) file_.seek(within_, ec);
          if (ec) return boost::none;
        }
        n = file_.read(buffer_.data(), amount, ec);
        if (ec) return boost::none;
        if (n == 0) {  // the file shrank under us: end the response short rather than spin
          ec = boost::beast::http::error::short_read;
          return boost::none;
        }
        data = buffer_.data();
      }
      within_ += n;
      remain_ -= n;
      return {{const_buffers_type(data, n), remain_ > 0}};
    }

   private:
    value_type& body_;
    boost::beast::file file_;
    std::size_t segment_ = 0;
    std::uint64_t within_ = 0, remain_ = 0;
    std::array<char, 65536> buffer_{};
  };
};

}  // namespace divitor::scp
