#include "engine/rts_smoother.hpp"

#include <sys/types.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

namespace strapgrav {

namespace {

[[noreturn]] void fail(const std::string& what) {
  throw std::runtime_error("RTS smoother spill file: " + what + ": " + std::strerror(errno));
}

}  // namespace

ReverseRecordStore::ReverseRecordStore(std::size_t record_bytes, const SmootherStorage& storage)
    : record_bytes_(record_bytes), spill_directory_(storage.spill_directory) {
  if (record_bytes_ == 0) throw std::invalid_argument("ReverseRecordStore: zero record size");
  capacity_ = storage.memory_budget_bytes / record_bytes_;
  if (capacity_ == 0) capacity_ = 1;
}

ReverseRecordStore::~ReverseRecordStore() {
  if (file_ != nullptr) std::fclose(file_);
}

void ReverseRecordStore::open_spill_file() {
  if (spill_directory_.empty()) {
    file_ = std::tmpfile();
    if (file_ == nullptr) fail("std::tmpfile() failed");
    return;
  }
  std::string path = spill_directory_ + "/strapgrav-rts-XXXXXX";
  std::vector<char> name(path.begin(), path.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) fail("cannot create a file in '" + spill_directory_ + "'");
  ::unlink(name.data());  // removed when closed, even on a crash
  file_ = ::fdopen(fd, "w+b");
  if (file_ == nullptr) {
    ::close(fd);
    fail("fdopen failed");
  }
}

void ReverseRecordStore::spill_chunk() {
  if (file_ == nullptr) open_spill_file();
  const std::size_t bytes = count_ * record_bytes_;
  if (::fseeko(file_, static_cast<off_t>(spilled_ * record_bytes_), SEEK_SET) != 0)
    fail("seek failed");
  if (std::fwrite(buffer_.data(), 1, bytes, file_) != bytes)
    fail("write of " + std::to_string(bytes) + " bytes failed (disk full?)");
  spilled_ += count_;
  count_ = 0;
}

void ReverseRecordStore::push(const void* record) {
  if (count_ == capacity_) spill_chunk();
  if (buffer_.size() < (count_ + 1) * record_bytes_) {
    // Grow geometrically up to the budget, so that short runs stay small.
    const std::size_t records = std::min(capacity_, std::max<std::size_t>(2 * count_, 64));
    buffer_.resize(records * record_bytes_);
    peak_bytes_ = std::max(peak_bytes_, buffer_.size());
  }
  std::memcpy(buffer_.data() + count_ * record_bytes_, record, record_bytes_);
  ++count_;
}

void ReverseRecordStore::drain_reverse(const std::function<void(const unsigned char*)>& visit) {
  for (std::size_t i = count_; i-- > 0;) visit(buffer_.data() + i * record_bytes_);
  count_ = 0;
  if (spilled_ > 0) {
    if (std::fflush(file_) != 0) fail("flush failed");
    // Every spilled chunk is a full one of capacity_ records.
    const std::size_t chunks = spilled_ / capacity_;
    const std::size_t chunk_bytes = capacity_ * record_bytes_;
    buffer_.resize(chunk_bytes);
    peak_bytes_ = std::max(peak_bytes_, buffer_.size());
    for (std::size_t c = chunks; c-- > 0;) {
      if (::fseeko(file_, static_cast<off_t>(c * chunk_bytes), SEEK_SET) != 0)
        fail("seek failed");
      if (std::fread(buffer_.data(), 1, chunk_bytes, file_) != chunk_bytes)
        fail("short read of chunk " + std::to_string(c));
      for (std::size_t i = capacity_; i-- > 0;) visit(buffer_.data() + i * record_bytes_);
    }
    spilled_ = 0;
    std::fclose(file_);
    file_ = nullptr;
  }
  buffer_.clear();
  buffer_.shrink_to_fit();
}

}  // namespace strapgrav
