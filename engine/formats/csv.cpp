#include "engine/formats/csv.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <sys/stat.h>
#include <utility>

namespace strapgrav {

namespace {
constexpr std::size_t kFlushBytes = 1 << 20;
/// Longest line a reader accepts: a record of these formats is a few
/// hundred bytes, a header with extra columns a few kilobytes; a file
/// without line breaks (binary data sent as a CSV) is refused here instead
/// of being read whole into memory.
constexpr std::size_t kMaxLineBytes = 1 << 20;
/// Bytes read per block.
constexpr std::size_t kBlockBytes = 1 << 20;
/// Bytes of the first read: the block doubles up to kBlockBytes while the
/// source fills it, so that a small file (a short upload, every fuzz input)
/// never allocates and clears 1 MiB.
constexpr std::size_t kFirstBlockBytes = 64 << 10;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}
}  // namespace

bool parse_double(std::string_view s, double& out) {
  s = trim(s);
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// ---------------------------------------------------------------- writer

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns)
    : path_(path), ncols_(columns.size()) {
  f_ = std::fopen(path.c_str(), "wb");
  if (f_ == nullptr) throw InputError(path + ": cannot create: " + std::strerror(errno));
  buf_.reserve(kFlushBytes + 4096);
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) buf_ += ',';
    buf_ += columns[i];
  }
  buf_ += '\n';
}

CsvWriter::~CsvWriter() {
  if (f_ != nullptr) {
    std::fwrite(buf_.data(), 1, buf_.size(), f_);
    std::fclose(f_);
  }
}

void CsvWriter::sep() {
  if (field_++ > 0) buf_ += ',';
}

void CsvWriter::num(double v) {
  sep();
  if (std::isnan(v)) return;
  char tmp[32];
  const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
  buf_.append(tmp, r.ptr);
}

void CsvWriter::fixed(double v, int decimals) {
  sep();
  if (std::isnan(v)) return;
  char tmp[64];
  const auto r = std::to_chars(tmp, tmp + sizeof tmp, v, std::chars_format::fixed, decimals);
  buf_.append(tmp, r.ptr);
}

void CsvWriter::text(std::string_view s) {
  sep();
  buf_.append(s);
}

void CsvWriter::end_row() {
  if (field_ != ncols_)
    throw std::logic_error(path_ + ": row with " + std::to_string(field_) + " fields, header has " +
                           std::to_string(ncols_));
  buf_ += '\n';
  field_ = 0;
  flush_if_full();
}

void CsvWriter::flush_if_full() {
  if (buf_.size() < kFlushBytes) return;
  if (std::fwrite(buf_.data(), 1, buf_.size(), f_) != buf_.size())
    throw InputError(path_ + ": write failed: " + std::strerror(errno));
  buf_.clear();
}

void CsvWriter::close() {
  if (f_ == nullptr) return;
  const bool ok = std::fwrite(buf_.data(), 1, buf_.size(), f_) == buf_.size();
  buf_.clear();
  const bool closed = std::fclose(f_) == 0;
  f_ = nullptr;
  if (!ok || !closed) throw InputError(path_ + ": write failed: " + std::strerror(errno));
}

// ---------------------------------------------------------------- reader

CsvReader::CsvReader(const std::string& path, const std::vector<std::string>& required,
                     const std::vector<std::string>& optional, CsvDialect dialect)
    : path_(path), nrequired_(required.size()), dialect_(std::move(dialect)) {
  f_ = std::fopen(path.c_str(), "rb");
  if (f_ == nullptr) throw InputError(path + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(::fileno(f_), &st) == 0 && S_ISREG(st.st_mode)) file_bytes_ = static_cast<std::size_t>(st.st_size);
  buf_.resize(kFirstBlockBytes);
  names_ = required;
  names_.insert(names_.end(), optional.begin(), optional.end());
  read_header();
}

CsvReader::CsvReader(std::istream& in, const std::string& name,
                     const std::vector<std::string>& required, const std::vector<std::string>& optional,
                     CsvDialect dialect)
    : in_(&in), path_(name), nrequired_(required.size()), dialect_(std::move(dialect)) {
  buf_.resize(kFirstBlockBytes);
  names_ = required;
  names_.insert(names_.end(), optional.begin(), optional.end());
  read_header();
}

