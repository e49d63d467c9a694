// SGB, strapgrav's binary IMU format (see sgb.hpp).
#include "engine/formats/sgb.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "engine/core/error.hpp"
#include "engine/core/detail/huge_pages.hpp"

namespace strapgrav {

namespace {

constexpr char kMagic[8] = {'S', 'T', 'R', 'A', 'P', 'S', 'G', 'B'};
/// Records per read: 8 MiB.
constexpr std::size_t kBlockRecords = 131072;
/// Records of the first read: the buffer doubles up to kBlockRecords while
/// the source fills it, so that a small file (most uploads' checks, every
/// fuzz input) never allocates and clears 8 MiB.
constexpr std::size_t kFirstBlockRecords = 1024;

static_assert(std::endian::native == std::endian::little,
              "SGB is little endian; this reader copies records as they are");

template <class T>
T get(const char* p, std::size_t offset) {
  T v;
  std::memcpy(&v, p + offset, sizeof(T));
  return v;
}

template <class T>
void put(char* p, std::size_t offset, T v) {
  std::memcpy(p + offset, &v, sizeof(T));
}

/// Parses and checks a header; `name` names the source in errors.
SgbHeader parse_header(const char* h, std::size_t size, const std::string& name, std::size_t* header_bytes) {
  if (!looks_like_sgb(h, size)) throw InputError(name + ": not an SGB file (the first 8 bytes are not STRAPSGB)");
  if (size < kSgbHeaderBytes)
    throw InputError(name + ": SGB header truncated: " + std::to_string(size) + " of 64 bytes");
  SgbHeader hd;
  hd.version = get<std::uint32_t>(h, 8);
  const auto hbytes = get<std::uint32_t>(h, 12);
  const auto rbytes = get<std::uint32_t>(h, 16);
  if (hd.version != kSgbVersion)
    throw InputError(name + ": SGB version " + std::to_string(hd.version) + " (this strapgrav reads version " +
                     std::to_string(kSgbVersion) + ")");
  if (hbytes < kSgbHeaderBytes || rbytes != kSgbRecordBytes)
    throw InputError(name + ": SGB header says " + std::to_string(hbytes) + "-byte header and " +
                     std::to_string(rbytes) + "-byte records (expected >= 64 and 64)");
  hd.has_temperature = (get<std::uint32_t>(h, 20) & 1u) != 0;
  hd.records = get<std::uint64_t>(h, 24);
  hd.rate_hz = get<double>(h, 32);
  std::size_t len = 0;
  while (len < 24 && h[40 + len] != '\0') ++len;
  hd.imu.assign(h + 40, len);
  *header_bytes = hbytes;
  return hd;
}

/// Decodes one record into `s` and checks it.
void decode(const char* r, bool has_temperature, std::uint64_t index, double& last_t, const std::string& name,
            ImuSample& s) {
  double v[8];
  std::memcpy(v, r, sizeof v);
  s.time_s = v[0];
  s.dv_mps = {v[1], v[2], v[3]};
  s.dtheta_rad = {v[4], v[5], v[6]};
  s.temp_c = has_temperature ? v[7] : kNaN;
  auto fail = [&](const std::string& what) {
    throw InputError(name + ": SGB record " + std::to_string(index) + ": " + what);
  };
  if (!std::isfinite(s.time_s)) fail("time_s is not a number");
  if (!(s.time_s > last_t)) fail("time_s " + std::to_string(s.time_s) + " does not increase");
  if (!s.dv_mps.allFinite() || !s.dtheta_rad.allFinite()) fail("an increment is not a number");
  last_t = s.time_s;
}

}  // namespace

bool looks_like_sgb(const char* data, std::size_t size) {
  return size >= sizeof kMagic && std::memcmp(data, kMagic, sizeof kMagic) == 0;
}

SgbReader::SgbReader(const std::string& path) : SgbReader(file_byte_source(path), path) {}

SgbReader::SgbReader(ByteSource read, std::string name)
    : read_(std::move(read)), path_(std::move(name)), buf_(kFirstBlockRecords * kSgbRecordBytes) {
  char h[kSgbHeaderBytes];
  const std::size_t got = read_(h, sizeof h);
  std::size_t header_bytes = 0;
  header_ = parse_header(h, got, path_, &header_bytes);
  // A file that says it is large is read in full blocks from the start (the
  // doubling from kFirstBlockRecords reallocates and copies the buffer ten
  // times: 5x slower on a 35-MB file); a header's claim costs at most one block.
  const std::uint64_t claimed = std::clamp<std::uint64_t>(header_.records, kFirstBlockRecords, kBlockRecords);
  buf_.resize(static_cast<std::size_t>(claimed) * kSgbRecordBytes);
  // A later version's longer header: skip what this reader does not know.
  for (std::size_t skip = header_bytes - kSgbHeaderBytes; skip > 0;) {
    const std::size_t n = read_(buf_.data(), std::min(skip, buf_.size()));
    if (n == 0) throw InputError(path_ + ": SGB header truncated");
    skip -= n;
  }
}

bool SgbReader::fill() {
  const std::size_t left = end_ - pos_;
  // The last read filled the buffer: the source is large, read more at once.
  if (end_ == buf_.size() && buf_.size() < kBlockRecords * kSgbRecordBytes) buf_.resize(2 * buf_.size());
  std::memmove(buf_.data(), buf_.data() + pos_, left);
  end_ = left + read_(buf_.data() + left, buf_.size() - left);
  pos_ = 0;
  return end_ >= kSgbRecordBytes;
}

void SgbReader::check_end() const {
  if (end_ != 0)
    throw InputError(path_ + ": SGB record " + std::to_string(index_ + 1) + ": truncated (" +
                     std::to_string(end_) + " of 64 bytes)");
  if (header_.records != 0 && index_ != header_.records)
    throw InputError(path_ + ": SGB file ends after " + std::to_string(index_) + " records, its header says " +
                     std::to_string(header_.records));
}

bool SgbReader::next(ImuSample& s) {
  if (end_ - pos_ < kSgbRecordBytes && !fill()) {
    check_end();
    return false;
  }
  decode(buf_.data() + pos_, header_.has_temperature, ++index_, last_t_, path_, s);
  pos_ += kSgbRecordBytes;
  return true;
}

bool SgbReader::next_block(std::vector<ImuSample>& out) {
  if (end_ - pos_ < kSgbRecordBytes && !fill()) {
    check_end();
    return false;
  }
  const std::size_t n = (end_ - pos_) / kSgbRecordBytes;
  const char* r = buf_.data() + pos_;
  for (std::size_t k = 0; k < n; ++k, r += kSgbRecordBytes)
    decode(r, header_.has_temperature, ++index_, last_t_, path_, out.emplace_back());
  pos_ += n * kSgbRecordBytes;
  return true;
}

std::vector<ImuSample> read_sgb(const std::string& path, SgbHeader* header) {
  SgbReader r(path);
  std::vector<ImuSample> out;
  // The header's count is the file's claim: reserve it only when the file
  // can hold it (a 64-byte file saying 2^40 records made this reserve throw
  // std::length_error / bad_alloc instead of the reader's InputError; found
  // by tests/fuzz/fuzz_sgb). A file shorter than its count is refused at its
  // end, as check_end() says.
  std::error_code ec;
  const std::uintmax_t file_bytes = std::filesystem::file_size(path, ec);
  const std::uint64_t fits = ec ? 0 : file_bytes / kSgbRecordBytes;
  if (r.header().records > 0 && r.header().records <= fits) {
    out.reserve(r.header().records);
    detail::advise_huge_pages(out.data(), out.capacity() * sizeof(ImuSample));
  }
  while (r.next_block(out)) {
  }
  if (header) *header = r.header();
  return out;
}

std::vector<ImuSample> read_sgb_bytes(const std::string& bytes, const std::string& name, SgbHeader* header) {
  std::size_t header_bytes = 0;
  const SgbHeader h = parse_header(bytes.data(), bytes.size(), name, &header_bytes);
  if (bytes.size() < header_bytes) throw InputError(name + ": SGB header truncated");
  const std::size_t body = bytes.size() - header_bytes;
  if (body % kSgbRecordBytes != 0)
    throw InputError(name + ": SGB record " + std::to_string(body / kSgbRecordBytes + 1) + ": truncated (" +
                     std::to_string(body % kSgbRecordBytes) + " of 64 bytes)");
  const std::size_t n = body / kSgbRecordBytes;
  if (h.records != 0 && h.records != n)
    throw InputError(name + ": SGB file holds " + std::to_string(n) + " records, its header says " +
                     std::to_string(h.records));
  std::vector<ImuSample> out(n);
  double last_t = -1e300;
  for (std::size_t i = 0; i < n; ++i)
    decode(bytes.data() + header_bytes + i * kSgbRecordBytes, h.has_temperature, i + 1, last_t, name, out[i]);
  if (header) *header = h;
  return out;
}

void write_sgb(SgbHeader h, const std::vector<ImuSample>& samples, const std::string& path) {
  h.records = samples.size();
  char hd[kSgbHeaderBytes] = {};
  std::memcpy(hd, kMagic, sizeof kMagic);
  put<std::uint32_t>(hd, 8, kSgbVersion);
  put<std::uint32_t>(hd, 12, static_cast<std::uint32_t>(kSgbHeaderBytes));
  put<std::uint32_t>(hd, 16, static_cast<std::uint32_t>(kSgbRecordBytes));
  put<std::uint32_t>(hd, 20, h.has_temperature ? 1u : 0u);
  put<std::uint64_t>(hd, 24, h.records);
  put<double>(hd, 32, h.rate_hz);
  std::memcpy(hd + 40, h.imu.data(), std::min<std::size_t>(h.imu.size(), 23));
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "wb"), std::fclose);
  if (!f) throw InputError(path + ": cannot create");
  auto write = [&](const char* p, std::size_t n) {
    if (std::fwrite(p, 1, n, f.get()) != n) throw InputError(path + ": write error");
  };
  write(hd, sizeof hd);
  std::vector<char> buf;
  buf.reserve(kBlockRecords * kSgbRecordBytes);
  for (const ImuSample& s : samples) {
    const double v[8] = {s.time_s,        s.dv_mps.x(),     s.dv_mps.y(),     s.dv_mps.z(),
                         s.dtheta_rad.x(), s.dtheta_rad.y(), s.dtheta_rad.z(), h.has_temperature ? s.temp_c : kNaN};
    const char* p = reinterpret_cast<const char*>(v);
    buf.insert(buf.end(), p, p + kSgbRecordBytes);
    if (buf.size() >= kBlockRecords * kSgbRecordBytes) {
      write(buf.data(), buf.size());
      buf.clear();
    }
  }
  write(buf.data(), buf.size());
  if (std::fflush(f.get()) != 0) throw InputError(path + ": write error");
}

}  // namespace strapgrav
