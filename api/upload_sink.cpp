#include "api/upload_sink.hpp"

#include <nlohmann/json.hpp>

#include <condition_variable>
#include <deque>
#include <memory>
#include <exception>
#include <istream>
#include <mutex>
#include <thread>
#include <vector>

#include "api/crypto.hpp"
#include "db/uploads.hpp"
#include "engine/formats/json_reader.hpp"

namespace strapgrav::api {

using nlohmann::json;

namespace {

bool parse_u64(const std::string& s, std::uint64_t& out) {
  if (s.empty() || s.size() > 19) return false;
  std::uint64_t v = 0;
  for (char ch : s) {
    if (ch < '0' || ch > '9') return false;
    v = v * 10 + static_cast<std::uint64_t>(ch - '0');
  }
  out = v;
  return true;
}

/**
 * The 409 of an upload that another request for the same file overtook: two
 * simultaneous PUTs (the database refuses the second partial upload, or the
 * later one replaced the earlier's rows). Our words, not the constraint the
 * database names (issue 13, defect 5).
 */
ApiError upload_in_progress(std::int64_t flight, const std::string& kind) {
  const std::string path = "/v1/flights/" + std::to_string(flight) + "/" + kind;
  return ApiError(409, "conflict",
                  "upload already in progress for flight " + std::to_string(flight) + " (" + kind +
                      " file): another request is sending it; when it ended, GET " + path +
                      " gives the state and the offset to resume at");
}

/// `error`, with a database conflict on the upload's rows told as upload_in_progress().
std::exception_ptr as_upload_error(std::exception_ptr error, std::int64_t flight, const std::string& kind) {
  try {
    std::rethrow_exception(error);
  } catch (const db::DbError& e) {
    if (e.failure() == db::DbFailure::Conflict)
      return std::make_exception_ptr(upload_in_progress(flight, kind).with_log_note(e.what()));
  } catch (...) {
  }
  return error;
}

/**
 * @brief The bytes of an upload handed to the file validator while they
 *        arrive (a std::streambuf fed chunk by chunk): the file is parsed
 *        alongside storing it, instead of being read back from the database
 *        at the end. At most kDepth chunks wait; push() blocks beyond (the
 *        network then waits for the parser), and drops them once the
 *        validator stopped reading (it refused the file, or needs no more).
 */
class ValidationFeed : public std::streambuf {
 public:
  using Piece = std::shared_ptr<const std::string>;

  /// Queues a piece; false (dropped) when the validator no longer reads.
  bool push(Piece p) {
    std::unique_lock lk(m_);
    cv_.wait(lk, [&] { return q_.size() < kDepth || consumer_done_; });
    if (consumer_done_ || closed_) return false;
    q_.push_back(std::move(p));
    cv_.notify_all();
    return true;
  }
  /// No more pieces: the validator sees the end of the file.
  void close() {
    std::lock_guard lk(m_);
    closed_ = true;
    cv_.notify_all();
  }
  /// Called by the validator's thread when it returns or throws.
  void consumer_done() {
    std::lock_guard lk(m_);
    consumer_done_ = true;
    q_.clear();
    cv_.notify_all();
  }

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    std::unique_lock lk(m_);
    for (;;) {
      cv_.wait(lk, [&] { return !q_.empty() || closed_; });
      if (q_.empty()) return traits_type::eof();
      cur_ = std::move(q_.front());
      q_.pop_front();
      cv_.notify_all();
      if (!cur_->empty()) break;
    }
    char* b = const_cast<char*>(cur_->data());
    setg(b, b, b + cur_->size());
    return traits_type::to_int_type(*gptr());
  }

 private:
  static constexpr std::size_t kDepth = 4;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<Piece> q_;
  Piece cur_;
  bool closed_ = false;
  bool consumer_done_ = false;
};

/**
 * @brief The chunk buffers of one request, reused: a chunk handed to the
 *        storer and the validator comes back here when both let it go.
 * Each new 1-MiB buffer is written into fresh pages (256 page faults, and
 * with `serve`'s mmap threshold of 256 KiB an mmap and munmap per chunk);
 * a request needs at most 2 + ValidationFeed's depth of them at once.
 */
class ChunkBuffers : public std::enable_shared_from_this<ChunkBuffers> {
 public:
  /// An empty buffer with room for one chunk.
  std::unique_ptr<std::string> take() {
    std::unique_ptr<std::string> b;
    {
      std::lock_guard lk(m_);
      if (!free_.empty()) {
        b = std::move(free_.back());
        free_.pop_back();
      }
    }
    if (!b) b = std::make_unique<std::string>();
    b->clear();
    b->reserve(db::kChunkBytes);
    return b;
  }
  /// The buffer as a shared chunk that returns here when its last holder drops it.
  std::shared_ptr<const std::string> share(std::unique_ptr<std::string> b) {
    return {b.release(), [self = shared_from_this()](const std::string* p) { self->give_back(p); }};
  }

