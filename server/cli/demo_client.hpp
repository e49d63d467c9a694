/**
 * @file demo_client.hpp
 * @brief The HTTP client of `strapgrav demo` (server/cli/cmd_demo.cpp): the
 *        demo talks to its own server through the API as a crew would.
 */
#pragma once

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include <filesystem>
#include <iomanip>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace strapgrav::cli::demo {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
namespace fs = std::filesystem;
using nlohmann::json;

/// A reply as the demo looks at it.
struct Reply {
  int status = 0;    ///< HTTP status
  std::string body;  ///< body
  /// Body as JSON (null when not JSON).
  [[nodiscard]] json parsed() const { return json::parse(body, nullptr, false); }
};

/**
 * @brief A small synchronous keep-alive HTTP/1.1 client (Boost.Beast) to the
 *        demo's own server: JSON requests, and file uploads streamed from
 *        disk with file_body (never whole in memory).
 */
class DemoClient {
 public:
  /// @param port loopback port; @param token bearer token
  DemoClient(unsigned short port, std::string token) : port_(port), token_(std::move(token)) {}

  /// A JSON (or body-less) request; throws on a transport error.
  Reply request(http::verb method, const std::string& target, const json* body = nullptr) {
    http::request<http::string_body> req{method, target, 11};
    prepare(req);
    if (body != nullptr) {
      req.set(http::field::content_type, "application/json");
      req.body() = body->dump();
    }
    req.prepare_payload();
    return exchange(req);
  }
  /// GET.
  Reply get(const std::string& target) { return request(http::verb::get, target); }
  /// POST of a JSON body.
  Reply post(const std::string& target, const json& body) { return request(http::verb::post, target, &body); }

  /// PUT of a file, streamed from disk.
  Reply put_file(const std::string& target, const fs::path& file) {
    http::request<http::file_body> req{http::verb::put, target, 11};
    prepare(req);
    req.set(http::field::content_type, "text/csv");
    beast::error_code ec;
    req.body().open(file.c_str(), beast::file_mode::scan, ec);
    if (ec) throw std::runtime_error(file.string() + ": cannot open: " + ec.message());
    req.prepare_payload();
    return exchange(req);
  }

 private:
  unsigned short port_;
  std::string token_;
  net::io_context io_;
  std::optional<beast::tcp_stream> stream_;
  beast::flat_buffer buffer_;

  template <class Req>
  void prepare(Req& req) const {
    req.set(http::field::host, "127.0.0.1");
    req.set(http::field::authorization, "Bearer " + token_);
  }

  template <class Req>
  Reply exchange(Req& req) {
    for (int attempt = 0;; ++attempt) {
      try {
        if (!stream_) {
          stream_.emplace(io_);
          stream_->connect(net::ip::tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
          buffer_.clear();
        }
        http::write(*stream_, req);
        http::response_parser<http::string_body> p;
        p.body_limit(boost::none);
        http::read(*stream_, buffer_, p);
        Reply r{static_cast<int>(p.get().result_int()), std::move(p.get().body())};
        if (!p.get().keep_alive()) stream_.reset();
        return r;
      } catch (const std::exception&) {
        stream_.reset();  // the server closed an idle keep-alive connection: retry once
        if (attempt > 0) throw;
      }
    }
  }
};

/// Throws unless the reply has the expected status.
inline const Reply& expect(const Reply& r, int status, const std::string& what) {
  if (r.status != status)
    throw std::runtime_error(what + ": HTTP " + std::to_string(r.status) + ": " + r.body.substr(0, 400));
  return r;
}

/// A JSON number with `decimals` decimals in `width` columns, "-" when it is not a number (null).
inline std::string fmt(const nlohmann::json& v, int decimals, int width) {
  std::ostringstream s;
  s << std::setw(width);
  if (v.is_number())
    s << std::fixed << std::setprecision(decimals) << v.get<double>();
  else
    s << "-";
  return s.str();
}

}  // namespace strapgrav::cli::demo
