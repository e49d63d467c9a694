#include "server/service/http_server.hpp"

#include <boost/asio/post.hpp>

#include <algorithm>
#include <stdexcept>

#include "server/service/detail/http_listener.hpp"
#include "server/service/detail/http_state.hpp"
#include "server/service/service_log.hpp"

namespace strapgrav::server {

namespace beast = detail::beast;
namespace net = detail::net;
using detail::tcp;

HttpServer::HttpServer(api::Service& service, HttpOptions options)
    : state_(std::make_shared<State>(service, std::move(options))) {}

HttpServer::~HttpServer() {
  try {
    stop();
  } catch (...) {
  }
}

void HttpServer::start() {
  auto& st = *state_;
  beast::error_code ec;
  auto addr = net::ip::make_address(st.opt.address, ec);
  if (ec) throw std::runtime_error("listen: bad address '" + st.opt.address + "': " + ec.message());
  tcp::endpoint ep(addr, st.opt.port);
  st.acceptor.open(ep.protocol(), ec);
  if (!ec) st.acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) st.acceptor.bind(ep, ec);
  if (!ec) st.acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec)
    throw std::runtime_error("listen: cannot listen on " + st.opt.address + ":" +
                             std::to_string(st.opt.port) + ": " + ec.message());
  std::make_shared<detail::Listener>(state_)->accept();
  st.signals.async_wait([s = state_](beast::error_code e, int sig) {
    if (e) return;
    log_line("info", std::string("received ") + (sig == SIGTERM ? "SIGTERM" : "SIGINT") +
                         ": shutting down");
    std::lock_guard lk(s->m);
    s->signalled = true;
    s->cv.notify_all();
  });
  for (int i = 0; i < std::max(1, st.opt.io_threads); ++i)
    threads_.emplace_back([s = state_] { s->io.run(); });
}

unsigned short HttpServer::port() const noexcept {
  beast::error_code ec;
  auto ep = state_->acceptor.local_endpoint(ec);
  return ec ? 0 : ep.port();
}

std::size_t HttpServer::connections() const noexcept { return state_->open.load(); }

void HttpServer::wait_for_signal() {
  std::unique_lock lk(state_->m);
  state_->cv.wait(lk, [&] { return state_->signalled || state_->stopping.load(); });
}

void HttpServer::stop() {
  if (stopped_) return;
  stopped_ = true;
  auto st = state_;
  st->stopping = true;
  {
    std::lock_guard lk(st->m);
    st->cv.notify_all();
  }
  // 1. stop accepting
  net::post(st->acceptor.get_executor(), [st] {
    beast::error_code ec;
    st->acceptor.close(ec);
  });
  // 2. close idle keep-alive connections (busy ones close after their response)
  std::vector<std::function<void()>> closers;
  {
    std::lock_guard lk(st->m);
    for (auto& [_, close] : st->closers) closers.push_back(close);
  }
  for (auto& close : closers) close();
  // 3. drain
  {
    std::unique_lock lk(st->m);
    st->cv.wait_for(lk, st->opt.drain_timeout, [&] { return st->open.load() == 0; });
  }
  // 4. stop
  st->signals.cancel();
  st->io.stop();
  for (auto& t : threads_)
    if (t.joinable()) t.join();
  threads_.clear();
  st->handlers.join();
}

}  // namespace strapgrav::server
