// The network time-outs added to every connection's parameters
// (db/connection_options.hpp): present when the caller set none, the
// caller's own values kept, both conninfo forms, nothing for a string libpq
// cannot parse.
#include <gtest/gtest.h>

#include <map>

#include "db/connection_options.hpp"

using namespace strapgrav::db;

namespace {

std::map<std::string, std::string> as_map(const std::vector<ConnParam>& v) {
  std::map<std::string, std::string> m;
  for (const ConnParam& p : v) {
    EXPECT_EQ(m.count(p.keyword), 0u) << "keyword twice: " << p.keyword;
    m[p.keyword] = p.value;
  }
  return m;
}

}  // namespace

TEST(ConnectionOptions, AddsTheTimeoutsToAKeyValueConninfo) {
  const auto m = as_map(with_network_timeouts("host=10.0.0.1 port=5433 dbname=strapgrav user=sg"));
  EXPECT_EQ(m.at("host"), "10.0.0.1");
  EXPECT_EQ(m.at("port"), "5433");
  EXPECT_EQ(m.at("dbname"), "strapgrav");
  EXPECT_EQ(m.at("user"), "sg");
  EXPECT_EQ(m.at("connect_timeout"), std::to_string(kConnectTimeout_s));
  EXPECT_EQ(m.at("keepalives"), "1");
  EXPECT_EQ(m.at("keepalives_idle"), std::to_string(kKeepalivesIdle_s));
  EXPECT_EQ(m.at("keepalives_interval"), std::to_string(kKeepalivesInterval_s));
  EXPECT_EQ(m.at("keepalives_count"), std::to_string(kKeepalivesCount));
  EXPECT_EQ(m.at("tcp_user_timeout"), std::to_string(kTcpUserTimeout_ms));
  EXPECT_EQ(m.size(), 10u);
}

TEST(ConnectionOptions, KeepsTheCallersOwnValues) {
  const auto m = as_map(with_network_timeouts("host=/tmp connect_timeout=3 tcp_user_timeout=0 keepalives=0"));
  EXPECT_EQ(m.at("connect_timeout"), "3");
  EXPECT_EQ(m.at("tcp_user_timeout"), "0");
  EXPECT_EQ(m.at("keepalives"), "0");
  EXPECT_EQ(m.at("keepalives_idle"), std::to_string(kKeepalivesIdle_s));  // unset: added
}

TEST(ConnectionOptions, ReadsAUrl) {
  const auto m = as_map(with_network_timeouts("postgresql://sg:secret@db.example:6543/prod?keepalives_idle=30"));
  EXPECT_EQ(m.at("host"), "db.example");
  EXPECT_EQ(m.at("port"), "6543");
  EXPECT_EQ(m.at("user"), "sg");
  EXPECT_EQ(m.at("password"), "secret");
  EXPECT_EQ(m.at("dbname"), "prod");
  EXPECT_EQ(m.at("keepalives_idle"), "30");
  EXPECT_EQ(m.at("tcp_user_timeout"), std::to_string(kTcpUserTimeout_ms));
}

TEST(ConnectionOptions, NothingForAStringLibpqCannotParse) {
  EXPECT_TRUE(with_network_timeouts("host='unterminated").empty());
  EXPECT_TRUE(with_network_timeouts("nosuchkeyword=1").empty());
}
