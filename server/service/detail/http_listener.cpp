#include "server/service/detail/http_listener.hpp"

#include <string>

#include "server/service/detail/http_session.hpp"

namespace strapgrav::server::detail {

void Listener::accept() {
  st_->acceptor.async_accept(net::make_strand(st_->io),
                             beast::bind_front_handler(&Listener::on_accept, shared_from_this()));
}

void Listener::on_accept(beast::error_code ec, tcp::socket socket) {
  if (ec == net::error::operation_aborted || !st_->acceptor.is_open()) return;
  if (!ec) {
    if (st_->open.load() >= st_->opt.max_connections) {
      // Over the cap: a short 503 written without blocking, then close.
      static const std::string body =
          R"({"error":{"code":"unavailable","message":"too many connections"}})";
      static const std::string busy =
          "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\n"
          "Connection: close\r\nRetry-After: 1\r\nContent-Length: " +
          std::to_string(body.size()) + "\r\n\r\n" + body;
      beast::error_code wec;
      socket.non_blocking(true, wec);
      socket.write_some(net::buffer(busy), wec);
      socket.shutdown(tcp::socket::shutdown_both, wec);
      socket.close(wec);
    } else {
      ++st_->open;
      std::make_shared<Session>(std::move(socket), st_)->run();
    }
  }
  accept();
}

}  // namespace strapgrav::server::detail
