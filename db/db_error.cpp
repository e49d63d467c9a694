#include "db/db_error.hpp"

#include <array>
#include <cctype>
#include <utility>
#include <vector>

namespace strapgrav::db {

namespace {

bool starts_with(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

// Conditions named in the PostgreSQL manual, Appendix A, that the service
// meets; the rest are named by their class.
constexpr std::array<std::pair<std::string_view, std::string_view>, 27> kConditions{{
    {"08000", "connection exception"},
    {"08001", "cannot connect to the server"},
    {"08003", "connection does not exist"},
    {"08006", "connection failure"},
    {"08007", "transaction resolution unknown"},
    {"08P01", "protocol violation"},
    {"22001", "string data right truncation"},
    {"22003", "numeric value out of range"},
    {"22021", "character not in repertoire"},
    {"22P02", "invalid text representation"},
    {"23502", "not null violation"},
    {"23503", "foreign key violation"},
    {"23505", "unique violation"},
    {"23514", "check violation"},
    {"25P02", "in failed SQL transaction"},
    {"40001", "serialization failure"},
    {"40P01", "deadlock detected"},
    {"42601", "syntax error"},
    {"42703", "undefined column"},
    {"42P01", "undefined table"},
    {"53100", "disk full"},
    {"53200", "out of memory"},
    {"53300", "too many connections"},
    {"55P03", "lock not available"},
    {"57014", "query canceled"},
    {"57P01", "admin shutdown"},
    {"57P02", "crash shutdown"},
}};

constexpr std::array<std::pair<std::string_view, std::string_view>, 16> kClasses{{
    {"08", "connection exception"},
    {"0A", "feature not supported"},
    {"22", "data exception"},
    {"23", "integrity constraint violation"},
    {"25", "invalid transaction state"},
    {"28", "invalid authorization specification"},
    {"3D", "invalid catalog name"},
    {"40", "transaction rollback"},
    {"42", "syntax error or access rule violation"},
    {"53", "insufficient resources"},
    {"54", "program limit exceeded"},
    {"55", "object not in prerequisite state"},
    {"57", "operator intervention"},
    {"58", "system error"},
    {"P0", "PL/pgSQL error"},
    {"XX", "internal error"},
}};

/// The words of a statement, lower-cased, with literals and quoted names left out.
struct Word {
  std::string text;
  int depth;  // parenthesis depth where it stands
};

std::vector<Word> words_of(std::string_view sql) {
  std::vector<Word> out;
  int depth = 0;
  for (std::size_t i = 0; i < sql.size();) {
    const char ch = sql[i];
    if (ch == '\'' || ch == '"') {  // a literal or a quoted identifier: skipped whole
      const std::size_t end = sql.find(ch, i + 1);
      i = end == std::string_view::npos ? sql.size() : end + 1;
    } else if (ch == '(') {
      ++depth, ++i;
    } else if (ch == ')') {
      --depth, ++i;
    } else if (std::isalpha(static_cast<unsigned char>(ch)) || ch == '_') {
      std::string w;
      while (i < sql.size() && (std::isalnum(static_cast<unsigned char>(sql[i])) || sql[i] == '_' || sql[i] == '.'))
        w += static_cast<char>(std::tolower(static_cast<unsigned char>(sql[i++])));
      out.push_back({std::move(w), depth});
    } else {
      ++i;
    }
  }
  return out;
}

/// The word after the first `keyword` (at depth 0 unless `any_depth`), or empty.
std::string after(const std::vector<Word>& w, std::string_view keyword, bool any_depth = false) {
  for (std::size_t i = 0; i + 1 < w.size(); ++i)
    if (w[i].text == keyword && (any_depth || w[i].depth == 0)) return w[i + 1].text;
  return {};
}

}  // namespace

DbError::DbError(const std::string& message, std::string sqlstate)
    : std::runtime_error(message), sqlstate_(std::move(sqlstate)) {}

DbError::DbError(const std::string& message, std::string sqlstate, std::string statement,
                 std::string constraint)
    : std::runtime_error(message), sqlstate_(std::move(sqlstate)), statement_(std::move(statement)),
      constraint_(std::move(constraint)) {}

DbError DbError::from_server(std::string statement, std::string sqlstate, std::string constraint,
                             const std::string& reason) {
  std::string message = "database: " + statement + ": " + sqlstate_condition(sqlstate);
  if (!sqlstate.empty()) message += " (SQLSTATE " + sqlstate + ")";
  if (!reason.empty()) message += ": " + reason;
  return DbError(message, std::move(sqlstate), std::move(statement), std::move(constraint));
}

DbFailure DbError::failure() const noexcept { return classify_sqlstate(sqlstate_); }

bool DbError::connection_lost() const noexcept { return is_connection_sqlstate(sqlstate_); }

bool is_connection_sqlstate(std::string_view s) noexcept {
  return starts_with(s, "08") || s == "57P01" || s == "57P02" || s == "57P03" || s == "53300";
}

DbFailure classify_sqlstate(std::string_view s) noexcept {
  if (s.size() != 5) return DbFailure::Internal;
  if (is_connection_sqlstate(s) || starts_with(s, "53") || starts_with(s, "57"))
    return DbFailure::Unavailable;
  if (s == "23505" || s == "23503" || s == "23P01" || starts_with(s, "40") || s == "55P03")
    return DbFailure::Conflict;
  if (starts_with(s, "22") || s == "23502" || s == "23514") return DbFailure::BadValue;
  return DbFailure::Internal;
}

std::string sqlstate_condition(std::string_view s) {
  for (const auto& [code, name] : kConditions)
    if (code == s) return std::string(name);
  for (const auto& [cls, name] : kClasses)
    if (starts_with(s, cls)) return std::string(name);
  return s.empty() ? "error without SQLSTATE" : "error";
}

std::string statement_name(std::string_view sql) {
  const std::vector<Word> w = words_of(sql);
  if (w.empty()) return "statement";
  const std::string& verb = w.front().text;
  std::string object;
  if (verb == "insert") object = after(w, "into");
  else if (verb == "update") object = w.size() > 1 ? w[1].text : "";
  else if (verb == "delete") object = after(w, "from");
  else if (verb == "copy" || verb == "truncate") object = w.size() > 1 ? w[1].text : "";
  else if (verb == "select") object = after(w, "from");
  else if (verb == "with") {
    // The first table the common table expressions read or write.
    for (std::size_t i = 1; i + 1 < w.size() && object.empty(); ++i)
      if (w[i].text == "from" || w[i].text == "into" || w[i].text == "update") object = w[i + 1].text;
  }
  return object.empty() ? verb : verb + " " + object;
}

}  // namespace strapgrav::db
