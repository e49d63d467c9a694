/**
 * @file http_server.hpp
 * @brief The asynchronous HTTP/1.1 server (Boost.Beast) in front of api::Service.
 *
 * Per connection (Session): the request head is read first with an
 * `empty_body` parser; route, token and Content-Length are checked before any
 * body byte is read (413 without reading an oversize body, `Expect:
 * 100-continue` answered only once the request is accepted); JSON bodies are
 * then read whole within the JSON limit, uploads are streamed through a fixed
 * buffer into an api::UploadSink. Database work runs on a separate handler
 * thread pool, never on the I/O threads. Time-outs: head, keep-alive idle,
 * each body read, a minimum body rate, and writes. Connections above the cap
 * get 503. stop() closes the acceptor, closes idle keep-alive connections,
 * lets requests in flight finish (up to the drain time-out), then stops.
 */
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "api/service.hpp"

namespace strapgrav::server {

/// Listener, limits and time-outs of the HTTP server.
struct HttpOptions {
  std::string address = "127.0.0.1";               ///< listen address
  unsigned short port = 8080;                       ///< listen port (0: any free port)
  std::size_t max_connections = 256;                ///< open connections (503 above)
  std::uint32_t header_limit = 16 * 1024;           ///< request head bytes (431 above)
  std::chrono::milliseconds header_timeout{30000};  ///< a request head must arrive within this
  std::chrono::milliseconds idle_timeout{60000};    ///< keep-alive connection idle time
  std::chrono::milliseconds body_timeout{30000};    ///< each body read (per chunk)
  std::uint64_t min_body_rate = 4096;               ///< bytes/s an upload must average after 30 s
  std::chrono::milliseconds write_timeout{60000};   ///< writing a response
  std::chrono::milliseconds drain_timeout{30000};   ///< graceful stop: wait for requests in flight
  int io_threads = 2;                               ///< threads running the I/O context
  int handler_threads = 4;                          ///< threads running handlers (database work)
  std::size_t read_chunk = 1024 * 1024;             ///< upload read buffer (allocated by uploading connections only)
};

/// The HTTP server.
class HttpServer {
 public:
  /// @param service the API (must outlive the server); @param options limits
  HttpServer(api::Service& service, HttpOptions options);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  /// Binds, listens and starts the threads; throws std::runtime_error when it cannot bind.
  void start();
  /// The bound port (after start()).
  [[nodiscard]] unsigned short port() const noexcept;
  /// Graceful stop (see the file comment); blocks until done; idempotent.
  void stop();
  /// Blocks until SIGTERM or SIGINT arrives (or stop() is called from elsewhere).
  void wait_for_signal();
  /// Open connections now.
  [[nodiscard]] std::size_t connections() const noexcept;

  struct State;  ///< shared by listener and sessions (detail/http_state.hpp)

 private:
  std::shared_ptr<State> state_;
  std::vector<std::thread> threads_;
  bool stopped_ = false;
};

}  // namespace strapgrav::server
