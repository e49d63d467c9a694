// Uploads through the HTTP API on loopback (the fixture: http_fixture.hpp):
// resumed, stalled, repeated and refused files, the purge of superseded
// ones, and a validator that fails.
#include "tests/integration/http_fixture.hpp"

using namespace strapgrav;
using namespace std::chrono_literals;
using nlohmann::json;
using strapgrav::testing::Client;
using strapgrav::testing::Http;
using strapgrav::testing::PgEnvironment;
using strapgrav::testing::Reply;
using strapgrav::testing::kUploadLimit;
using strapgrav::testing::pseudo_random;

TEST_F(Http, InterruptedUploadResumesToTheSameSha256) {
  Client a(port, crew_a);
  std::int64_t cid = make_campaign(a);
  const std::string data = pseudo_random(5 * (1 << 20) + 12345, 7);
  const std::string expect = api::sha256_hex(data);

  std::int64_t whole = make_flight(a, cid);
  Reply w = upload(a, whole, "imu", data);
  ASSERT_EQ(w.status, 201) << w.body;
  EXPECT_EQ(w.json()["sha256"], expect);

  for (const bool by_range : {true, false}) {
    SCOPED_TRACE(by_range ? "Content-Range" : "?offset");
    std::int64_t fid = make_flight(a, cid);
    const std::string path = "/v1/flights/" + std::to_string(fid) + "/imu";
    const std::size_t cut = by_range ? data.size() / 2 : data.size() / 3;
    {
      auto s = raw_request("PUT " + path + " HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + crew_a +
                               "\r\nContent-Length: " + std::to_string(data.size()) + "\r\n\r\n",
                           data.substr(0, cut));
      boost::beast::error_code ec;
      s.socket().shutdown(boost::asio::ip::tcp::socket::shutdown_both, ec);
      s.close();
    }
    // The server keeps every byte that arrived.
    json st;
    wait_until([&] {
      st = a.get(path).json();
      return st["partial"].is_object() && st["partial"]["received_bytes"] == cut;
    });
    ASSERT_TRUE(st["partial"].is_object()) << st.dump();
    ASSERT_EQ(st["partial"]["received_bytes"], cut);
    EXPECT_EQ(st["partial"]["total_bytes"], data.size());
    EXPECT_TRUE(st["complete"].is_null());
    // A wrong offset is refused with the offset to use.
    Reply wrong = upload(a, fid, "imu", data.substr(cut + 1), {{"Content-Range", "bytes " + std::to_string(cut + 1) + "-" +
                                                                std::to_string(data.size() - 1) + "/" + std::to_string(data.size())}});
    EXPECT_EQ(wrong.status, 409);
    EXPECT_EQ(wrong.code(), "offset_mismatch");
    Reply done = by_range
        ? upload(a, fid, "imu", data.substr(cut),
                 {{"Content-Range", "bytes " + std::to_string(cut) + "-" + std::to_string(data.size() - 1) + "/" +
                                        std::to_string(data.size())}})
        : a.send("PUT", path + "?offset=" + std::to_string(cut), data.substr(cut));
    ASSERT_EQ(done.status, 201) << done.body;
    EXPECT_EQ(done.json()["sha256"], expect);
    EXPECT_EQ(done.json()["size"], data.size());
    EXPECT_TRUE(a.get(path).json()["partial"].is_null());
  }
}

TEST_F(Http, StalledUploadTimesOutAndKeepsWhatArrived) {
  Client a(port, crew_a);
  std::int64_t fid = make_flight(a, make_campaign(a));
  const std::string data = pseudo_random(3 << 20, 3);
  const std::size_t sent = (1 << 20) + 1000;
  auto s = raw_request("PUT /v1/flights/" + std::to_string(fid) + "/gnss HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " +
                           crew_a + "\r\nContent-Length: " + std::to_string(data.size()) + "\r\n\r\n",
                       data.substr(0, sent));
  auto t0 = std::chrono::steady_clock::now();
  Client::read_reply(s);  // the server closes after its 2 s body time-out
  // (a server without the time-out would keep the connection open as long as the client does)
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 60s);
  json st;
  wait_until([&] {
    st = a.get("/v1/flights/" + std::to_string(fid) + "/gnss").json();
    return st["partial"].is_object() && st["partial"]["received_bytes"] == sent;
  });
  ASSERT_TRUE(st["partial"].is_object());
  EXPECT_EQ(st["partial"]["received_bytes"], sent);
  Reply done = a.send("PUT", "/v1/flights/" + std::to_string(fid) + "/gnss?offset=" + std::to_string(sent), data.substr(sent));
  EXPECT_EQ(done.status, 201);
  EXPECT_EQ(done.json()["sha256"], api::sha256_hex(data));
}

