/**
 * @file http_session.hpp
 * @brief One HTTP connection of the server (see http_server.hpp for the
 *        protocol): the request head, routing and authorization before any
 *        body byte, JSON bodies, responses and the graceful close
 *        (http_session.cpp); upload bodies streamed into an api::UploadSink
 *        (http_upload.cpp); responses streamed from an api::BodySource
 *        (http_streamed_response.cpp).
 */
#pragma once

#include <boost/asio/post.hpp>

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "api/service.hpp"
#include "server/service/detail/http_state.hpp"

namespace strapgrav::server::detail {

using State = HttpServer::State;

/**
 * @brief One connection: reads requests one after another (keep-alive),
 *        owns its parsers, buffer and upload sink. Lives as long as an
 *        asynchronous operation or a posted handler holds a shared_ptr to it.
 */
class Session : public std::enable_shared_from_this<Session> {
 public:
  /// @param socket the accepted connection; @param state the server's shared state
  Session(tcp::socket&& socket, std::shared_ptr<State> state)
      : stream_(std::move(socket)), st_(std::move(state)) {}

  /// Aborts an unfinished upload, leaves the registry, counts the connection closed.
  ~Session();

  /// Registers the session and starts reading on its strand.
  void run();

 private:
  beast::tcp_stream stream_;
  std::shared_ptr<State> st_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::empty_body>> head_;
  std::optional<http::request_parser<http::string_body>> json_;
  std::vector<char> chunk_;
  api::Request req_;
  const api::Route* route_ = nullptr;
  std::unique_ptr<api::UploadSink> sink_;
  std::shared_ptr<http::response<http::string_body>> res_;
  std::shared_ptr<http::response<http::empty_body>> continue_;
  std::shared_ptr<api::BodySource> source_;                              // streamed body in progress
  std::shared_ptr<http::response<http::empty_body>> stream_res_;         // its head
  std::shared_ptr<http::response_serializer<http::empty_body>> stream_sr_;
  std::string piece_;                                                    // the piece being written
  bool stream_close_after_ = false;
  bool idle_ = false;
  bool first_ = true;
  bool keep_alive_ = true;
  bool expect_continue_ = false;
  std::uint64_t body_bytes_ = 0;   // upload bytes handed to the sink
  std::uint64_t body_left_ = 0;    // upload bytes still to read
  std::size_t filled_ = 0;         // bytes in chunk_ not yet handed on
  std::uint64_t linger_bytes_ = 0;
  std::chrono::steady_clock::time_point body_start_;

  // ------------------------------------------------------------ head (http_session.cpp)

  void read_head();
  void close_if_idle();
  void on_head(beast::error_code ec, std::size_t);
  /// Handler pool: route, authorize, check limits, open the sink.
  void prepare();

  /// Runs `f` on the session's strand.
  template <class F>
  void on_io(F f) {
    net::post(stream_.get_executor(), [self = shared_from_this(), f] { f(*self); });
  }

  // ------------------------------------------------------------ JSON bodies (http_session.cpp)

  void send_continue(void (Session::*next)());
  void read_json() { send_continue(&Session::read_json_body); }
  void read_json_body();
  void on_json(beast::error_code ec);
  /// Handler pool: run the route.
  void run_handler();

  // ------------------------------------------------------------ uploads (http_upload.cpp)

  void start_stream() { send_continue(&Session::start_stream_body); }
  void start_stream_body();
  /// Fills the upload buffer, first from the bytes read with the head, then
  /// straight from the socket (no parser, no second copy), read by read,
  /// each within the body time-out; hands it on when full or the body is in.
  void read_chunk();
  void fill_chunk();
  /// True (and logged) when the upload averages below the minimum rate after 30 s.
  bool too_slow() const;
  /// The bytes in the buffer, counted as received.
  std::size_t take_filled();
  void on_chunk(beast::error_code ec);
  void close_with_abort(std::size_t got);
  void finish_stream();

  // ------------------------------------------------------------ responses (http_session.cpp)

  /// Errors detected on the strand before the request was handed on.
  void fail_early(const api::ApiError& e);
  /// From any thread: write the response on the strand.
  void respond(api::Response r);
  void write(api::Response r);

  // ------------------------------------------------------------ streamed bodies (http_streamed_response.cpp)

  /**
   * A streamed response (api::BodySource): the head with chunked transfer
   * encoding, then one chunk per piece. Pieces are produced on the handler
   * pool (they may read the database) while the strand only writes, so at
   * most one piece is in memory. A failing source ends the connection
   * without the last chunk: the client sees a truncated body.
   */
  void write_streamed(api::Response r);
  /// Handler pool: produce the next piece, then write it on the strand.
  void pull_piece();
  void write_piece(bool more, bool failed);
  /// The streamed response ended (`ok`: completely sent).
  void end_stream(bool ok);

  // ------------------------------------------------------------ closing (http_session.cpp)

  /**
   * Half-closes, then reads and discards what the client still sends (at
   * most a few MiB, for at most a second) so that it sees the response
   * instead of a connection reset; then closes.
   */
  void linger_close();
  void drain();
  void close();
};

}  // namespace strapgrav::server::detail
