// Waypoint / Inertial Explorer IMR raw IMU files (see imr.hpp).
#include "engine/formats/imr.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>

#include "engine/core/error.hpp"
#include "engine/core/detail/huge_pages.hpp"
#include "engine/core/units.hpp"

namespace strapgrav {

namespace {

constexpr char kMagic[8] = {'$', 'I', 'M', 'U', 'R', 'A', 'W', '\0'};
/// Records read per block (32 B each: 4 MiB).
constexpr std::size_t kBlockRecords = 131072;
/// Records of the first read: the block doubles up to kBlockRecords while
/// the source fills it, so that a small file (most uploads' checks, every
/// fuzz input) never allocates and clears 4 MiB (under ASan that was ~90 %
/// of a check's time).
constexpr std::size_t kFirstBlockRecords = 2048;

/// Reverses the bytes of a value (Motorola files on this little-endian reader).
template <class T>
T byte_swapped(T v) {
  std::array<char, sizeof(T)> b;
  std::memcpy(b.data(), &v, sizeof(T));
  std::reverse(b.begin(), b.end());
  std::memcpy(&v, b.data(), sizeof(T));
  return v;
}

/// Reads a T at `offset` of `p` in the file's byte order.
template <class T>
T get(const char* p, std::size_t offset, bool big_endian) {
  T v;
  std::memcpy(&v, p + offset, sizeof(T));
  const bool swap = big_endian != (std::endian::native == std::endian::big);
  return swap ? byte_swapped(v) : v;
}

/// Writes a T at `offset` of `p`, little endian.
template <class T>
void put(char* p, std::size_t offset, T v) {
  if constexpr (std::endian::native == std::endian::big) v = byte_swapped(v);
  std::memcpy(p + offset, &v, sizeof(T));
}

std::string text_field(const char* p, std::size_t offset, std::size_t n) {
  std::size_t len = 0;
  while (len < n && p[offset + len] != '\0') ++len;
  return std::string(p + offset, len);
}

ImrHeader parse_header(const char* h, const std::string& name) {
  if (!looks_like_imr(h, kImrHeaderBytes))
    throw InputError(name + ": not an IMR file (the first 8 bytes are not $IMURAW\\0)");
  ImrHeader hd;
  const auto order = static_cast<unsigned char>(h[8]);
  if (order > 1)
    throw InputError(name + ": IMR header byte 8 (byte order) is " + std::to_string(order) +
                     ", expected 0 (Intel) or 1 (Motorola)");
  hd.big_endian = order == 1;
  const bool be = hd.big_endian;
  hd.version = get<double>(h, 9, be);
  hd.gyro_increments = get<std::int32_t>(h, 17, be) != 0;
  hd.accel_increments = get<std::int32_t>(h, 21, be) != 0;
  hd.rate_hz = get<double>(h, 25, be);
  hd.gyro_scale = get<double>(h, 33, be);
  hd.accel_scale = get<double>(h, 41, be);
  hd.imu_name = text_field(h, 65, 32);
  if (!hd.legacy()) {
    hd.time_type = get<std::int32_t>(h, 49, be);
    hd.time_source = get<std::int32_t>(h, 53, be);
    hd.time_tag_bias_s = get<double>(h, 57, be);
    hd.program_name = text_field(h, 101, 32);
    hd.lever_arm_valid = h[145] != 0;
    hd.lever_arm_mm = {get<std::int32_t>(h, 146, be), get<std::int32_t>(h, 150, be), get<std::int32_t>(h, 154, be)};
    if (hd.time_type < 0 || hd.time_type > 2)
      throw InputError(name + ": IMR header: time type " + std::to_string(hd.time_type) +
                       " is not 0 (unknown), 1 (UTC) or 2 (GPS)");
    if (!std::isfinite(hd.time_tag_bias_s))
      throw InputError(name + ": IMR header: the time-tag bias is not a number");
  } else {
    hd.time_type = 2;
  }
  auto positive = [&](double v, const char* what) {
    if (!(std::isfinite(v) && v > 0.0))
      throw InputError(name + ": IMR header: " + what + " is " + std::to_string(v) + ", must be positive");
  };
  positive(hd.rate_hz, "the data rate (Hz)");
  positive(hd.gyro_scale, "the gyro scale factor");
  positive(hd.accel_scale, "the accelerometer scale factor");
  return hd;
}

/// Decodes records from a byte source into samples.
class RecordDecoder {
 public:
  RecordDecoder(const ImrHeader& h, std::string name, const ImuSampleSink& sink)
      : h_(h), name_(std::move(name)), sink_(sink) {
    time_offset_s_ = h.time_tag_bias_s + (h.time_type == 1 ? kGpsMinusUtc2017_s : 0.0);
  }

