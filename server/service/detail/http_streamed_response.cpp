// Streamed responses of a Session: the head with chunked transfer encoding,
// then one chunk per piece of the api::BodySource.
#include <boost/asio/post.hpp>
#include <boost/asio/write.hpp>

#include "server/service/detail/http_session.hpp"
#include "server/service/service_log.hpp"

namespace strapgrav::server::detail {

void Session::write_streamed(api::Response r) {
  auto res = std::make_shared<http::response<http::empty_body>>(static_cast<http::status>(r.status), 11);
  res->set(http::field::server, "strapgrav");
  res->set(http::field::content_type, r.content_type);
  for (auto& [k, v] : r.headers) res->set(k, v);
  stream_close_after_ = r.close || !keep_alive_ || st_->stopping;
  res->keep_alive(!stream_close_after_);
  res->chunked(true);
  stream_res_ = res;
  stream_sr_ = std::make_shared<http::response_serializer<http::empty_body>>(*stream_res_);
  source_ = std::move(r.stream);
  stream_.expires_after(st_->opt.write_timeout);
  http::async_write_header(stream_, *stream_sr_,
                           [self = shared_from_this()](beast::error_code ec, std::size_t) {
                             if (ec) return self->end_stream(false);
                             self->pull_piece();
                           });
}

void Session::pull_piece() {
  stream_.expires_never();
  net::post(st_->handlers, [self = shared_from_this()] {
    bool more = false;
    bool failed = false;
    self->piece_.clear();
    try {
      more = self->source_->next(self->piece_);
    } catch (const std::exception& e) {
      log_line("error", "streaming " + self->req_.target + ": " + e.what());
      failed = true;
    }
    self->on_io([more, failed](Session& s) { s.write_piece(more, failed); });
  });
}

void Session::write_piece(bool more, bool failed) {
  if (failed) return end_stream(false);
  if (piece_.empty()) {
    if (more) return pull_piece();
    stream_.expires_after(st_->opt.write_timeout);
    return net::async_write(stream_, http::make_chunk_last(),
                            [self = shared_from_this()](beast::error_code ec, std::size_t) {
                              self->end_stream(!ec);
                            });
  }
  stream_.expires_after(st_->opt.write_timeout);
  net::async_write(stream_, http::make_chunk(net::buffer(piece_)),
                   [self = shared_from_this(), more](beast::error_code ec, std::size_t) {
                     if (ec) return self->end_stream(false);
                     if (more) return self->pull_piece();
                     self->piece_.clear();
                     self->write_piece(false, false);
                   });
}

void Session::end_stream(bool ok) {
  source_.reset();
  stream_sr_.reset();
  stream_res_.reset();
  std::string().swap(piece_);
  if (!ok) return close();
  if (stream_close_after_) return linger_close();
  read_head();
}

}  // namespace strapgrav::server::detail
