/**
 * @file http_listener.hpp
 * @brief Accepts connections and starts a Session for each; above the
 *        connection cap it answers a short 503 without blocking and closes.
 */
#pragma once

#include <memory>

#include "server/service/detail/http_state.hpp"

namespace strapgrav::server::detail {

/// Accepts connections and starts sessions (caps their number).
class Listener : public std::enable_shared_from_this<Listener> {
 public:
  /// @param st the server's shared state (its acceptor is open and listening)
  explicit Listener(std::shared_ptr<HttpServer::State> st) : st_(std::move(st)) {}

  /// Accepts the next connection (and, from its handler, the ones after it).
  void accept();

 private:
  std::shared_ptr<HttpServer::State> st_;

  void on_accept(beast::error_code ec, tcp::socket socket);
};

}  // namespace strapgrav::server::detail
