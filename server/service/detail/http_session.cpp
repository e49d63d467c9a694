// A Session's request head, routing and authorization, JSON bodies,
// responses and closing (uploads: http_upload.cpp; streamed responses:
// http_streamed_response.cpp).
#include "server/service/detail/http_session.hpp"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>

#include <cctype>
#include <string_view>

#include "server/service/service_log.hpp"

namespace strapgrav::server::detail {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& ch : out) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return out;
}

}  // namespace

Session::~Session() {
  if (sink_) sink_->abort();
  {
    std::lock_guard lk(st_->m);
    st_->closers.erase(this);
  }
  --st_->open;
  st_->cv.notify_all();
}

void Session::run() {
  std::weak_ptr<Session> weak = shared_from_this();
  {
    std::lock_guard lk(st_->m);
    st_->closers[this] = [weak] {
      if (auto s = weak.lock())
        net::post(s->stream_.get_executor(), [s] { s->close_if_idle(); });
    };
  }
  net::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->read_head(); });
}

void Session::read_head() {
  if (st_->stopping && !first_) return close();
  idle_ = true;
  head_.emplace();
  head_->header_limit(st_->opt.header_limit);
  head_->body_limit(boost::none);
  stream_.expires_after(first_ ? st_->opt.header_timeout : st_->opt.idle_timeout);
  http::async_read_header(stream_, buffer_, *head_,
                          beast::bind_front_handler(&Session::on_head, shared_from_this()));
}

void Session::close_if_idle() {
  if (idle_ && buffer_.size() == 0) {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
    stream_.close();
  }
}

void Session::on_head(beast::error_code ec, std::size_t) {
  idle_ = false;
  first_ = false;
  if (ec == http::error::end_of_stream || ec == net::error::operation_aborted ||
      ec == beast::error::timeout || ec == net::error::connection_reset || ec == net::error::eof)
    return close();
  if (ec == http::error::header_limit)
    return fail_early(api::ApiError(431, "header_too_large", "request head exceeds " +
                                    std::to_string(st_->opt.header_limit) + " bytes"));
  if (ec) return fail_early(api::ApiError(400, "bad_request", "malformed request: " + ec.message()));

  const auto& msg = head_->get();
  req_ = api::Request{};
  route_ = nullptr;
  req_.method = std::string(msg.method_string());
  req_.target = std::string(msg.target());
  for (const auto& f : msg) req_.headers[lower(f.name_string())] = std::string(f.value());
  if (auto cl = head_->content_length()) req_.content_length = *cl;
  keep_alive_ = msg.keep_alive();
  expect_continue_ = lower(msg[http::field::expect]) == "100-continue";
  if (st_->stopping) keep_alive_ = false;

  stream_.expires_never();
  // A poll the service can answer from memory is answered here, without
  // the two thread hand-offs (they dominate the latency on a busy machine).
  if (!head_->chunked() && !(req_.content_length && *req_.content_length > 0))
    if (auto fast = st_->service.answer_from_memory(req_)) return write(std::move(*fast));
  // Routing and authorization touch the database: run them off the I/O threads.
  net::post(st_->handlers, [self = shared_from_this()] { self->prepare(); });
}

void Session::prepare() {
  try {
    api::parse_target(req_.target, req_.path, req_.query);
    route_ = &st_->service.route(req_);
    st_->service.authorize(*route_, req_);
    const bool has_body = (req_.content_length && *req_.content_length > 0) || head_->chunked();
    if (route_->body == api::BodyKind::Stream) {
      sink_ = st_->service.open_upload(*route_, req_);
      return on_io([](Session& s) { s.start_stream(); });
    }
    const std::uint64_t limit = st_->service.options().json_body_limit;
    if (req_.content_length && *req_.content_length > limit)
      throw api::ApiError(413, "payload_too_large",
                          "body of " + std::to_string(*req_.content_length) +
                              " bytes exceeds the limit of " + std::to_string(limit) + " bytes");
    if (!has_body) return run_handler();
    on_io([](Session& s) { s.read_json(); });
  } catch (...) {
    api::Response r = api::Service::error_from_current_exception();
    // The body (if any) was not read: the connection cannot be reused.
    const bool has_body = (req_.content_length && *req_.content_length > 0) || head_->chunked();
    if (has_body) r.close = true;
    respond(std::move(r));
  }
}

