#include "engine/estimation/rts_smoother.hpp"
#include "engine/core/detail/huge_pages.hpp"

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

/// Size of one memory block of the record store, bytes: large enough that
/// most of it is backed by huge pages (detail::advise_huge_pages).
constexpr std::size_t kBlockBytes = std::size_t{16} << 20;

ReverseRecordStore::ReverseRecordStore(std::size_t record_bytes, const SmootherStorage& storage)
    : record_bytes_(record_bytes), spill_directory_(storage.spill_directory) {
  if (record_bytes_ == 0) throw std::invalid_argument("ReverseRecordStore: zero record size");
  const std::size_t budget_records = std::max<std::size_t>(1, storage.memory_budget_bytes / record_bytes_);
  block_records_ = std::min(budget_records, std::max<std::size_t>(1, kBlockBytes / record_bytes_));
  capacity_ = std::max<std::size_t>(1, budget_records / block_records_) * block_records_;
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
  if (::fseeko(file_, static_cast<off_t>(spilled_ * record_bytes_), SEEK_SET) != 0)
    fail("seek failed");
  const std::size_t block_bytes = block_records_ * record_bytes_;
  for (std::size_t b = 0; b * block_records_ < count_; ++b)  // the chunk is whole blocks
    if (std::fwrite(blocks_[b].get(), 1, block_bytes, file_) != block_bytes)
      fail("write of " + std::to_string(block_bytes) + " bytes failed (disk full?)");
  spilled_ += count_;
  count_ = 0;
}

unsigned char* ReverseRecordStore::append() {
  if (count_ == capacity_) spill_chunk();
  if (count_ / block_records_ >= blocks_.size()) {
    blocks_.emplace_back(new unsigned char[block_records_ * record_bytes_]);
    detail::advise_huge_pages(blocks_.back().get(), block_records_ * record_bytes_);
    peak_bytes_ = std::max(peak_bytes_, blocks_.size() * block_records_ * record_bytes_);
  }
  return slot(count_++);
}

void ReverseRecordStore::push(const void* record) {
  std::memcpy(append(), record, record_bytes_);
}

void ReverseRecordStore::drain_reverse(const std::function<void(const unsigned char*)>& visit) {
  for (std::size_t i = count_; i-- > 0;) visit(slot(i));
  count_ = 0;
  if (spilled_ > 0) {
    if (std::fflush(file_) != 0) fail("flush failed");
    // Every spilled chunk is a full one of capacity_ records, all blocks allocated.
    const std::size_t chunks = spilled_ / capacity_;
    const std::size_t block_bytes = block_records_ * record_bytes_;
    for (std::size_t c = chunks; c-- > 0;) {
      if (::fseeko(file_, static_cast<off_t>(c * capacity_ * record_bytes_), SEEK_SET) != 0)
        fail("seek failed");
      for (std::size_t b = 0; b * block_records_ < capacity_; ++b)
        if (std::fread(blocks_[b].get(), 1, block_bytes, file_) != block_bytes)
          fail("short read of chunk " + std::to_string(c));
      for (std::size_t i = capacity_; i-- > 0;) visit(slot(i));
    }
    spilled_ = 0;
    std::fclose(file_);
    file_ = nullptr;
  }
  blocks_.clear();
}

}  // namespace strapgrav