 private:
  static constexpr std::size_t kKept = 8;
  std::mutex m_;
  std::vector<std::unique_ptr<std::string>> free_;

  void give_back(const std::string* p) {
    std::unique_ptr<std::string> b(const_cast<std::string*>(p));
    std::lock_guard lk(m_);
    if (free_.size() < kKept) free_.push_back(std::move(b));
  }
};

/// The sink of one request: buffers at most one chunk, stores each full
/// chunk, and feeds the validator as the chunks go by.
class DbUploadSink final : public UploadSink {
 public:
  DbUploadSink(db::Pool& pool, db::UploadInfo upload, std::uint64_t body_bytes,
               FileValidator validator, nlohmann::json gnss_format)
      : pool_(pool), u_(std::move(upload)), offset_(u_.received_bytes), seq_(u_.chunks),
        body_bytes_(body_bytes), validator_(std::move(validator)),
        gnss_format_(std::move(gnss_format)) {
    if (validator_) start_validation();
    try {
      if (u_.received_bytes > 0) feed_stored_prefix();
    } catch (...) {
      end_validation();
      throw;
    }
  }

  /// Resuming: the digest (and the validator) cover the stored prefix too.
  void feed_stored_prefix() {
    {
      auto c = pool_.acquire(db::Pool::Use::Bulk);
      db::ChunkReader reader(*c, u_.id);
      std::istream in(&reader);
      for (;;) {
        auto piece = std::make_shared<std::string>(db::kChunkBytes, '\0');
        in.read(piece->data(), static_cast<std::streamsize>(piece->size()));
        piece->resize(static_cast<std::size_t>(in.gcount()));
        if (piece->empty()) break;
        whole_.update(piece->data(), piece->size());
        if (feed_) feed_->push(std::move(piece));
      }
      if (in.bad()) throw ApiError(503, "unavailable", "reading the stored part of the upload failed");
    }
  }

  void write(const char* data, std::size_t size) override {
    received_ += size;
    if (received_ > body_bytes_)
      throw ApiError(400, "bad_request", "body longer than Content-Length");
    while (size > 0) {
      std::size_t take = std::min(size, db::kChunkBytes - buf_->size());
      buf_->append(data, take);
      data += take;
      size -= take;
      if (buf_->size() == db::kChunkBytes) flush();
    }
  }

  Response finish() override {
    flush();
    drain();
    done_ = true;
    end_validation();
    const std::int64_t total = u_.total_bytes;
    if (offset_ < total) {
      json j = {{"kind", u_.kind}, {"state", "partial"}, {"received_bytes", offset_},
                {"total_bytes", total}};
      Response r = json_response(202, j.dump());
      r.headers.emplace_back("Upload-Offset", std::to_string(offset_));
      return r;
    }
    const std::string sha = whole_.hex();
    auto c = pool_.acquire();
    auto existing = db::find_upload(*c, u_.flight_id, u_.kind, "complete");
    if (existing && existing->sha256 == sha && existing->total_bytes == total) {
      db::delete_upload(*c, u_.id);
      return json_response(200, json{{"kind", u_.kind}, {"state", "complete"}, {"unchanged", true},
                                     {"size", total}, {"sha256", sha}, {"upload_id", existing->id}}
                                    .dump());
    }
    if (validation_error_) {
      // Nothing is kept either way; only the reader's InputError refuses the
      // file (422). Anything else failed the check itself (a database error:
      // 503, so that the client sends the file again; others: 500).
      db::delete_upload(*c, u_.id);
      try {
        std::rethrow_exception(validation_error_);
      } catch (const InputError& e) {
        throw ApiError(422, "invalid_file", u_.kind + " file refused: " + e.what());
      }
    }
    try {
      db::complete_upload(*c, u_.id, sha);
    } catch (...) {
      std::rethrow_exception(as_upload_error(std::current_exception(), u_.flight_id, u_.kind));
    }
    purge_ = true;  // the file it replaced goes after the response (after_response())
    return json_response(201, json{{"kind", u_.kind}, {"state", "complete"}, {"unchanged", false},
                                   {"size", total}, {"sha256", sha}, {"upload_id", u_.id}}
                                  .dump());
  }