void Session::send_continue(void (Session::*next)()) {
  if (!expect_continue_) return (this->*next)();
  expect_continue_ = false;
  continue_ = std::make_shared<http::response<http::empty_body>>(http::status::continue_, 11);
  stream_.expires_after(st_->opt.write_timeout);
  http::async_write(stream_, *continue_,
                    [self = shared_from_this(), next](beast::error_code ec, std::size_t) {
                      if (ec) return self->close();
                      ((*self).*next)();
                    });
}

void Session::read_json_body() {
  json_.emplace(std::move(*head_));
  json_->body_limit(st_->service.options().json_body_limit);
  stream_.expires_after(st_->opt.body_timeout);
  http::async_read(stream_, buffer_, *json_,
                   [self = shared_from_this()](beast::error_code ec, std::size_t) {
                     self->on_json(ec);
                   });
}

void Session::on_json(beast::error_code ec) {
  if (ec == http::error::body_limit)
    return fail_early(api::ApiError(413, "payload_too_large", "body exceeds the limit of " +
                                    std::to_string(st_->service.options().json_body_limit) +
                                    " bytes"));
  if (ec) return close();
  req_.body = std::move(json_->get().body());
  json_.reset();
  stream_.expires_never();
  net::post(st_->handlers, [self = shared_from_this()] { self->run_handler(); });
}

void Session::run_handler() {
  respond(st_->service.handle(*route_, req_));
}

void Session::fail_early(const api::ApiError& e) {
  api::Response r = api::error_response(e);
  r.close = true;
  write(std::move(r));
}

void Session::respond(api::Response r) {
  net::post(stream_.get_executor(),
            [self = shared_from_this(), r = std::move(r)]() mutable { self->write(std::move(r)); });
}

void Session::write(api::Response r) {
  // Every 5xx is logged with its request (issue 13: a 500 nobody sees is a
  // defect nobody fixes); 503 is the database being away, a warning. An
  // answer with a log note (a database error told in our own words: the
  // statement and SQLSTATE behind it) is logged too, a 409 as info.
  if (r.status >= 500 || !r.log_note.empty())
    log_line(r.status >= 500 ? (r.status == 503 ? "warn" : "error") : "info",
             std::to_string(r.status) + " " + req_.method + " " + req_.target + ": " + r.body +
                 (r.log_note.empty() ? "" : " [" + r.log_note + "]"));
  if (r.stream && req_.method != "HEAD") return write_streamed(std::move(r));
  auto res = std::make_shared<http::response<http::string_body>>(
      static_cast<http::status>(r.status), 11);
  res->set(http::field::server, "strapgrav");
  res->set(http::field::content_type, r.content_type);
  for (auto& [k, v] : r.headers) res->set(k, v);
  const bool close_after = r.close || !keep_alive_ || st_->stopping;
  res->keep_alive(!close_after);
  res->body() = std::move(r.body);
  res->prepare_payload();
  if (req_.method == "HEAD") res->body().clear();
  res_ = res;
  stream_.expires_after(st_->opt.write_timeout);
  http::async_write(stream_, *res_,
                    [self = shared_from_this(), close_after](beast::error_code ec, std::size_t) {
                      self->res_.reset();
                      if (ec) return self->close();
                      if (close_after) return self->linger_close();
                      self->read_head();
                    });
}

void Session::linger_close() {
  beast::error_code ec;
  stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  linger_bytes_ = 0;
  drain();
}

void Session::drain() {
  if (chunk_.size() < 65536) chunk_.resize(65536);
  stream_.expires_after(std::chrono::seconds(1));
  stream_.async_read_some(net::buffer(chunk_),
                          [self = shared_from_this()](beast::error_code ec, std::size_t n) {
                            self->linger_bytes_ += n;
                            if (ec || self->linger_bytes_ > (4u << 20)) return self->close();
                            self->drain();
                          });
}

void Session::close() {
  beast::error_code ec;
  stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  stream_.close();
}

}  // namespace strapgrav::server::detail