void CsvReader::read_header() {
  if (!read_line()) throw InputError(path_ + ": empty file (expected a header line)");
  header_ = row_;
  // A UTF-8 byte-order mark (spreadsheet exports) is not part of the first name.
  if (header_.rfind("\xEF\xBB\xBF", 0) == 0) header_.erase(0, 3);
  row_ = header_;
  split();
  index_.assign(names_.size(), -1);
  for (std::size_t c = 0; c < fields_.size(); ++c) {
    const std::string_view name = trim(fields_[c]);
    for (std::size_t i = 0; i < names_.size(); ++i)
      if (index_[i] < 0 && name == names_[i]) index_[i] = static_cast<int>(c);
  }
  while (leading_columns_ < index_.size() && index_[leading_columns_] == static_cast<int>(leading_columns_))
    ++leading_columns_;
  for (std::size_t i = 0; i < nrequired_; ++i) {
    if (index_[i] >= 0) continue;
    const bool named = i < dialect_.origins.size() && !dialect_.origins[i].empty();
    fail("header: missing required column '" + names_[i] + "' (" +
         (named ? "named by " + dialect_.origins[i] + "; " : std::string()) + header_found() + ")");
  }
}

std::string CsvReader::header_found() const {
  std::string found;
  for (std::size_t c = 0; c < fields_.size() && c < 24; ++c)
    found += (c ? ", " : "") + std::string(trim(fields_[c]).substr(0, 40));
  std::string s = "found columns: " + found + (fields_.size() > 24 ? ", …" : "");
  if (dialect_.delimiter != ',') return s;
  if (fields_.size() == 1 && header_.find('\t') != std::string::npos)
    s += "; the header is tab-separated, strapgrav reads comma-separated CSV";
  else if (fields_.size() == 1 && header_.find(';') != std::string::npos)
    s += "; the header is ';'-separated, strapgrav reads comma-separated CSV with '.' decimals";
  return s;
}

CsvReader::~CsvReader() {
  if (f_ != nullptr) std::fclose(f_);
}

void CsvReader::refill() {
  if (read_error_) throw InputError(path_ + ":" + std::to_string(line_ + 1) + ": read error");
  const bool was_full = end_ == buf_.size();  // the last read filled the block
  std::memmove(buf_.data(), buf_.data() + pos_, end_ - pos_);
  end_ -= pos_;
  pos_ = 0;
  // A line longer than the block (up to kMaxLineBytes) grows the buffer, and
  // so does a source that filled the last block (up to kBlockBytes).
  if (end_ == buf_.size() || (was_full && buf_.size() < kBlockBytes)) buf_.resize(2 * buf_.size());
  const std::size_t want = buf_.size() - end_;
  std::size_t got = 0;
  if (in_ != nullptr) {
    // From the stream buffer directly: what its get area holds is copied
    // without underflow, and only an empty get area asks for more, so a
    // failing buffer (a lost database connection throws from underflow)
    // loses no byte it had delivered, and the failure is never taken for
    // the end: the rows before it are parsed, then "read error".
    std::streambuf* sb = in_->rdbuf();
    while (got < want) {
      const std::streamsize held = sb->in_avail();
      if (held > 0) {
        got += static_cast<std::size_t>(
            sb->sgetn(buf_.data() + end_ + got, std::min<std::streamsize>(held, static_cast<std::streamsize>(want - got))));
        continue;
      }
      try {
        if (std::char_traits<char>::eq_int_type(sb->sgetc(), std::char_traits<char>::eof())) {
          at_end_ = true;
          break;
        }
      } catch (...) {
        read_error_ = true;
        in_->setstate(std::ios::badbit);
        break;
      }
    }
  } else {
    got = std::fread(buf_.data() + end_, 1, want, f_);
    read_error_ = got < want && std::ferror(f_) != 0;
    at_end_ = !read_error_ && got < want;
  }
  end_ += got;
}

