/**
 * @file http_state.hpp
 * @brief The state the HTTP server shares with its listener and sessions:
 *        the I/O context, the handler thread pool, the acceptor, the signal
 *        set, the connection count and the registry of sessions (to close
 *        the idle ones on stop).
 */
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include <atomic>
#include <condition_variable>
#include <csignal>
#include <functional>
#include <mutex>
#include <unordered_map>

#include "server/service/http_server.hpp"

namespace strapgrav::server {

namespace detail {
namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;
}  // namespace detail

/// State shared by the listener and all sessions.
struct HttpServer::State {
  /// @param s the API; @param o limits and time-outs
  State(api::Service& s, HttpOptions o)
      : service(s), opt(std::move(o)), handlers(static_cast<std::size_t>(opt.handler_threads)),
        acceptor(detail::net::make_strand(io)), signals(io, SIGTERM, SIGINT) {}

  api::Service& service;                ///< the API
  HttpOptions opt;                      ///< limits and time-outs
  detail::net::io_context io;           ///< runs the listener and the sessions (I/O threads)
  detail::net::thread_pool handlers;    ///< runs the handlers (database work)
  detail::tcp::acceptor acceptor;       ///< the listening socket
  detail::net::signal_set signals;      ///< SIGTERM, SIGINT
  std::atomic<bool> stopping{false};    ///< stop() was called
  std::atomic<std::size_t> open{0};     ///< open connections

  // Session registry, to close idle connections on stop.
  std::mutex m;                                              ///< guards closers and signalled
  std::condition_variable cv;                                ///< signalled, stopping, or a session ended
  std::unordered_map<void*, std::function<void()>> closers;  ///< session -> "close if idle"
  bool signalled = false;                                    ///< SIGTERM or SIGINT arrived
};

}  // namespace strapgrav::server
