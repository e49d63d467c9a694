/**
 * @file prefixed_streambuf.hpp
 * @brief A stream buffer that serves some bytes already read (the head that
 *        format detection looked at) and then the rest of another buffer,
 *        so that a stream that cannot seek (an upload) is read once.
 */
#pragma once

#include <streambuf>
#include <string>

namespace strapgrav::detail {

/// Serves `prefix`, then whatever `rest` holds, in 64-KiB pieces.
class PrefixedStreambuf : public std::streambuf {
 public:
  /// @param prefix bytes served first; @param rest the buffer they came from (borrowed)
  PrefixedStreambuf(std::string prefix, std::streambuf* rest) : prefix_(std::move(prefix)), rest_(rest) {
    setg(prefix_.data(), prefix_.data(), prefix_.data() + prefix_.size());
  }

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    if (rest_ == nullptr) return traits_type::eof();
    // Hand out whatever the underlying buffer holds, a piece at a time, not byte by byte.
    const std::streamsize n = rest_->sgetn(piece_, sizeof piece_);
    setg(piece_, piece_, piece_ + n);
    return n > 0 ? traits_type::to_int_type(*gptr()) : traits_type::eof();
  }

 private:
  std::string prefix_;
  std::streambuf* rest_;
  char piece_[1 << 16];
};

}  // namespace strapgrav::detail