TEST_F(Http, RepeatedIdenticalUploadIsIdempotent) {
  Client a(port, crew_a);
  std::int64_t fid = make_flight(a, make_campaign(a));
  const std::string data = pseudo_random(2 * (1 << 20) + 5, 11);
  Reply first = upload(a, fid, "imu", data);
  ASSERT_EQ(first.status, 201);
  auto chunks = [&] {
    return scalar("SELECT count(*) FROM upload_chunks k JOIN uploads u ON u.id = k.upload_id WHERE u.flight_id = " +
                  std::to_string(fid));
  };
  EXPECT_EQ(chunks(), 3);
  Reply again = upload(a, fid, "imu", data);
  EXPECT_EQ(again.status, 200);
  EXPECT_TRUE(again.json()["unchanged"].get<bool>());
  EXPECT_EQ(again.json()["upload_id"], first.json()["upload_id"]);
  EXPECT_EQ(again.json()["sha256"], first.json()["sha256"]);
  EXPECT_EQ(chunks(), 3);
  EXPECT_EQ(scalar("SELECT count(*) FROM uploads WHERE flight_id = " + std::to_string(fid)), 1);
  // A different file replaces it.
  Reply other = upload(a, fid, "imu", data.substr(1));
  EXPECT_EQ(other.status, 201);
  EXPECT_NE(other.json()["sha256"], first.json()["sha256"]);
  // Only the new file is visible at once; the old one and its chunks are
  // deleted right after the response.
  EXPECT_EQ(a.get("/v1/flights/" + std::to_string(fid) + "/imu").json()["complete"]["sha256"], other.json()["sha256"]);
  EXPECT_EQ(scalar("SELECT count(*) FROM uploads WHERE state <> 'superseded' AND flight_id = " + std::to_string(fid)), 1);
  std::int64_t left = -1;
  wait_until([&] { return (left = scalar("SELECT count(*) FROM uploads WHERE flight_id = " + std::to_string(fid))) == 1; });
  EXPECT_EQ(left, 1);
  EXPECT_EQ(chunks(), 3);  // 2 MiB + 4 bytes
}

// A replaced upload whose purge never ran (the process died after the
// response) is deleted when the service next starts on the database.
TEST_F(Http, OrphanedSupersededUploadIsPurgedAtStartup) {
  Client a(port, crew_a);
  std::int64_t fid = make_flight(a, make_campaign(a));
  ASSERT_EQ(upload(a, fid, "gnss", pseudo_random((1 << 20) + 7, 12)).status, 201);
  ASSERT_EQ(upload(a, fid, "imu", pseudo_random(1000, 13)).status, 201);
  {
    auto c = pool->acquire();
    c->exec("UPDATE uploads SET state = 'superseded' WHERE kind = 'gnss' AND flight_id = " + std::to_string(fid));
  }
  { server::ServiceDatabase db(PgEnvironment::conninfo(), {}, true); }
  EXPECT_EQ(scalar("SELECT count(*) FROM uploads WHERE kind = 'gnss' AND flight_id = " + std::to_string(fid)), 0);
  EXPECT_EQ(scalar("SELECT count(*) FROM upload_chunks k JOIN uploads u ON u.id = k.upload_id WHERE u.kind = 'gnss' "
                   "AND u.flight_id = " + std::to_string(fid)),
            0);
  EXPECT_EQ(scalar("SELECT count(*) FROM uploads WHERE state = 'complete' AND kind = 'imu' AND flight_id = " +
                   std::to_string(fid)),
            1);  // the complete ones stay
}

TEST_F(Http, FileRefusedByTheReaderLeavesNothingBehind) {
  Client a(port, crew_a);
  std::int64_t fid = make_flight(a, make_campaign(a));
  const std::string path = "/v1/flights/" + std::to_string(fid) + "/imu";
  Reply bad = upload(a, fid, "imu", "BAD,header\n" + std::string(1500000, '1'));
  EXPECT_EQ(bad.status, 422);
  EXPECT_EQ(bad.code(), "invalid_file");
  EXPECT_NE(bad.json()["error"]["message"].get<std::string>().find("line 1"), std::string::npos);
  json st = a.get(path).json();
  EXPECT_TRUE(st["complete"].is_null());
  EXPECT_TRUE(st["partial"].is_null());
  EXPECT_EQ(scalar("SELECT count(*) FROM uploads WHERE flight_id = " + std::to_string(fid)), 0);
  // A refused file does not disturb the stored good one.
  ASSERT_EQ(upload(a, fid, "imu", "time_s\n1\n").status, 201);
  EXPECT_EQ(upload(a, fid, "imu", "BAD\n").status, 422);
  EXPECT_EQ(a.get(path).json()["complete"]["sha256"], api::sha256_hex("time_s\n1\n"));
}

// A check that fails for a reason other than the file (here the database
// connection the check needed) is not a refusal: 503, and nothing is kept.
TEST_F(Http, ValidatorFailureIsUnavailableNotInvalid) {
  Client a(port, crew_a);
  std::int64_t fid = make_flight(a, make_campaign(a));
  Reply r = upload(a, fid, "gnss", "DBDOWN\n" + std::string(300000, '2'));
  EXPECT_EQ(r.status, 503);
  EXPECT_EQ(r.code(), "unavailable");
  EXPECT_EQ(scalar("SELECT count(*) FROM uploads WHERE flight_id = " + std::to_string(fid)), 0);
}

STRAPGRAV_PG_TEST_MAIN()
