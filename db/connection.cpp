#include "db/connection.hpp"

#include "db/connection_options.hpp"

#include <libpq-fe.h>
#include <poll.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <system_error>

namespace strapgrav::db {

namespace {

std::string trim_message(const char* m) {
  std::string s = m ? m : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

/// The DbError of the failed result `r` (null: none came back) of `sql` on `c`.
DbError server_error(pg_conn* c, const pg_result* r, const std::string& sql) {
  const char* state = r ? PQresultErrorField(r, PG_DIAG_SQLSTATE) : nullptr;
  std::string s = state ? state : "";
  // libpq's own errors (the server went away mid-statement) carry no SQLSTATE.
  if (s.empty() && (!r || PQstatus(c) != CONNECTION_OK)) s = "08006";
  const char* constraint = r ? PQresultErrorField(r, PG_DIAG_CONSTRAINT_NAME) : nullptr;
  return DbError::from_server(statement_name(sql), s, constraint ? constraint : "");
}

/// Why a connection attempt failed, in libpq's last words ("Connection
/// refused", "No such file or directory"): the end of its first line, without
/// the socket path or host it names before.
std::string connect_reason(const char* m) {
  std::string s = trim_message(m);
  s = s.substr(0, s.find('\n'));
  if (auto p = s.rfind(": "); p != std::string::npos) s = s.substr(p + 2);
  while (!s.empty() && s.front() == ' ') s.erase(0, 1);
  return s;
}

}  // namespace

// ---------------------------------------------------------------- Result

Result::Result(pg_result* r) noexcept : r_(r) {}
Result::~Result() {
  if (r_) PQclear(r_);
}
Result::Result(Result&& o) noexcept : r_(o.r_) { o.r_ = nullptr; }
Result& Result::operator=(Result&& o) noexcept {
  if (this != &o) {
    if (r_) PQclear(r_);
    r_ = o.r_;
    o.r_ = nullptr;
  }
  return *this;
}

int Result::rows() const noexcept { return r_ ? PQntuples(r_) : 0; }
int Result::columns() const noexcept { return r_ ? PQnfields(r_) : 0; }

long Result::affected() const {
  if (!r_) return 0;
  const char* t = PQcmdTuples(r_);
  if (!t || !*t) return 0;
  return std::strtol(t, nullptr, 10);
}

bool Result::is_null(int row, int col) const {
  if (!r_ || row < 0 || row >= rows() || col < 0 || col >= columns())
    throw DbError("result: no value at row " + std::to_string(row) + ", column " +
                  std::to_string(col));
  return PQgetisnull(r_, row, col) != 0;
}

std::string_view Result::view(int row, int col) const {
  if (is_null(row, col)) return {};
  return {PQgetvalue(r_, row, col), static_cast<std::size_t>(PQgetlength(r_, row, col))};
}

std::string Result::text(int row, int col) const { return std::string(view(row, col)); }

std::int64_t Result::int64(int row, int col) const {
  if (is_null(row, col))
    throw DbError(std::string("result: column ") + PQfname(r_, col) + " is NULL");
  std::string_view v = view(row, col);
  std::int64_t out = 0;
  auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
  if (ec != std::errc() || p != v.data() + v.size())
    throw DbError(std::string("result: column ") + PQfname(r_, col) + " is not an integer: " +
                  std::string(v));
  return out;
}

double Result::real(int row, int col) const {
  if (is_null(row, col))
    throw DbError(std::string("result: column ") + PQfname(r_, col) + " is NULL");
  std::string v = text(row, col);
  char* end = nullptr;
  double d = std::strtod(v.c_str(), &end);
  if (end == v.c_str()) throw DbError("result: not a number: " + v);
  return d;
}

bool Result::boolean(int row, int col) const {
  if (is_null(row, col))
    throw DbError(std::string("result: column ") + PQfname(r_, col) + " is NULL");
  return view(row, col) == "t";
}

std::optional<std::string> Result::optional_text(int row, int col) const {
  if (is_null(row, col)) return std::nullopt;
  return text(row, col);
}

int Result::column(const char* name) const {
  int c = r_ ? PQfnumber(r_, name) : -1;
  if (c < 0) throw DbError(std::string("result: no column ") + name);
  return c;
}

// ---------------------------------------------------------------- Params

Params& Params::push_owned(std::string v) {
  owned_.push_back(std::move(v));
  values_.push_back(owned_.back().c_str());
  lengths_.push_back(static_cast<int>(owned_.back().size()));
  formats_.push_back(0);
  return *this;
}

Params& Params::text(std::string v) { return push_owned(std::move(v)); }
Params& Params::int64(std::int64_t v) { return push_owned(std::to_string(v)); }
Params& Params::real(double v) {
  char buf[64];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
  (void)ec;
  return push_owned(std::string(buf, p));
}
Params& Params::boolean(bool v) { return push_owned(v ? "true" : "false"); }
Params& Params::null() {
  values_.push_back(nullptr);
  lengths_.push_back(0);
  formats_.push_back(0);
  return *this;
}
Params& Params::optional_text(const std::optional<std::string>& v) {
  return v ? text(*v) : null();
}
Params& Params::optional_int64(const std::optional<std::int64_t>& v) {
  return v ? int64(*v) : null();
}
Params& Params::binary(const void* data, std::size_t size) {
  values_.push_back(static_cast<const char*>(data));
  lengths_.push_back(static_cast<int>(size));
  formats_.push_back(1);
  return *this;
}

// ---------------------------------------------------------------- Connection

namespace {

/// Opens `conninfo` with the TCP time-outs of db/connection_options.hpp added
/// where it sets none (as it is when libpq cannot parse it: libpq says why).
pg_conn* connect_with_timeouts(const std::string& conninfo) {
  const std::vector<ConnParam> params = with_network_timeouts(conninfo);
  if (params.empty()) return PQconnectdb(conninfo.c_str());
  std::vector<const char*> keywords, values;
  for (const ConnParam& p : params) {
    keywords.push_back(p.keyword.c_str());
    values.push_back(p.value.c_str());
  }
  keywords.push_back(nullptr);
  values.push_back(nullptr);
  // expand_dbname 0: the parsed dbname is a name, not another conninfo.
  return PQconnectdbParams(keywords.data(), values.data(), 0);
}

}  // namespace

Connection::Connection(const std::string& conninfo) : c_(connect_with_timeouts(conninfo)) {
  if (!c_) throw DbError("database: out of memory while connecting");
  if (PQstatus(c_) != CONNECTION_OK) {
    const std::string reason = connect_reason(PQerrorMessage(c_));
    PQfinish(c_);
    c_ = nullptr;
    throw DbError::from_server("connect", "08001", {}, reason);
  }
  // Quiet NOTICE messages (CREATE TABLE IF NOT EXISTS …) instead of stderr noise.
  PQsetNoticeProcessor(c_, [](void*, const char*) {}, nullptr);
}

Connection::~Connection() {
  if (c_) PQfinish(c_);
}

Result Connection::check(pg_result* r, const std::string& sql) {
  Result res(r);
  if (!r) throw server_error(c_, nullptr, sql);
  ExecStatusType st = PQresultStatus(r);
  if (st == PGRES_COMMAND_OK || st == PGRES_TUPLES_OK || st == PGRES_COPY_IN ||
      st == PGRES_EMPTY_QUERY)
    return res;
  throw server_error(c_, r, sql);
}

Result Connection::exec(const std::string& sql) { return check(PQexec(c_, sql.c_str()), sql); }

Result Connection::exec(const std::string& sql, const Params& p) {
  return check(PQexecParams(c_, sql.c_str(), p.size(), nullptr, p.values(), p.lengths(),
                            p.formats(), 0),
               sql);
}

Result Connection::exec_binary(const std::string& sql, const Params& p) {
  return check(PQexecParams(c_, sql.c_str(), p.size(), nullptr, p.values(), p.lengths(),
                            p.formats(), 1),
               sql);
}

bool Connection::ok() const { return c_ && PQstatus(c_) == CONNECTION_OK; }

bool Connection::alive() {
  if (!ok()) return false;
  pollfd fd{};
  fd.fd = PQsocket(c_);
  fd.events = POLLIN;
  if (fd.fd < 0) return false;
  // An idle pooled connection (no LISTEN) has nothing to read: anything
  // there is the server closing it (EOF) or its last words (the FATAL of
  // pg_terminate_backend or a fast shutdown, 57P01), after which libpq only
  // notices the EOF on a later read. Taken as dead: at worst a reconnect.
  if (::poll(&fd, 1, 0) != 0) return false;
  return true;
}

bool Connection::idle_ok() const { return ok() && PQtransactionStatus(c_) == PQTRANS_IDLE; }

int Connection::socket() const { return PQsocket(c_); }

std::string Connection::last_error() const { return trim_message(PQerrorMessage(c_)); }

long Connection::copy_out(const std::string& copy_sql,
                          const std::function<void(std::string_view)>& sink) {
  Result start(PQexec(c_, copy_sql.c_str()));
  if (!start.native() || PQresultStatus(start.native()) != PGRES_COPY_OUT) {
    if (!start.native() || PQresultStatus(start.native()) == PGRES_FATAL_ERROR)
      throw server_error(c_, start.native(), copy_sql);
    throw DbError("database: " + statement_name(copy_sql) + ": not a COPY TO STDOUT statement");
  }
  long rows = 0;
  std::string failure;
  for (;;) {
    char* buf = nullptr;
    int n = PQgetCopyData(c_, &buf, 0);
    if (n > 0) {
      try {
        if (failure.empty()) sink(std::string_view(buf, static_cast<std::size_t>(n)));
      } catch (const std::exception& e) {
        failure = e.what();  // keep draining so the connection stays usable
      }
      PQfreemem(buf);
      ++rows;
      continue;
    }
    break;
  }
  std::optional<DbError> error;
  while (PGresult* r = PQgetResult(c_)) {
    if (PQresultStatus(r) != PGRES_COMMAND_OK && !error) error = server_error(c_, r, copy_sql);
    PQclear(r);
  }
  if (error) throw *error;
  if (PQstatus(c_) != CONNECTION_OK) throw server_error(c_, nullptr, copy_sql);
  if (!failure.empty()) throw std::runtime_error(failure);
  return rows;
}

void Connection::listen(const std::string& channel) { exec("LISTEN " + quote_identifier(channel)); }

std::vector<Notification> Connection::drain_notifications() {
  std::vector<Notification> out;
  while (PGnotify* n = PQnotifies(c_)) {
    out.push_back({n->relname ? n->relname : "", n->extra ? n->extra : ""});
    PQfreemem(n);
  }
  return out;
}

std::vector<Notification> Connection::wait_notifications(std::chrono::milliseconds timeout) {
  if (PQconsumeInput(c_) == 0)
    throw DbError::from_server("listen", "08006");
  std::vector<Notification> out = drain_notifications();
  if (!out.empty()) return out;
  pollfd fd{};
  fd.fd = PQsocket(c_);
  fd.events = POLLIN;
  if (fd.fd < 0) throw DbError::from_server("listen", "08006");
  int rc = ::poll(&fd, 1, static_cast<int>(timeout.count()));
  if (rc < 0 && errno != EINTR)
    throw DbError(std::string("database: poll failed: ") + std::strerror(errno));
  if (rc > 0) {
    if (PQconsumeInput(c_) == 0) throw DbError::from_server("listen", "08006");
    out = drain_notifications();
  }
  return out;
}

// ---------------------------------------------------------------- Transaction

Transaction::Transaction(Connection& c, const std::string& mode) : c_(c) {
  c_.exec(mode.empty() ? "BEGIN" : "BEGIN " + mode);
}

Transaction::~Transaction() {
  if (open_) {
    try {
      c_.exec("ROLLBACK");
    } catch (...) {
      // The connection is broken; the pool discards it (not idle).
    }
  }
}

void Transaction::commit() {
  open_ = false;
  c_.exec("COMMIT");
}

void Transaction::rollback() {
  open_ = false;
  c_.exec("ROLLBACK");
}

// ---------------------------------------------------------------- CopyIn

CopyIn::CopyIn(Connection& c, const std::string& copy_sql) : c_(c), sql_(copy_sql) {
  Result r = c_.exec(copy_sql);
  if (PQresultStatus(r.native()) != PGRES_COPY_IN) {
    open_ = false;
    throw DbError("database: " + statement_name(copy_sql) + ": not a COPY FROM STDIN statement");
  }
}

CopyIn::~CopyIn() {
  if (open_) {
    PQputCopyEnd(c_.native(), "aborted by client");
    while (PGresult* r = PQgetResult(c_.native())) PQclear(r);
  }
}

void CopyIn::write(std::string_view data) {
  if (!open_) throw DbError("database: " + statement_name(sql_) + ": COPY already finished");
  if (data.empty()) return;
  if (PQputCopyData(c_.native(), data.data(), static_cast<int>(data.size())) != 1)
    throw server_error(c_.native(), nullptr, sql_);
}

long CopyIn::finish() {
  if (!open_) throw DbError("database: COPY already finished");
  open_ = false;
  if (PQputCopyEnd(c_.native(), nullptr) != 1)
    throw server_error(c_.native(), nullptr, sql_);
  long rows = 0;
  std::optional<DbError> error;
  while (PGresult* r = PQgetResult(c_.native())) {
    if (PQresultStatus(r) == PGRES_COMMAND_OK) {
      const char* t = PQcmdTuples(r);
      rows = t && *t ? std::strtol(t, nullptr, 10) : 0;
    } else if (!error) {
      error = server_error(c_.native(), r, sql_);
    }
    PQclear(r);
  }
  if (error) throw *error;
  return rows;
}

// ---------------------------------------------------------------- helpers

std::string copy_escape(std::string_view v) {
  std::string out;
  out.reserve(v.size());
  for (char ch : v) {
    switch (ch) {
      case '\\': out += "\\\\"; break;
      case '\t': out += "\\t"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      default: out += ch;
    }
  }
  return out;
}

std::string quote_identifier(std::string_view id) {
  std::string out = "\"";
  for (char ch : id) {
    if (ch == '"') out += '"';
    out += ch;
  }
  out += '"';
  return out;
}

}  // namespace strapgrav::db
