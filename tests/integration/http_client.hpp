/**
 * @file http_client.hpp
 * @brief A small synchronous HTTP/1.1 client (Boost.Beast) for the
 *        integration tests: keep-alive requests, and raw access to the
 *        socket for tests that cut uploads off or send oversize heads.
 */
#pragma once

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace strapgrav::testing {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;

/// A response as the tests look at it.
struct Reply {
  int status = 0;                             ///< HTTP status (0: connection failed)
  std::string body;                           ///< body
  std::map<std::string, std::string> headers; ///< lower-case names
  /// Body parsed as JSON (null when it is not JSON).
  [[nodiscard]] nlohmann::json json() const {
    return nlohmann::json::parse(body, nullptr, false);
  }
  /// error.code of an error body.
  [[nodiscard]] std::string code() const {
    auto j = json();
    return j.is_object() && j.contains("error") ? j["error"].value("code", "") : "";
  }
  /// error.field of an error body.
  [[nodiscard]] std::string field() const {
    auto j = json();
    return j.is_object() && j.contains("error") ? j["error"].value("field", "") : "";
  }
};

/// Keep-alive client to 127.0.0.1:port.
class Client {
 public:
  /// Connects lazily.
  explicit Client(unsigned short port, std::string token = {}) : port_(port), token_(std::move(token)) {}

  /// Sends one request (reconnects when the server closed the connection).
  Reply send(const std::string& method, const std::string& target, const std::string& body = {},
             const std::map<std::string, std::string>& headers = {},
             std::optional<std::string> token = std::nullopt) {
    for (int attempt = 0; attempt < 2; ++attempt) {
      try {
        connect();
        http::request<http::string_body> req{http::string_to_verb(method), target, 11};
        req.set(http::field::host, "127.0.0.1");
        const std::string tok = token ? *token : token_;
        if (!tok.empty()) req.set(http::field::authorization, "Bearer " + tok);
        for (const auto& [k, v] : headers) req.set(k, v);
        req.body() = body;
        req.prepare_payload();
        beast::flat_buffer buf;
        try {
          http::write(*stream_, req);
        } catch (const std::exception&) {
          // A server may answer early and close before the body is all sent
          // (a 409 for a colliding upload): read that answer, as RFC 9112
          // §9.5 asks of a client, before counting the connection broken.
          if (auto early = early_reply(buf)) return *early;
          throw;
        }
        http::response_parser<http::string_body> p;
        p.body_limit(boost::none);
        if (method == "HEAD") p.skip(true);
        http::read(*stream_, buf, p);
        Reply r = to_reply(p);
        if (!p.get().keep_alive()) stream_.reset();
        return r;
      } catch (const std::exception&) {
        stream_.reset();
        ++broken_;
        if (attempt == 1) throw;
      }
    }
    return {};
  }

  /// Attempts that failed on the connection (each retried once on a new one):
  /// a load test counts them as errors, which the retry would hide.
  [[nodiscard]] std::size_t broken_connections() const noexcept { return broken_; }

  /// GET with the client's token.
  Reply get(const std::string& target) { return send("GET", target); }
  /// POST of a JSON body with the client's token.
  Reply post(const std::string& target, const nlohmann::json& body) {
    return send("POST", target, body.dump(), {{"Content-Type", "application/json"}});
  }

  /// A new raw connection (for hand-made requests).
  static beast::tcp_stream raw(unsigned short port) {
    net::io_context& io = shared_io();
    beast::tcp_stream s(io);
    s.connect(net::ip::tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
    return s;
  }

  /// Reads one response from a raw connection (status 0 when it closed first).
  static Reply read_reply(beast::tcp_stream& s) {
    Reply r;
    try {
      beast::flat_buffer buf;
      http::response_parser<http::string_body> p;
      p.body_limit(boost::none);
      http::read(s, buf, p);
      r = to_reply(p);
    } catch (const std::exception&) {
    }
    return r;
  }

  static net::io_context& shared_io() {
    static net::io_context io;
    return io;
  }

 private:
  unsigned short port_;
  std::string token_;
  std::optional<beast::tcp_stream> stream_;
  std::size_t broken_ = 0;  ///< failed attempts (see broken_connections())

  /// A parsed response as the tests look at it (header names in lower case).
  static Reply to_reply(http::response_parser<http::string_body>& p) {
    Reply r;
    r.status = static_cast<int>(p.get().result_int());
    r.body = p.get().body();
    for (const auto& f : p.get()) {
      std::string k(f.name_string());
      for (char& ch : k) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      r.headers[k] = std::string(f.value());
    }
    return r;
  }

  /// The answer already on the connection after a failed write, if one is there whole.
  std::optional<Reply> early_reply(beast::flat_buffer& buf) {
    try {
      http::response_parser<http::string_body> p;
      p.body_limit(boost::none);
      http::read(*stream_, buf, p);
      stream_.reset();  // the server closes it
      return to_reply(p);
    } catch (const std::exception&) {
      return std::nullopt;
    }
  }

  void connect() {
    if (stream_) return;
    stream_.emplace(shared_io());
    stream_->connect(net::ip::tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
  }
};

}  // namespace strapgrav::testing
