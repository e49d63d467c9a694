// Upload bodies of a Session: streamed through a fixed buffer into the
// route's api::UploadSink, each piece written on the handler pool.
#include <boost/asio/post.hpp>

#include <algorithm>

#include "server/service/detail/http_session.hpp"
#include "server/service/service_log.hpp"

namespace strapgrav::server::detail {

void Session::start_stream_body() {
  chunk_.resize(st_->opt.read_chunk);  // upload buffer, only on connections that upload
  body_left_ = *req_.content_length;   // uploads always declare their length (411 otherwise)
  body_bytes_ = 0;
  body_start_ = std::chrono::steady_clock::now();
  read_chunk();
}

void Session::read_chunk() {
  filled_ = 0;
  fill_chunk();
}

void Session::fill_chunk() {
  const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(chunk_.size(), body_left_));
  if (filled_ == want) return on_chunk({});
  if (buffer_.size() > 0) {
    const std::size_t n =
        net::buffer_copy(net::buffer(chunk_.data() + filled_, want - filled_), buffer_.data());
    buffer_.consume(n);
    filled_ += n;
    return fill_chunk();
  }
  stream_.expires_after(st_->opt.body_timeout);
  stream_.async_read_some(net::buffer(chunk_.data() + filled_, want - filled_),
                          [self = shared_from_this()](beast::error_code ec, std::size_t n) {
                            self->filled_ += n;
                            if (ec) return self->on_chunk(ec);
                            if (self->too_slow()) return self->close_with_abort(self->take_filled());
                            self->fill_chunk();
                          });
}

bool Session::too_slow() const {
  const auto elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - body_start_).count();
  const auto bytes = static_cast<double>(body_bytes_ + filled_);
  if (elapsed <= 30 || bytes / elapsed >= static_cast<double>(st_->opt.min_body_rate)) return false;
  log_line("warn", "upload slower than " + std::to_string(st_->opt.min_body_rate) + " B/s: closed");
  return true;
}

std::size_t Session::take_filled() {
  const std::size_t got = filled_;
  body_left_ -= got;
  body_bytes_ += got;
  filled_ = 0;
  return got;
}

void Session::on_chunk(beast::error_code ec) {
  const std::size_t got = take_filled();
  if (ec) {
    // Cut off (network, time-out): keep what arrived so the client can resume.
    if (got > 0 || sink_) {
      stream_.expires_never();
      net::post(st_->handlers, [self = shared_from_this(), got] {
        try {
          if (got) self->sink_->write(self->chunk_.data(), got);
        } catch (...) {
        }
        self->sink_->abort();
        self->sink_.reset();
      });
    }
    return close();
  }
  stream_.expires_never();
  net::post(st_->handlers, [self = shared_from_this(), got] {
    try {
      if (got) self->sink_->write(self->chunk_.data(), got);
    } catch (...) {
      self->sink_->abort();
      self->sink_.reset();
      api::Response r = api::Service::error_from_current_exception();
      r.close = true;
      return self->respond(std::move(r));
    }
    self->on_io([](Session& s) {
      if (s.body_left_ == 0) return s.finish_stream();
      s.read_chunk();
    });
  });
}

void Session::close_with_abort(std::size_t got) {
  stream_.expires_never();
  net::post(st_->handlers, [self = shared_from_this(), got] {
    try {
      if (got) self->sink_->write(self->chunk_.data(), got);
    } catch (...) {
    }
    self->sink_->abort();
    self->sink_.reset();
    self->on_io([](Session& s) { s.close(); });
  });
}

void Session::finish_stream() {
  stream_.expires_never();
  net::post(st_->handlers, [self = shared_from_this()] {
    std::unique_ptr<api::UploadSink> sink = std::move(self->sink_);
    api::Response r;
    bool finished = false;
    try {
      r = sink->finish();
      finished = true;
    } catch (...) {
      r = api::Service::error_from_current_exception();
    }
    self->respond(std::move(r));
    if (finished) sink->after_response();  // e.g. deleting the file it replaced
  });
}

}  // namespace strapgrav::server::detail