bool CsvReader::read_line() {
  for (std::size_t searched = 0;;) {
    const char* b = buf_.data() + pos_;
    const std::size_t avail = end_ - pos_;
    const void* nl = std::memchr(b + searched, '\n', avail - searched);
    if (nl != nullptr) {
      const auto n = static_cast<std::size_t>(static_cast<const char*>(nl) - b);
      row_ = std::string_view(b, n);
      pos_ += n + 1;
      consumed_ += n + 1;
      break;
    }
    if (avail > kMaxLineBytes)
      throw InputError(path_ + ":" + std::to_string(line_ + 1) + ": line longer than " +
                       std::to_string(kMaxLineBytes) + " bytes (not a text file of this format?)");
    if (at_end_) {
      if (avail == 0) return false;
      row_ = std::string_view(b, avail);  // a last line without a line break
      pos_ = end_;
      break;
    }
    searched = avail;
    refill();
  }
  ++line_;
  while (!row_.empty() && row_.back() == '\r') row_.remove_suffix(1);
  return true;
}

std::size_t CsvReader::estimated_rows() const {
  if (file_bytes_ == 0 || line_ < 2 || consumed_ == 0) return 0;
  // Lines are of nearly one length in these files; 2 % over, so one reserve is enough.
  const double per_line = static_cast<double>(consumed_) / static_cast<double>(line_);
  return static_cast<std::size_t>(1.02 * static_cast<double>(file_bytes_) / per_line) + 16;
}

void CsvReader::split() const {
  split_ = true;
  fields_.clear();
  const char* p = row_.data();
  const char* const e = p + row_.size();
  if (dialect_.delimiter == ' ') {
    // Aligned text: fields are the runs of non-blanks.
    while (p < e) {
      while (p < e && (*p == ' ' || *p == '\t')) ++p;
      const char* start = p;
      while (p < e && *p != ' ' && *p != '\t') ++p;
      if (p > start) fields_.emplace_back(start, static_cast<std::size_t>(p - start));
    }
    return;
  }
  const char sep = dialect_.delimiter;
  for (;;) {
    const void* c = std::memchr(p, sep, static_cast<std::size_t>(e - p));
    const char* q = c != nullptr ? static_cast<const char*>(c) : e;
    fields_.emplace_back(p, static_cast<std::size_t>(q - p));
    if (q == e) break;
    p = q + 1;
  }
}

bool CsvReader::next() {
  while (read_line()) {
    if (trim(row_).empty()) continue;
    split_ = false;
    return true;
  }
  return false;
}

const std::vector<std::string_view>& CsvReader::fields() const {
  if (!split_) split();
  return fields_;
}

bool CsvReader::plain_leading_values(std::size_t n, double* out) const {
  if (n > leading_columns_ || dialect_.delimiter == ' ') return false;
  const char sep = dialect_.delimiter;
  const char* p = row_.data();
  const char* const e = p + row_.size();
  for (std::size_t i = 0; i < n; ++i) {
    // from_chars takes no leading blank or '+' and stops at the separator.
    const auto r = std::from_chars(p, e, out[i]);
    if (r.ec != std::errc() || !std::isfinite(out[i])) return false;
    if (r.ptr == e) {
      if (i + 1 < n) return false;
    } else if (*r.ptr != sep) {
      return false;
    }
    p = r.ptr + 1;
  }
  return true;
}

std::string_view CsvReader::text(std::size_t i) const {
  const int c = index_[i];
  const auto& f = fields();
  if (c < 0 || static_cast<std::size_t>(c) >= f.size()) return {};
  return trim(f[static_cast<std::size_t>(c)]);
}

double CsvReader::value(std::size_t i) const {
  const int c = index_[i];
  const auto& f = fields();
  if (c >= 0 && static_cast<std::size_t>(c) >= f.size() && i < nrequired_)
    fail("column '" + names_[i] + "': missing (row has " + std::to_string(f.size()) +
         " fields)");
  const std::string_view t = text(i);
  if (t.empty() || t == "nan" || t == "NaN" || t == "NAN") {
    if (i < nrequired_) fail("column '" + names_[i] + "': missing value");
    return std::nan("");
  }
  double v = 0.0;
  if (!parse_double(t, v)) fail("column '" + names_[i] + "': not a number: '" + std::string(t) + "'");
  if (!std::isfinite(v)) fail("column '" + names_[i] + "': not finite: '" + std::string(t) + "'");
  return v;
}

void CsvReader::fail(const std::string& message) const {
  throw InputError(path_ + ":" + std::to_string(line_) + ": " + message);
}

}  // namespace strapgrav
