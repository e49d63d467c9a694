/**
 * @file csv.hpp
 * @brief CSV reading and writing for the time-series formats of DESIGN.md:
 *        one header line with named columns, `,` separated, `.` decimal mark,
 *        extra trailing columns ignored, empty or `nan` = missing optional.
 *
 * Numbers are written with std::to_chars in the shortest form that reads
 * back to the same double (full precision), and read with std::from_chars.
 * Every reading error names the file, the line and the column.
 */
#pragma once

#include <cstdio>
#include <istream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "engine/formats/json_reader.hpp"

namespace strapgrav {

/**
 * @brief Buffered CSV writer with full-precision numbers.
 */
class CsvWriter {
 public:
  /// Opens (truncates) the file; InputError if it cannot be created.
  CsvWriter(const std::string& path, const std::vector<std::string>& columns);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  /// Appends a number (shortest round-trip form; NaN written as empty).
  void num(double v);
  /// Appends a number with a fixed count of decimals (for sigmas, products).
  void fixed(double v, int decimals);
  /// Appends a text field (must not contain commas or newlines).
  void text(std::string_view s);
  /// Ends the row; throws if the number of fields differs from the header.
  void end_row();
  /// Flushes and closes; throws on a write error (disk full).
  void close();

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  std::string buf_;
  std::size_t ncols_ = 0;
  std::size_t field_ = 0;
  void sep();
  void flush_if_full();
};

/// How a CSV file separates its fields, and where the requested column
/// names come from (for the missing-column message).
struct CsvDialect {
  /// Field separator; ' ' splits at runs of blanks and tabs (aligned text exports).
  char delimiter = ',';
  /// Per requested column (required first, then optional), what named it,
  /// e.g. "config gnss.columns.time_s"; empty or shorter: nothing to add.
  std::vector<std::string> origins;
};

/**
 * @brief Streaming CSV reader: maps the required and optional columns by
 *        header name and parses rows one at a time, reading the source in
 *        1-MiB blocks and parsing each row where it lies in the block
 *        (memchr for the line breaks and commas, std::from_chars for the
 *        numbers): no copy and no allocation per row.
 */
class CsvReader {
 public:
  /**
   * @param path      file to read
   * @param required  column names that must be present
   * @param optional  column names that may be present
   * @param dialect   field separator and the columns' origins
   * @throws InputError naming the file if it cannot be opened, is empty, or
   *         lacks a required column
   */
  CsvReader(const std::string& path, const std::vector<std::string>& required,
            const std::vector<std::string>& optional = {}, CsvDialect dialect = {});
  /**
   * @brief Reads from a stream instead of a file (e.g. an upload being
   *        validated); the same parsing, checks and messages as the path
   *        constructor, with `name` in place of the path.
   * @param in        stream positioned at the header line (borrowed: must
   *                  outlive the reader)
   * @param name      how errors name the source ("upload 12 (imu)", a file name)
   * @param required  column names that must be present
   * @param optional  column names that may be present
   * @param dialect   field separator and the columns' origins
   * @throws InputError naming `name` if the stream is empty, unreadable or
   *         lacks a required column
   */
  CsvReader(std::istream& in, const std::string& name, const std::vector<std::string>& required,
            const std::vector<std::string>& optional = {}, CsvDialect dialect = {});
  ~CsvReader();
  CsvReader(const CsvReader&) = delete;
  CsvReader& operator=(const CsvReader&) = delete;

  /// Reads the next data row; false at the end of the file. Blank lines are skipped.
  bool next();
  /// Value of the i-th requested column (required first, then optional) in the
  /// current row; NaN when empty, `nan` or absent (optional only).
  /// @throws InputError "file:line: column 'x': …" on a malformed number or a
  ///         missing required value
  [[nodiscard]] double value(std::size_t i) const;
  /**
   * @brief The values of the first n requested columns in one pass over the
   *        row, when they are the file's first n columns in that order and
   *        each holds a plain finite number ending at the separator (what
   *        strapgrav and most programs write): no split into fields.
   * @return false when the row is not of that form (blanks, `+`, `nan`, a
   *         short row, …); value() then gives each value or its error
   */
  [[nodiscard]] bool plain_leading_values(std::size_t n, double* out) const;
  /// How many requested columns are the file's first columns in order (the
  /// most plain_leading_values can take).
  [[nodiscard]] std::size_t leading_columns() const { return leading_columns_; }
  /// Text of the i-th requested column (empty if absent).
  [[nodiscard]] std::string_view text(std::size_t i) const;
  /// True if the i-th requested column exists in the file.
  [[nodiscard]] bool has_column(std::size_t i) const { return index_[i] >= 0; }
  /// Current line number (1 = header).
  [[nodiscard]] long line() const { return line_; }
  /// Rows the file holds, estimated from its size and the lines read so
  /// far (0 for a stream or before the first row): what a reader that keeps
  /// every row reserves, so that its vector is not regrown and copied.
  [[nodiscard]] std::size_t estimated_rows() const;
  /// File path (or the stream's name).
  [[nodiscard]] const std::string& path() const { return path_; }
  /// Throws InputError "path:line: message".
  [[noreturn]] void fail(const std::string& message) const;

 private:
  std::FILE* f_ = nullptr;
  std::istream* in_ = nullptr;  // stream source (borrowed) when not reading a file
  std::string path_;
  std::vector<std::string> names_;
  std::vector<int> index_;  // column index in the file per requested column, −1 absent
  std::size_t nrequired_ = 0;
  CsvDialect dialect_;
  std::vector<char> buf_;        // block of the file: rows are parsed where they lie, not copied
  std::size_t pos_ = 0;          // start of the unread bytes in buf_
  std::size_t end_ = 0;          // end of the bytes read into buf_
  bool at_end_ = false;          // the source has no more bytes
  bool read_error_ = false;      // the source failed after the bytes in buf_
  std::string header_;           // the header line (kept for messages)
  std::string_view row_;         // the current line, without its line break
  std::size_t file_bytes_ = 0;   // size of the file (0: a stream)
  std::size_t consumed_ = 0;     // bytes of the lines read so far
  // The current row's fields, split on first use (plain_leading_values needs none).
  mutable std::vector<std::string_view> fields_;
  mutable bool split_ = false;
  std::size_t leading_columns_ = 0;
  long line_ = 0;
  /// fields_ of the current row.
  const std::vector<std::string_view>& fields() const;
  bool read_line();
  /// Moves the unread bytes to the front and reads the next block.
  void refill();
  /// What the header holds, for the missing-column message.
  [[nodiscard]] std::string header_found() const;
  void split() const;
  void read_header();
};

/// Parses a double from text exactly as the CSV reader does (std::from_chars);
/// returns false on malformed text.
bool parse_double(std::string_view s, double& out);

}  // namespace strapgrav
