/**
 * @file fuzz_http_request.cpp
 * @brief libFuzzer target: an HTTP request as the service reads it
 *        (server/service/detail/http_session.cpp): Boost.Beast's request
 *        parser with the service's head limit (HttpOptions::header_limit,
 *        431 above) and no body limit while the head is read, what the
 *        session takes from the head (method, target, lower-cased fields,
 *        Content-Length, keep-alive, Expect), the answer from memory the
 *        I/O threads try first, then a JSON body read with the service's
 *        limit (ServiceOptions::json_body_limit, 413 above) and parsed as
 *        the handlers parse it (detail::parse_body).
 *
 * The first byte sets the size of the pieces the bytes arrive in (1 to 256
 * bytes, as a slow client sends them); the rest is the request. A parse
 * error is the expected outcome of a bad request (the session answers 400
 * or 431 and closes); an exception, a crash or a sanitizer report is a
 * finding.
 */
#include <boost/asio/buffer.hpp>
#include <boost/beast/http.hpp>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "api/detail/route_helpers.hpp"
#include "api/service.hpp"
#include "db/pool.hpp"
#include "fuzz_support.hpp"
#include "server/service/http_server.hpp"

namespace http = boost::beast::http;
using namespace strapgrav;
using namespace strapgrav::fuzz;

namespace {

/**
 * Feeds `bytes` from `at` to `parser` in pieces of `piece` bytes, as a
 * socket read loop does (the unparsed rest stays in the buffer and the next
 * piece is appended), until `done` or an error; at the end of the bytes,
 * the end of the stream.
 */
template <class Parser, class Done>
boost::beast::error_code feed(Parser& parser, const std::string& bytes, std::size_t& at, std::size_t piece, Done done) {
  std::size_t end = std::min(bytes.size(), at + piece);  // bytes received so far
  for (;;) {
    if (done()) return {};
    boost::beast::error_code ec;
    const std::size_t used = parser.put(boost::asio::buffer(bytes.data() + at, end - at), ec);
    at += used;
    if (ec && ec != http::error::need_more) return ec;
    if (done()) return {};
    if (used > 0 && !ec) continue;  // parsed a part: the rest of what was received next
    if (end == bytes.size()) {
      // As Beast's read loop: the end before any byte is end_of_stream, else the parser is told.
      if (!parser.got_some()) return http::error::end_of_stream;
      parser.put_eof(ec);
      return ec ? ec : boost::beast::error_code(http::error::partial_message);
    }
    end = std::min(bytes.size(), end + piece);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static db::Pool pool("", 1);
  static const api::Service service(pool);
  if (size == 0) return 0;
  const std::size_t piece = std::size_t{data[0]} + 1;
  const std::string bytes = fuzz_bytes(data + 1, size - 1);
  std::size_t at = 0;
  try {
    std::optional<http::request_parser<http::empty_body>> head;
    head.emplace();
    head->header_limit(server::HttpOptions{}.header_limit);
    head->body_limit(boost::none);
    if (feed(*head, bytes, at, piece, [&] { return head->is_header_done(); })) return 0;
    const auto& msg = head->get();
    api::Request req;
    req.method = std::string(msg.method_string());
    req.target = std::string(msg.target());
    for (const auto& f : msg) {
      std::string name(f.name_string());
      for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      req.headers[name] = std::string(f.value());
    }
    if (auto cl = head->content_length()) req.content_length = *cl;
    (void)msg.keep_alive();
    (void)msg[http::field::expect];
    {
      api::Request copy = req;
      (void)service.answer_from_memory(copy);
    }
    const bool has_body = (req.content_length && *req.content_length > 0) || head->chunked();
    const std::size_t limit = service.options().json_body_limit;
    if (!has_body || (req.content_length && *req.content_length > limit)) return 0;  // 413 before the body
    http::request_parser<http::string_body> json(std::move(*head));
    json.body_limit(limit);
    if (feed(json, bytes, at, piece, [&] { return json.is_done(); })) return 0;
    req.body = std::move(json.get().body());
    fuzz_require(req.body.size() <= limit, "a body beyond the JSON limit was read");
    try {
      (void)api::detail::parse_body(req);
    } catch (const api::ApiError& e) {
      fuzz_require(e.status() == 400, "parse_body: status " + std::to_string(e.status()));
    }
  } catch (const std::exception& e) {
    fuzz_require(false, std::string("request reading threw ") + typeid(e).name() + ": " + e.what());
  }
  return 0;
}
