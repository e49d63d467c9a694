// DbError and the SQLSTATE classification (db/db_error.hpp): what reaches a
// message is the statement name and the SQLSTATE, never the statement's text
// or its values (issue 13, defect 5).
#include <gtest/gtest.h>

#include <string>

#include "db/db_error.hpp"

using namespace strapgrav::db;

TEST(DbError, StatementNamesAreVerbAndFirstTableWithoutTextOrValues) {
  EXPECT_EQ(statement_name("INSERT INTO uploads AS u (flight_id, kind) VALUES ($1, $2) RETURNING id"), "insert uploads");
  EXPECT_EQ(statement_name("  UPDATE jobs SET state = 'x' WHERE id = $1"), "update jobs");
  EXPECT_EQ(statement_name("DELETE FROM uploads WHERE flight_id = $1"), "delete uploads");
  EXPECT_EQ(statement_name("COPY gravity_rows (a, b) FROM STDIN"), "copy gravity_rows");
  // The table of the outer FROM, not of a sub-query in the column list.
  EXPECT_EQ(statement_name("SELECT id, (SELECT count(*) FROM upload_chunks k) FROM uploads u WHERE id = $1"),
            "select uploads");
  // Literals are skipped whole: a FROM inside one is no table.
  EXPECT_EQ(statement_name("SELECT to_char(now(), 'HH24 FROM secret') FROM jobs"), "select jobs");
  EXPECT_EQ(statement_name("SELECT pg_notify($1, 'queued')"), "select");
  EXPECT_EQ(statement_name("WITH next AS (SELECT id FROM jobs FOR UPDATE) SELECT * FROM next"), "with jobs");
  EXPECT_EQ(statement_name("BEGIN ISOLATION LEVEL SERIALIZABLE"), "begin");
  EXPECT_EQ(statement_name(""), "statement");
}

TEST(DbError, TheSqlstateClassDecidesTheAnswer) {
  for (const char* s : {"08006", "08001", "08P01", "57P01", "57P02", "57P03", "53300", "53100", "57014"})
    EXPECT_EQ(classify_sqlstate(s), DbFailure::Unavailable) << s;
  for (const char* s : {"23505", "23503", "40001", "40P01", "55P03"})
    EXPECT_EQ(classify_sqlstate(s), DbFailure::Conflict) << s;
  for (const char* s : {"22021", "22P02", "22003", "23502", "23514"})
    EXPECT_EQ(classify_sqlstate(s), DbFailure::BadValue) << s;
  for (const char* s : {"42601", "42P01", "XX000", "58030", "", "0800"})
    EXPECT_EQ(classify_sqlstate(s), DbFailure::Internal) << s;
  for (const char* s : {"08006", "57P01", "57P03", "53300"}) EXPECT_TRUE(is_connection_sqlstate(s)) << s;
  for (const char* s : {"23505", "40001", "57014", ""}) EXPECT_FALSE(is_connection_sqlstate(s)) << s;
}

TEST(DbError, AServerErrorNamesStatementConditionAndSqlstateOnly) {
  const DbError e = DbError::from_server(statement_name("INSERT INTO uploads (flight_id) VALUES ($1)"), "23505",
                                         "uploads_one_partial");
  const std::string what = e.what();
  EXPECT_EQ(what, "database: insert uploads: unique violation (SQLSTATE 23505)");
  EXPECT_EQ(what.find("uploads_one_partial"), std::string::npos);  // kept for mapping only
  EXPECT_EQ(e.constraint(), "uploads_one_partial");
  EXPECT_EQ(e.statement(), "insert uploads");
  EXPECT_EQ(e.failure(), DbFailure::Conflict);
  EXPECT_FALSE(e.connection_lost());
  const DbError lost = DbError::from_server("select jobs", "08006");
  EXPECT_TRUE(lost.connection_lost());
  EXPECT_EQ(std::string(lost.what()), "database: select jobs: connection failure (SQLSTATE 08006)");
  // Our own errors keep our message.
  const DbError ours("upload 5: offset 0 no longer matches", "40001");
  EXPECT_EQ(std::string(ours.what()), "upload 5: offset 0 no longer matches");
  EXPECT_TRUE(ours.statement().empty());
  EXPECT_EQ(sqlstate_condition("22Q99"), "data exception");  // unknown code: its class
}