  void after_response() noexcept override {
    if (!purge_) return;
    purge_ = false;
    try {
      auto c = pool_.acquire();
      db::purge_superseded(*c, u_.flight_id, u_.kind);
    } catch (...) {
      // Left superseded (invisible); the next completion of this file purges it.
    }
  }

  void abort() noexcept override {
    if (done_) return;
    done_ = true;
    try {
      flush();  // keep every byte that arrived, so the resume offset is exact
      drain();
    } catch (...) {
      // The stored prefix stays consistent (each chunk commits whole).
    }
    end_validation();  // a partial file: the verdict is not used
  }

 private:
  db::Pool& pool_;
  db::UploadInfo u_;
  std::int64_t offset_;
  int seq_;
  std::uint64_t body_bytes_;
  std::uint64_t received_ = 0;
  FileValidator validator_;
  nlohmann::json gnss_format_;
  std::shared_ptr<ChunkBuffers> buffers_ = std::make_shared<ChunkBuffers>();
  std::unique_ptr<std::string> buf_ = buffers_->take();  // the chunk being filled
  Sha256 whole_;
  bool done_ = false;
  bool purge_ = false;

  // Storing runs on its own thread, one chunk behind the network: while
  // chunk k is hashed and inserted, chunk k+1 is received. At most two
  // chunks are in memory per request.
  std::thread storer_;
  std::mutex m_;
  std::condition_variable cv_;
  bool has_pending_ = false;
  bool quit_ = false;
  std::shared_ptr<const std::string> pending_;  // the chunk being stored (shared with the validator)
  int pending_seq_ = 0;
  std::int64_t pending_offset_ = 0;
  std::exception_ptr store_error_;

  void store_loop() {
    std::unique_lock lk(m_);
    for (;;) {
      cv_.wait(lk, [&] { return has_pending_ || quit_; });
      if (!has_pending_) return;
      lk.unlock();
      try {
        const std::string chunk_sha = sha256_hex(*pending_);
        auto c = pool_.acquire(db::Pool::Use::Bulk);
        db::append_chunk(*c, u_, pending_seq_, pending_offset_, pending_->data(), pending_->size(),
                         chunk_sha);
      } catch (...) {
        lk.lock();
        store_error_ = as_upload_error(std::current_exception(), u_.flight_id, u_.kind);
        has_pending_ = false;
        cv_.notify_all();
        continue;
      }
      lk.lock();
      has_pending_ = false;
      cv_.notify_all();
    }
  }

  /// Waits until the chunk in flight is stored; rethrows its error.
  void drain() {
    std::unique_lock lk(m_);
    cv_.wait(lk, [&] { return !has_pending_; });
    if (store_error_) std::rethrow_exception(store_error_);
  }

  void flush() {
    if (buf_->empty()) return;
    whole_.update(buf_->data(), buf_->size());
    drain();
    std::shared_ptr<const std::string> chunk = buffers_->share(std::move(buf_));
    {
      std::lock_guard lk(m_);
      pending_ = chunk;
      pending_seq_ = seq_;
      pending_offset_ = offset_;
      has_pending_ = true;
    }
    offset_ += static_cast<std::int64_t>(chunk->size());
    ++seq_;
    buf_ = buffers_->take();
    if (!storer_.joinable()) storer_ = std::thread([this] { store_loop(); });
    cv_.notify_all();
    if (feed_) feed_->push(std::move(chunk));  // waits while the parser is kDepth chunks behind
  }

  // The validator runs on its own thread over the feed, one step behind the
  // network; its verdict is read once the whole file went by.
  std::unique_ptr<ValidationFeed> feed_;
  std::thread validation_;
  std::exception_ptr validation_error_;

  void start_validation() {
    feed_ = std::make_unique<ValidationFeed>();
    validation_ = std::thread([this] {
      try {
        std::istream in(feed_.get());
        validator_(in, UploadedFile{u_.kind, "flight " + std::to_string(u_.flight_id) + " " + u_.kind + " upload",
                                    gnss_format_});
      } catch (...) {
        validation_error_ = std::current_exception();
      }
      feed_->consumer_done();
    });
  }

  /// Ends the feed and waits for the verdict (validation_error_).
  void end_validation() noexcept {
    if (!feed_) return;
    feed_->close();
    if (validation_.joinable()) validation_.join();
  }

