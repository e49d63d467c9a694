// Checking IMU and GNSS streams in every format (see series_check.hpp).
#include "engine/formats/series_check.hpp"

#include "engine/core/error.hpp"
#include "engine/formats/detail/prefixed_streambuf.hpp"
#include "engine/formats/imr.hpp"
#include "engine/formats/series_io.hpp"
#include "engine/formats/sgb.hpp"

namespace strapgrav {

namespace {

/// The first kDetectBytes of a stream (fewer for a shorter one).
std::string read_head(std::istream& in, const std::string& name) {
  std::string head(kDetectBytes, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  if (in.bad()) throw InputError(name + ": read error");
  head.resize(static_cast<std::size_t>(in.gcount()));
  in.clear(in.rdstate() & ~(std::ios::failbit | std::ios::eofbit));
  return head;
}

/// Counts records and keeps the first and last time.
struct Tally {
  SeriesCheck c;
  void add(double t_s) {
    if (c.records++ == 0) c.first_time_s = t_s;
    c.last_time_s = t_s;
  }
};

SeriesCheck finished(Tally t, const std::string& name, const std::string& format) {
  if (t.c.records == 0)
    throw InputError(name + (format == "csv" ? ": no data rows after the header" : ": no data records (" + format + " file)"));
  t.c.format = format;
  return t.c;
}

}  // namespace

SeriesCheck check_imu_stream(std::istream& in, const std::string& name) {
  std::string head = read_head(in, name);
  const ImuFormat format = detect_imu_format(head, name);
  detail::PrefixedStreambuf buf(std::move(head), in.rdbuf());
  std::istream all(&buf);
  Tally t;
  switch (format) {
    case ImuFormat::kImr:
      (void)scan_imr(stream_byte_source(all, name), name, [&t](const ImuSample& s) { t.add(s.time_s); });
      break;
    case ImuFormat::kSgb: {
      SgbReader r(stream_byte_source(all, name), name);
      for (ImuSample s; r.next(s);) t.add(s.time_s);
      break;
    }
    case ImuFormat::kCsv: {
      ImuCsvReader r(all, name);
      for (ImuSample s; r.next(s);) t.add(s.time_s);
      break;
    }
  }
  return finished(t, name, to_string(format));
}

SeriesCheck check_gnss_stream(std::istream& in, const std::string& name, const PosReadOptions& pos,
                              const GnssCsvLayout& layout) {
  std::string head = read_head(in, name);
  const GnssFormat format = detect_gnss_format(head, name, layout);
  detail::PrefixedStreambuf buf(std::move(head), in.rdbuf());
  std::istream all(&buf);
  Tally t;
  if (format == GnssFormat::kRtklibPos) {
    // A .pos file is a few MB per flight (1-10 Hz): its fixes are kept while it is read.
    for (const GnssFix& f : read_rtklib_pos(all, name, pos).fixes) t.add(f.time_s);
  } else {
    GnssCsvReader r(all, name, layout);
    for (GnssFix f; r.next(f);) t.add(f.time_s);
  }
  return finished(t, name, to_string(format));
}

}  // namespace strapgrav
