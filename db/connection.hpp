/**
 * @file connection.hpp
 * @brief Thin RAII layer over libpq: connection, result, parameters,
 *        transaction and COPY FROM STDIN.
 *
 * Every failure throws DbError (db/db_error.hpp) carrying the SQLSTATE and
 * the statement name, never the server's text or the statement's, so that
 * callers at the boundary can map it to an HTTP status or a log line.
 */
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "db/db_error.hpp"

struct pg_conn;
struct pg_result;

namespace strapgrav::db {

/// Owner of one PGresult; rows and columns are read as text (or binary when asked).
class Result {
 public:
  /// Takes ownership of `r` (may be null for an empty result).
  explicit Result(pg_result* r = nullptr) noexcept;
  ~Result();
  Result(Result&& o) noexcept;
  Result& operator=(Result&& o) noexcept;
  Result(const Result&) = delete;
  Result& operator=(const Result&) = delete;

  /// Number of rows returned.
  [[nodiscard]] int rows() const noexcept;
  /// Number of columns returned.
  [[nodiscard]] int columns() const noexcept;
  /// Rows affected by INSERT/UPDATE/DELETE (PQcmdTuples), 0 when not applicable.
  [[nodiscard]] long affected() const;
  /// True when the value is SQL NULL.
  [[nodiscard]] bool is_null(int row, int col) const;
  /// Raw value (text, or bytes for binary results); empty for NULL.
  [[nodiscard]] std::string_view view(int row, int col) const;
  /// Value as a string (empty for NULL).
  [[nodiscard]] std::string text(int row, int col) const;
  /// Value as a 64-bit integer; throws DbError on NULL or bad text.
  [[nodiscard]] std::int64_t int64(int row, int col) const;
  /// Value as a double; throws DbError on NULL or bad text.
  [[nodiscard]] double real(int row, int col) const;
  /// Value as a boolean ('t'/'f'); throws DbError on NULL.
  [[nodiscard]] bool boolean(int row, int col) const;
  /// Optional value: std::nullopt for NULL, else the text.
  [[nodiscard]] std::optional<std::string> optional_text(int row, int col) const;
  /// Column index by name; throws DbError when absent.
  [[nodiscard]] int column(const char* name) const;
  /// The underlying handle (for libpq calls not wrapped here).
  [[nodiscard]] pg_result* native() const noexcept { return r_; }

 private:
  pg_result* r_;
};

/**
 * @brief Positional statement parameters ($1, $2, …).
 *
 * Text values are copied and owned; binary() refers to caller memory, which
 * must outlive the exec call (used for large bytea chunks, to avoid a copy).
 */
class Params {
 public:
  /// Appends a text value.
  Params& text(std::string v);
  /// Appends a 64-bit integer.
  Params& int64(std::int64_t v);
  /// Appends a double (printed with round-trip precision).
  Params& real(double v);
  /// Appends a boolean.
  Params& boolean(bool v);
  /// Appends SQL NULL.
  Params& null();
  /// Appends an optional text value (NULL when empty optional).
  Params& optional_text(const std::optional<std::string>& v);
  /// Appends an optional integer (NULL when empty optional).
  Params& optional_int64(const std::optional<std::int64_t>& v);
  /// Appends a binary value (bytea) referring to caller memory.
  Params& binary(const void* data, std::size_t size);

  /// Number of parameters.
  [[nodiscard]] int size() const noexcept { return static_cast<int>(values_.size()); }
  /// Pointers for PQexecParams.
  [[nodiscard]] const char* const* values() const noexcept { return values_.data(); }
  /// Lengths for PQexecParams.
  [[nodiscard]] const int* lengths() const noexcept { return lengths_.data(); }
  /// Formats (0 text, 1 binary) for PQexecParams.
  [[nodiscard]] const int* formats() const noexcept { return formats_.data(); }

