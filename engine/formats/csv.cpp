#include "engine/formats/csv.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <utility>

namespace strapgrav {

namespace {
constexpr std::size_t kFlushBytes = 1 << 20;
/// Longest line a reader accepts: a record of these formats is a few
/// hundred bytes, a header with extra columns a few kilobytes; a file
/// without line breaks (binary data sent as a CSV) is refused here instead
/// of being read whole into memory.
constexpr std::size_t kMaxLineBytes = 1 << 20;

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
  names_ = required;
  names_.insert(names_.end(), optional.begin(), optional.end());
  read_header();
}

CsvReader::CsvReader(std::istream& in, const std::string& name,
                     const std::vector<std::string>& required, const std::vector<std::string>& optional,
                     CsvDialect dialect)
    : in_(&in), path_(name), nrequired_(required.size()), dialect_(std::move(dialect)) {
  names_ = required;
  names_.insert(names_.end(), optional.begin(), optional.end());
  read_header();
}

void CsvReader::read_header() {
  if (!read_line()) throw InputError(path_ + ": empty file (expected a header line)");
  // A UTF-8 byte-order mark (spreadsheet exports) is not part of the first name.
  if (line_buf_.rfind("\xEF\xBB\xBF", 0) == 0) line_buf_.erase(0, 3);
  split();
  index_.assign(names_.size(), -1);
  for (std::size_t c = 0; c < fields_.size(); ++c) {
    const std::string_view name = trim(fields_[c]);
    for (std::size_t i = 0; i < names_.size(); ++i)
      if (index_[i] < 0 && name == names_[i]) index_[i] = static_cast<int>(c);
  }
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
  if (fields_.size() == 1 && line_buf_.find('\t') != std::string::npos)
    s += "; the header is tab-separated, strapgrav reads comma-separated CSV";
  else if (fields_.size() == 1 && line_buf_.find(';') != std::string::npos)
    s += "; the header is ';'-separated, strapgrav reads comma-separated CSV with '.' decimals";
  return s;
}

CsvReader::~CsvReader() {
  if (f_ != nullptr) std::fclose(f_);
}

bool CsvReader::read_line() {
  line_buf_.clear();
  bool any = false;
  auto too_long = [&] {
    return InputError(path_ + ":" + std::to_string(line_ + 1) + ": line longer than " +
                      std::to_string(kMaxLineBytes) + " bytes (not a text file of this format?)");
  };
  if (in_ != nullptr) {
    char chunk[4096];
    for (;;) {
      in_->getline(chunk, sizeof chunk);
      // A failing stream buffer (e.g. a database read) sets badbit: never take it for the end.
      if (in_->bad()) throw InputError(path_ + ":" + std::to_string(line_ + 1) + ": read error");
      // gcount counts the delimiter when it was extracted (not stored).
      const auto got = static_cast<std::size_t>(in_->gcount());
      if (got > 0) any = true;
      const bool full = in_->fail() && !in_->eof();  // n − 1 stored: the line goes on
      line_buf_.append(chunk, full || in_->eof() || got == 0 ? got : got - 1);
      if (line_buf_.size() > kMaxLineBytes) throw too_long();
      if (!full) break;
      in_->clear();
    }
  } else {
    char chunk[4096];
    while (std::fgets(chunk, sizeof chunk, f_) != nullptr) {
      any = true;
      line_buf_ += chunk;
      if (!line_buf_.empty() && line_buf_.back() == '\n') break;
      if (line_buf_.size() > kMaxLineBytes) throw too_long();
    }
  }
  if (!any) return false;
  ++line_;
  while (!line_buf_.empty() && (line_buf_.back() == '\n' || line_buf_.back() == '\r'))
    line_buf_.pop_back();
  return true;
}

void CsvReader::split() {
  fields_.clear();
  std::string_view s(line_buf_);
  if (dialect_.delimiter == ' ') {
    // Aligned text: fields are the runs of non-blanks.
    std::size_t i = 0;
    while (i < s.size()) {
      while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
      const std::size_t start = i;
      while (i < s.size() && s[i] != ' ' && s[i] != '\t') ++i;
      if (i > start) fields_.push_back(s.substr(start, i - start));
    }
    return;
  }
  const char sep = dialect_.delimiter;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i) {
    if (i == s.size() || s[i] == sep) {
      fields_.push_back(s.substr(start, i - start));
      start = i + 1;
    }
  }
}

bool CsvReader::next() {
  while (read_line()) {
    if (trim(line_buf_).empty()) continue;
    split();
    return true;
  }
  return false;
}

std::string_view CsvReader::text(std::size_t i) const {
  const int c = index_[i];
  if (c < 0 || static_cast<std::size_t>(c) >= fields_.size()) return {};
  return trim(fields_[static_cast<std::size_t>(c)]);
}

double CsvReader::value(std::size_t i) const {
  const int c = index_[i];
  if (c >= 0 && static_cast<std::size_t>(c) >= fields_.size() && i < nrequired_)
    fail("column '" + names_[i] + "': missing (row has " + std::to_string(fields_.size()) +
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