  void stop_storer() noexcept {
    {
      std::lock_guard lk(m_);
      quit_ = true;
    }
    cv_.notify_all();
    if (storer_.joinable()) storer_.join();
  }

 public:
  ~DbUploadSink() override {
    stop_storer();
    end_validation();
  }
};

/// The 409 of a piece that does not start where the stored partial upload ends (the offset to use in the message).
ApiError offset_mismatch(const std::string& kind, const db::UploadInfo& partial) {
  return ApiError(409, "offset_mismatch",
                  "the " + kind + " upload resumes at byte " + std::to_string(partial.received_bytes) +
                      " of " + std::to_string(partial.total_bytes) +
                      " (send the rest from there, or the whole file without Content-Range to start again)");
}

}  // namespace

std::unique_ptr<UploadSink> open_upload_sink(db::Pool& pool, std::int64_t flight,
                                             const std::string& kind, const Request& r,
                                             std::uint64_t max_upload_bytes,
                                             const FileValidator& validator,
                                             const nlohmann::json& gnss_format) {
  if (!r.content_length)
    throw ApiError(411, "length_required", "uploads need a Content-Length header");
  const std::uint64_t length = *r.content_length;
  std::uint64_t start = 0;
  std::optional<std::uint64_t> total;
  bool resume = false;
  bool explicit_start = false;  // a Content-Range or ?offset names where the body goes
  const std::string range = r.header("content-range");
  if (!range.empty()) {
    // bytes START-END/TOTAL
    std::uint64_t s = 0, e = 0, t = 0;
    auto dash = range.find('-');
    auto slash = range.find('/');
    bool okay = range.rfind("bytes ", 0) == 0 && dash != std::string::npos &&
                slash != std::string::npos && dash < slash &&
                parse_u64(range.substr(6, dash - 6), s) &&
                parse_u64(range.substr(dash + 1, slash - dash - 1), e) &&
                parse_u64(range.substr(slash + 1), t) && s <= e && e < t;
    if (!okay)
      throw ApiError(400, "bad_request", "Content-Range: expected 'bytes START-END/TOTAL'",
                     "Content-Range");
    if (e - s + 1 != length)
      throw ApiError(400, "bad_request", "Content-Range covers " + std::to_string(e - s + 1) +
                         " bytes but Content-Length is " + std::to_string(length),
                     "Content-Range");
    start = s;
    total = t;
    resume = s > 0;
    explicit_start = true;
  } else if (auto it = r.query.find("offset"); it != r.query.end()) {
    if (!parse_u64(it->second, start))
      throw ApiError(400, "bad_request", "offset: expected a byte offset", "offset");
    resume = start > 0;
    if (!resume) total = length;
    explicit_start = true;
  } else {
    total = length;
  }
  if (total && *total > max_upload_bytes)
    throw ApiError(413, "payload_too_large", "file of " + std::to_string(*total) +
                       " bytes exceeds the upload limit of " + std::to_string(max_upload_bytes) +
                       " bytes");
  auto c = pool.acquire();
  db::UploadInfo u;
  if (!resume) {
    // An explicit start 0 (`bytes 0-…` or `?offset=0`) is a piece of the
    // stored partial upload, like any other START: when bytes are stored it
    // is a wrong start (409), never a silent restart (issue 13, item 8).
    // Only a body without range or offset starts the file again.
    if (explicit_start) {
      auto partial = db::find_upload(*c, flight, kind, "partial");
      if (partial && partial->received_bytes > 0) throw offset_mismatch(kind, *partial);
    }
    try {
      u = db::begin_upload(*c, flight, kind, static_cast<std::int64_t>(*total));
    } catch (...) {
      std::rethrow_exception(as_upload_error(std::current_exception(), flight, kind));
    }
  } else {
    auto partial = db::find_upload(*c, flight, kind, "partial");
    const std::int64_t have = partial ? partial->received_bytes : 0;
    if (!partial || static_cast<std::uint64_t>(have) != start ||
        (total && static_cast<std::uint64_t>(partial->total_bytes) != *total)) {
      if (partial) throw offset_mismatch(kind, *partial);
      throw ApiError(409, "offset_mismatch", "no partial " + kind + " upload to resume; start at offset 0");
    }
    if (start + length > static_cast<std::uint64_t>(partial->total_bytes))
      throw ApiError(400, "bad_request", "body runs past the declared size of " +
                         std::to_string(partial->total_bytes) + " bytes", "Content-Length");
    u = *partial;
  }
  return std::make_unique<DbUploadSink>(pool, u, length, validator, gnss_format);
}

}  // namespace strapgrav::api