  void add(const char* rec) {
    ++index_;
    const bool be = h_.big_endian;
    const double t = get<double>(rec, 0, be) + time_offset_s_;
    if (!std::isfinite(t)) fail("time tag is not a number");
    if (has_prev_ && !(t > prev_t_)) fail("time tag " + std::to_string(t) + " s does not increase");
    std::int32_t c[6];
    for (int i = 0; i < 6; ++i) c[i] = get<std::int32_t>(rec, 8 + 4 * static_cast<std::size_t>(i), be);
    // RFU counts → FRD: (y, x, −z).
    const Eigen::Vector3d g(c[1], c[0], -static_cast<double>(c[2]));
    const Eigen::Vector3d a(c[4], c[3], -static_cast<double>(c[5]));
    const Eigen::Vector3d dth = g * (h_.gyro_scale * kDeg_rad);
    const Eigen::Vector3d dv = a * h_.accel_scale;
    if (h_.gyro_increments && h_.accel_increments) {
      emit({t, dv, dth, kNaN});
    } else if (has_prev_) {
      // A rate at t_k covers [t_k, t_k+1]: the sample ending at t_k+1.
      const double dt = t - prev_t_;
      emit({t, h_.accel_increments ? dv : Eigen::Vector3d(prev_dv_ * dt),
            h_.gyro_increments ? dth : Eigen::Vector3d(prev_dth_ * dt), kNaN});
    }
    prev_t_ = t;
    prev_dv_ = dv;
    prev_dth_ = dth;
    has_prev_ = true;
  }

  [[noreturn]] void fail(const std::string& what) const { fail_at(index_, what); }

  /// Hands a sample on, refused when an increment is not finite (a huge
  /// scale factor × count, or a rate × a huge interval, overflows: the
  /// numerical core, like the SGB and CSV readers, needs finite increments;
  /// found by tests/fuzz/fuzz_imr).
  void emit(const ImuSample& s) const {
    if (!s.dv_mps.allFinite() || !s.dtheta_rad.allFinite())
      fail("an increment is not a finite number (scale factor x count, or rate x interval, overflows)");
    sink_(s);
  }
  /// An error of the record after the last one decoded (a truncated one).
  [[noreturn]] void fail_next(const std::string& what) const { fail_at(index_ + 1, what); }

 private:
  [[noreturn]] void fail_at(long index, const std::string& what) const {
    throw InputError(name_ + ": IMR record " + std::to_string(index) + ": " + what);
  }

  ImrHeader h_;
  std::string name_;
  const ImuSampleSink& sink_;
  double time_offset_s_ = 0.0;
  long index_ = 0;
  bool has_prev_ = false;
  double prev_t_ = 0.0;
  Eigen::Vector3d prev_dv_ = Eigen::Vector3d::Zero(), prev_dth_ = Eigen::Vector3d::Zero();
};

}  // namespace

ImrHeader scan_imr(const ByteSource& read, const std::string& name, const ImuSampleSink& sink) {
  char header[kImrHeaderBytes];
  const std::size_t got = read(header, kImrHeaderBytes);
  if (got < 8 || !looks_like_imr(header, got)) throw InputError(name + ": not an IMR file (no $IMURAW header)");
  if (got < kImrHeaderBytes)
    throw InputError(name + ": IMR header truncated: " + std::to_string(got) + " of 512 bytes");
  const ImrHeader h = parse_header(header, name);
  RecordDecoder dec(h, name, sink);
  std::vector<char> block(kFirstBlockRecords * kImrRecordBytes);
  std::size_t carry = 0;
  for (;;) {
    const std::size_t n = read(block.data() + carry, block.size() - carry) + carry;
    const std::size_t whole = n / kImrRecordBytes;
    for (std::size_t r = 0; r < whole; ++r) dec.add(block.data() + r * kImrRecordBytes);
    carry = n - whole * kImrRecordBytes;
    if (n < block.size()) break;  // end of the source
    std::memmove(block.data(), block.data() + whole * kImrRecordBytes, carry);
    if (block.size() < kBlockRecords * kImrRecordBytes) block.resize(2 * block.size());
  }
  if (carry != 0)
    dec.fail_next("truncated: the file ends " + std::to_string(carry) + " bytes into a 32-byte record");
  return h;
}

namespace {

/// Reads a whole IMR source of `bytes` bytes (0: unknown); the samples are reserved once from the size.
ImrFile read_imr_from(const ByteSource& read, const std::string& name, std::size_t bytes) {
  ImrFile f;
  if (bytes > kImrHeaderBytes) {
    f.samples.reserve((bytes - kImrHeaderBytes) / kImrRecordBytes);
    detail::advise_huge_pages(f.samples.data(), f.samples.capacity() * sizeof(ImuSample));
  }
  f.header = scan_imr(read, name, [&f](const ImuSample& s) { f.samples.push_back(s); });
  return f;
}

}  // namespace

bool looks_like_imr(const char* data, std::size_t size) {
  return size >= sizeof kMagic && std::memcmp(data, kMagic, sizeof kMagic) == 0;
}

ImrFile read_imr(const std::string& path) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  return read_imr_from(file_byte_source(path), path, ec ? 0 : static_cast<std::size_t>(bytes));
}

