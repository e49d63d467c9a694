#include "api/file_validator.hpp"

#include <streambuf>
#include <string>

#include "engine/formats/series_io.hpp"

namespace strapgrav::api {

namespace {

/// Serves some bytes already read, then the rest of another stream buffer.
class PrefixedBuf : public std::streambuf {
 public:
  PrefixedBuf(std::string prefix, std::streambuf* rest) : prefix_(std::move(prefix)), rest_(rest) {
    setg(prefix_.data(), prefix_.data(), prefix_.data() + prefix_.size());
  }

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    if (rest_ == nullptr) return traits_type::eof();
    const int_type c = rest_->sgetc();
    if (traits_type::eq_int_type(c, traits_type::eof())) return c;
    // Hand out whatever the underlying buffer holds without copying byte by byte.
    const std::streamsize n = rest_->sgetn(piece_, sizeof piece_);
    setg(piece_, piece_, piece_ + n);
    return n > 0 ? traits_type::to_int_type(*gptr()) : traits_type::eof();
  }

 private:
  std::string prefix_;
  std::streambuf* rest_;
  char piece_[1 << 16];
};

/// Refuses content the CSV readers cannot be given (binary, IMR) by its first bytes.
std::string sniff(std::istream& in, const std::string& name) {
  std::string head(64, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  if (in.bad()) throw InputError(name + ": read error");
  head.resize(static_cast<std::size_t>(in.gcount()));
  if (head.rfind("$IMURAW", 0) == 0)
    throw InputError(name + ": Waypoint IMR files are not readable by this version; upload imu.csv");
  for (std::size_t i = 0; i < head.size(); ++i) {
    const auto ch = static_cast<unsigned char>(head[i]);
    if (ch == 0 || (ch < 32 && ch != '\t' && ch != '\n' && ch != '\r'))
      throw InputError(name + ": binary data (byte " + std::to_string(i + 1) +
                       "): expected a CSV file with a header line");
  }
  return head;
}

}  // namespace

FileValidator engine_file_validator() {
  return [](std::istream& in, const std::string& kind, const std::string& name) {
    PrefixedBuf buf(sniff(in, name), in.rdbuf());
    std::istream text(&buf);
    long records = 0;
    if (kind == "imu") {
      ImuCsvReader r(text, name);
      ImuSample s;
      while (r.next(s)) ++records;
    } else if (kind == "gnss") {
      GnssCsvReader r(text, name);
      GnssFix f;
      while (r.next(f)) ++records;
    } else {
      throw InputError(name + ": no reader for files of kind '" + kind + "'");
    }
    if (records == 0) throw InputError(name + ": no data rows after the header");
  };
}

}  // namespace strapgrav::api
