/**
 * @file db_error.hpp
 * @brief DbError, the exception of every failed database operation, and the
 *        SQLSTATE classification that decides how a failure is answered.
 *
 * A server error never carries the server's text: PostgreSQL's messages
 * quote constraint names, statement fragments and parameter values
 * ("Key (flight_id, kind)=(7, imu) already exists"), which must reach
 * neither a response nor our log (issue 13, defect 5). what() gives the
 * statement name (statement_name(): verb and first table, e.g.
 * "insert uploads"), the condition and the SQLSTATE; PostgreSQL's own log
 * keeps the details. SQLSTATE classes: PostgreSQL manual, Appendix A
 * ("PostgreSQL Error Codes").
 */
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace strapgrav::db {

/// How a failure should be answered; decided by the SQLSTATE class.
enum class DbFailure {
  Unavailable,  ///< the server is away or refuses work now (08, 57P01-03, 53): retry later (503)
  Conflict,     ///< a concurrent change won (23505, 23503, 40): the request may be repeated (409)
  BadValue,     ///< a value the database does not take (22, 23502, 23514): the request is wrong (400)
  Internal,     ///< anything else (42 syntax, XX internal, …): a defect of ours (500)
};

/// A failed database operation; what() holds no server text (see the file comment).
class DbError : public std::runtime_error {
 public:
  /// An error of our own: `message` is ours; @param sqlstate five characters or empty
  explicit DbError(const std::string& message, std::string sqlstate = {});
  /**
   * @brief An error the server (or libpq) reported while running `statement`.
   * @param statement statement name (statement_name()), or "connect"
   * @param sqlstate the server's SQLSTATE (empty: none given)
   * @param constraint the constraint a 23xxx error names (for mapping only, never shown)
   * @param reason extra text of our choosing for what() (e.g. why a connect failed), may be empty
   */
  static DbError from_server(std::string statement, std::string sqlstate,
                             std::string constraint = {}, const std::string& reason = {});

  /// SQLSTATE of the error ("23505" unique violation, …), empty if none.
  [[nodiscard]] const std::string& sqlstate() const noexcept { return sqlstate_; }
  /// Name of the statement that failed ("insert uploads", "connect"); empty for our own errors.
  [[nodiscard]] const std::string& statement() const noexcept { return statement_; }
  /// Constraint named by an integrity violation (e.g. "uploads_one_partial"); empty otherwise.
  [[nodiscard]] const std::string& constraint() const noexcept { return constraint_; }
  /// How the failure should be answered (classify_sqlstate()).
  [[nodiscard]] DbFailure failure() const noexcept;
  /// True when the connection (or the server) is gone: the pool discards it and reconnects.
  [[nodiscard]] bool connection_lost() const noexcept;

 private:
  DbError(const std::string& message, std::string sqlstate, std::string statement,
          std::string constraint);
  std::string sqlstate_;
  std::string statement_;
  std::string constraint_;
};

/// The answer for a SQLSTATE (empty: Internal); see DbFailure.
DbFailure classify_sqlstate(std::string_view sqlstate) noexcept;

/**
 * True for SQLSTATEs of a lost or refused connection: class 08, 57P01
 * admin_shutdown, 57P02 crash_shutdown, 57P03 cannot_connect_now, 53300
 * too_many_connections (also the pool's own time-out).
 */
bool is_connection_sqlstate(std::string_view sqlstate) noexcept;

/// The condition's name in words ("unique violation", "connection failure", or the class's name).
std::string sqlstate_condition(std::string_view sqlstate);

/**
 * @brief A statement's name for messages and logs: its verb and the first
 *        table it names ("insert uploads", "update jobs", "select" for
 *        `SELECT 1`), never its text or values.
 */
std::string statement_name(std::string_view sql);

}  // namespace strapgrav::db