ImrFile read_imr_bytes(const std::string& bytes, const std::string& name) {
  return read_imr_from(memory_byte_source(bytes), name, bytes.size());
}

void write_imr(const ImrHeader& h, const std::vector<ImuSample>& samples, const std::string& path) {
  if (!(h.gyro_scale > 0.0 && h.accel_scale > 0.0 && h.rate_hz > 0.0))
    throw InputError(path + ": IMR scale factors and data rate must be positive");
  if (h.gyro_increments != h.accel_increments)
    throw InputError(path + ": IMR writer: gyro and accelerometer must both be increments or both rates");
  char hd[kImrHeaderBytes] = {};
  std::memcpy(hd, kMagic, sizeof kMagic);
  hd[8] = 0;  // Intel byte order
  put<double>(hd, 9, h.version);
  put<std::int32_t>(hd, 17, h.gyro_increments ? 1 : 0);
  put<std::int32_t>(hd, 21, h.accel_increments ? 1 : 0);
  put<double>(hd, 25, h.rate_hz);
  put<double>(hd, 33, h.gyro_scale);
  put<double>(hd, 41, h.accel_scale);
  put<std::int32_t>(hd, 49, h.time_type);
  put<std::int32_t>(hd, 53, h.time_source);
  put<double>(hd, 57, h.time_tag_bias_s);
  std::strncpy(hd + 65, h.imu_name.c_str(), 31);
  std::strncpy(hd + 101, h.program_name.c_str(), 31);
  hd[145] = h.lever_arm_valid ? 1 : 0;
  for (int i = 0; i < 3; ++i) put<std::int32_t>(hd, 146 + 4 * static_cast<std::size_t>(i), h.lever_arm_mm[i]);
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "wb"), std::fclose);
  if (!f) throw InputError(path + ": cannot create");
  if (std::fwrite(hd, 1, sizeof hd, f.get()) != sizeof hd) throw InputError(path + ": write error");

  const double time_offset_s = h.time_tag_bias_s + (h.time_type == 1 ? kGpsMinusUtc2017_s : 0.0);
  auto count = [&](double v, double scale, std::size_t k) {
    const double c = std::nearbyint(v / scale);
    if (!(std::abs(c) <= static_cast<double>(std::numeric_limits<std::int32_t>::max())))
      throw InputError(path + ": sample " + std::to_string(k + 1) + ": value " + std::to_string(v) +
                       " does not fit an int32 count at scale " + std::to_string(scale));
    return static_cast<std::int32_t>(c);
  };
  std::vector<char> buf;
  buf.reserve(kBlockRecords * kImrRecordBytes);
  auto emit = [&](double t, const Eigen::Vector3d& dv, const Eigen::Vector3d& dth, double dt, std::size_t k) {
    char rec[kImrRecordBytes];
    put<double>(rec, 0, t - time_offset_s);
    // FRD → RFU: (y, x, −z); rates are the increments over dt.
    const Eigen::Vector3d g = h.gyro_increments ? dth : Eigen::Vector3d(dth / dt);
    const Eigen::Vector3d a = h.accel_increments ? dv : Eigen::Vector3d(dv / dt);
    const double gs = h.gyro_scale * kDeg_rad;
    const std::int32_t c[6] = {count(g.y(), gs, k), count(g.x(), gs, k), count(-g.z(), gs, k),
                               count(a.y(), h.accel_scale, k), count(a.x(), h.accel_scale, k),
                               count(-a.z(), h.accel_scale, k)};
    for (int i = 0; i < 6; ++i) put<std::int32_t>(rec, 8 + 4 * static_cast<std::size_t>(i), c[i]);
    buf.insert(buf.end(), rec, rec + kImrRecordBytes);
    if (buf.size() >= kBlockRecords * kImrRecordBytes) {
      if (std::fwrite(buf.data(), 1, buf.size(), f.get()) != buf.size()) throw InputError(path + ": write error");
      buf.clear();
    }
  };
  const bool rates = !(h.gyro_increments && h.accel_increments);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const ImuSample& s = samples[k];
    if (!rates) {
      emit(s.time_s, s.dv_mps, s.dtheta_rad, 1.0, k);
      continue;
    }
    // The record at the interval's start holds the rate over the interval
    // (the start is the previous sample's time itself, so it reads back exactly).
    const double t0 = k > 0 ? samples[k - 1].time_s : s.time_s - 1.0 / h.rate_hz;
    const double dt = s.time_s - t0;
    emit(t0, s.dv_mps, s.dtheta_rad, dt, k);
    if (k + 1 == samples.size()) emit(s.time_s, s.dv_mps, s.dtheta_rad, dt, k);  // closes the last interval
  }
  if (!buf.empty() && std::fwrite(buf.data(), 1, buf.size(), f.get()) != buf.size())
    throw InputError(path + ": write error");
  if (std::fflush(f.get()) != 0) throw InputError(path + ": write error");
}

}  // namespace strapgrav
