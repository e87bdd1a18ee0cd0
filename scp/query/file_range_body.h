#pragma once
// A Beast body that sends [offset, offset + length) of a file in 64 KiB pieces, so that
// a ranged download neither loads the file into memory nor reads past its range.
#include <algorithm>
#include <array>
#include <cstdint>

#include <boost/asio/buffer.hpp>
#include <boost/beast/core/file.hpp>
#include <boost/beast/http/error.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/optional.hpp>

namespace divitor::scp {

struct FileRangeBody {
  struct value_type {
    boost::beast::file file;
    std::uint64_t offset = 0, length = 0;
  };

  static std::uint64_t size(const value_type& body) { return body.length; }

  class writer {
   public:
    using const_buffers_type = boost::asio::const_buffer;

    template <bool isRequest, class Fields>
    writer(boost::beast::http::header<isRequest, Fields>&, value_type& body) : body_(body) {}

    void init(boost::beast::error_code& ec) {
      remain_ = body_.length;
      body_.file.seek(body_.offset, ec);
    }

    boost::optional<std::pair<const_buffers_type, bool>> get(boost::beast::error_code& ec) {
      const std::size_t amount = static_cast<std::size_t>(std::min<std::uint64_t>(remain_, buffer_.size()));
      if (amount == 0) {
        ec = {};
        return boost::none;
      }
      const std::size_t n = body_.file.read(buffer_.data(), amount, ec);
      if (ec) return boost::none;
      if (n == 0) {  // the file shrank under us: end the response short rather than spin
        ec = boost::beast::http::error::short_read;
        return boost::none;
      }
      remain_ -= n;
      return {{const_buffers_type(buffer_.data(), n), remain_ > 0}};
    }

   private:
    value_type& body_;
    std::uint64_t remain_ = 0;
    std::array<char, 65536> buffer_{};
  };
};

}  // namespace divitor::scp
