#include "server/service/http_server.hpp"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include <condition_variable>
#include <mutex>
#include <optional>
#include <unordered_map>

#include "server/service/service_log.hpp"

namespace strapgrav::server {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;

/// State shared by the listener and all sessions.
struct HttpServer::State {
  State(api::Service& s, HttpOptions o)
      : service(s), opt(std::move(o)), handlers(static_cast<std::size_t>(opt.handler_threads)),
        acceptor(net::make_strand(io)), signals(io, SIGTERM, SIGINT) {}

  api::Service& service;
  HttpOptions opt;
  net::io_context io;
  net::thread_pool handlers;
  tcp::acceptor acceptor;
  net::signal_set signals;
  std::atomic<bool> stopping{false};
  std::atomic<std::size_t> open{0};

  // Session registry, to close idle connections on stop.
  std::mutex m;
  std::condition_variable cv;
  std::unordered_map<void*, std::function<void()>> closers;  // session -> "close if idle"
  bool signalled = false;
};

namespace {

using State = HttpServer::State;

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& ch : out) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return out;
}

/**
 * @brief One connection: reads requests one after another (keep-alive),
 *        owns its parsers, buffer and upload sink. Lives as long as an
 *        asynchronous operation or a posted handler holds a shared_ptr to it.
 */
class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket&& socket, std::shared_ptr<State> state)
      : stream_(std::move(socket)), st_(std::move(state)) {}

  ~Session() {
    if (sink_) sink_->abort();
    {
      std::lock_guard lk(st_->m);
      st_->closers.erase(this);
    }
    --st_->open;
    st_->cv.notify_all();
  }

  /// Registers the session and starts reading on its strand.
  void run() {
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

  // ------------------------------------------------------------ head

  void read_head() {
    if (st_->stopping && !first_) return close();
    idle_ = true;
    head_.emplace();
    head_->header_limit(st_->opt.header_limit);
    head_->body_limit(boost::none);
    stream_.expires_after(first_ ? st_->opt.header_timeout : st_->opt.idle_timeout);
    http::async_read_header(stream_, buffer_, *head_,
                            beast::bind_front_handler(&Session::on_head, shared_from_this()));
  }

  void close_if_idle() {
    if (idle_ && buffer_.size() == 0) {
      beast::error_code ec;
      stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
      stream_.close();
    }
  }

  void on_head(beast::error_code ec, std::size_t) {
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

  /// Handler pool: route, authorize, check limits, open the sink.
  void prepare() {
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

  /// Runs `f` on the session's strand.
  template <class F>
  void on_io(F f) {
    net::post(stream_.get_executor(), [self = shared_from_this(), f] { f(*self); });
  }

  // ------------------------------------------------------------ JSON bodies

  void send_continue(void (Session::*next)()) {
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

  void read_json() { send_continue(&Session::read_json_body); }

  void read_json_body() {
    json_.emplace(std::move(*head_));
    json_->body_limit(st_->service.options().json_body_limit);
    stream_.expires_after(st_->opt.body_timeout);
    http::async_read(stream_, buffer_, *json_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) {
                       self->on_json(ec);
                     });
  }

  void on_json(beast::error_code ec) {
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

  /// Handler pool: run the route.
  void run_handler() {
    respond(st_->service.handle(*route_, req_));
  }

  // ------------------------------------------------------------ uploads

  void start_stream() { send_continue(&Session::start_stream_body); }

  void start_stream_body() {
    chunk_.resize(st_->opt.read_chunk);  // upload buffer, only on connections that upload
    body_left_ = *req_.content_length;   // uploads always declare their length (411 otherwise)
    body_bytes_ = 0;
    body_start_ = std::chrono::steady_clock::now();
    read_chunk();
  }

  /// Fills the upload buffer, first from the bytes read with the head, then
  /// straight from the socket (no parser, no second copy), read by read,
  /// each within the body time-out; hands it on when full or the body is in.
  void read_chunk() {
    filled_ = 0;
    fill_chunk();
  }

  void fill_chunk() {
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

  /// True (and logged) when the upload averages below the minimum rate after 30 s.
  bool too_slow() const {
    const auto elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - body_start_).count();
    const auto bytes = static_cast<double>(body_bytes_ + filled_);
    if (elapsed <= 30 || bytes / elapsed >= static_cast<double>(st_->opt.min_body_rate)) return false;
    log_line("warn", "upload slower than " + std::to_string(st_->opt.min_body_rate) + " B/s: closed");
    return true;
  }

  /// The bytes in the buffer, counted as received.
  std::size_t take_filled() {
    const std::size_t got = filled_;
    body_left_ -= got;
    body_bytes_ += got;
    filled_ = 0;
    return got;
  }

  void on_chunk(beast::error_code ec) {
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

  void close_with_abort(std::size_t got) {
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

  void finish_stream() {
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

  // ------------------------------------------------------------ responses

  /// Errors detected on the strand before the request was handed on.
  void fail_early(const api::ApiError& e) {
    api::Response r = api::error_response(e);
    r.close = true;
    write(std::move(r));
  }

  /// From any thread: write the response on the strand.
  void respond(api::Response r) {
    net::post(stream_.get_executor(),
              [self = shared_from_this(), r = std::move(r)]() mutable { self->write(std::move(r)); });
  }

  void write(api::Response r) {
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

  // ------------------------------------------------------------ streamed bodies

  /**
   * A streamed response (api::BodySource): the head with chunked transfer
   * encoding, then one chunk per piece. Pieces are produced on the handler
   * pool (they may read the database) while the strand only writes, so at
   * most one piece is in memory. A failing source ends the connection
   * without the last chunk: the client sees a truncated body.
   */
  void write_streamed(api::Response r) {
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

  /// Handler pool: produce the next piece, then write it on the strand.
  void pull_piece() {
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

  void write_piece(bool more, bool failed) {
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

  /// The streamed response ended (`ok`: completely sent).
  void end_stream(bool ok) {
    source_.reset();
    stream_sr_.reset();
    stream_res_.reset();
    std::string().swap(piece_);
    if (!ok) return close();
    if (stream_close_after_) return linger_close();
    read_head();
  }

  /**
   * Half-closes, then reads and discards what the client still sends (at
   * most a few MiB, for at most a second) so that it sees the response
   * instead of a connection reset; then closes.
   */
  void linger_close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    linger_bytes_ = 0;
    drain();
  }

  void drain() {
    if (chunk_.size() < 65536) chunk_.resize(65536);
    stream_.expires_after(std::chrono::seconds(1));
    stream_.async_read_some(net::buffer(chunk_),
                            [self = shared_from_this()](beast::error_code ec, std::size_t n) {
                              self->linger_bytes_ += n;
                              if (ec || self->linger_bytes_ > (4u << 20)) return self->close();
                              self->drain();
                            });
  }

  void close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    stream_.close();
  }
};

/// Accepts connections and starts sessions (caps their number).
class Listener : public std::enable_shared_from_this<Listener> {
 public:
  explicit Listener(std::shared_ptr<State> st) : st_(std::move(st)) {}

  void accept() {
    st_->acceptor.async_accept(net::make_strand(st_->io),
                               beast::bind_front_handler(&Listener::on_accept, shared_from_this()));
  }

 private:
  std::shared_ptr<State> st_;

  void on_accept(beast::error_code ec, tcp::socket socket) {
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
};

}  // namespace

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
  std::make_shared<Listener>(state_)->accept();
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