 private:
  std::deque<std::string> owned_;
  std::vector<const char*> values_;
  std::vector<int> lengths_;
  std::vector<int> formats_;
  Params& push_owned(std::string v);
};

/// An asynchronous notification received on a LISTEN connection.
struct Notification {
  std::string channel;  ///< channel name
  std::string payload;  ///< payload text (may be empty)
};

/// One libpq connection (not thread-safe: one thread at a time).
class Connection {
 public:
  /// Connects with a conninfo string or postgresql:// URL; throws DbError.
  explicit Connection(const std::string& conninfo);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  /// Runs one or more statements without parameters.
  Result exec(const std::string& sql);
  /// Runs one statement with parameters; text results.
  Result exec(const std::string& sql, const Params& params);
  /// Runs one statement with parameters; binary results (e.g. bytea).
  Result exec_binary(const std::string& sql, const Params& params);

  /// True when the connection is usable and not inside a transaction.
  [[nodiscard]] bool idle_ok() const;
  /// True when the connection to the server is up (as far as libpq knows, without asking).
  [[nodiscard]] bool ok() const;
  /**
   * @brief True when an idle connection is still up: false when the server
   *        sent anything meanwhile (checked without waiting: a closed socket
   *        after the server died, the FATAL of a fast shutdown), so that a
   *        dead connection is found before a request runs on it. For idle
   *        connections without LISTEN only.
   */
  [[nodiscard]] bool alive();
  /// Socket descriptor (for waiting on notifications).
  [[nodiscard]] int socket() const;
  /**
   * @brief Runs `COPY … TO STDOUT` and hands each row (as sent by the server)
   *        to `sink`; returns the number of rows. Memory stays one row.
   */
  long copy_out(const std::string& copy_sql, const std::function<void(std::string_view)>& sink);
  /// Issues LISTEN on a channel (identifier is quoted).
  void listen(const std::string& channel);
  /**
   * @brief Waits up to `timeout` for notifications and returns those received.
   * Throws DbError when the connection is lost.
   */
  std::vector<Notification> wait_notifications(std::chrono::milliseconds timeout);
  /// libpq's message of the last error (for tests and debugging: it may quote
  /// values, so it goes into no response and no log line).
  [[nodiscard]] std::string last_error() const;
  /// The native handle (for libpq calls not wrapped here).
  [[nodiscard]] pg_conn* native() const noexcept { return c_; }

 private:
  pg_conn* c_;
  Result check(pg_result* r, const std::string& sql);
  std::vector<Notification> drain_notifications();
};

/// Scoped transaction: BEGIN in the constructor, ROLLBACK unless commit() was called.
class Transaction {
 public:
  /// Begins a transaction; `mode` is appended to BEGIN (e.g. "ISOLATION LEVEL SERIALIZABLE").
  explicit Transaction(Connection& c, const std::string& mode = {});
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  /// Commits; afterwards the destructor does nothing.
  void commit();
  /// Rolls back now; afterwards the destructor does nothing.
  void rollback();
  /// The connection the transaction runs on.
  Connection& connection() noexcept { return c_; }

 private:
  Connection& c_;
  bool open_ = true;
};

/// COPY … FROM STDIN writer; the destructor aborts the COPY unless finish() succeeded.
class CopyIn {
 public:
  /// Starts the COPY statement (e.g. "COPY t (a,b) FROM STDIN").
  CopyIn(Connection& c, const std::string& copy_sql);
  ~CopyIn();
  CopyIn(const CopyIn&) = delete;
  CopyIn& operator=(const CopyIn&) = delete;
  /// Sends data (text format rows, tab separated, newline terminated).
  void write(std::string_view data);
  /// Ends the COPY and returns the number of rows loaded.
  long finish();

 private:
  Connection& c_;
  std::string sql_;
  bool open_ = true;
};

/// Escapes a value for the COPY text format (backslash, tab, newline, CR).
std::string copy_escape(std::string_view v);

/// Quotes an SQL identifier (double quotes doubled).
std::string quote_identifier(std::string_view id);

}  // namespace strapgrav::db
