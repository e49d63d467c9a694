/**
 * @file uploads.hpp
 * @brief Raw files stored in PostgreSQL as chunks (bytea rows of up to
 *        kChunkBytes), so that neither writing nor reading ever holds a
 *        whole file, and an interrupted upload resumes at received_bytes.
 *
 * A flight has at most one `partial` and one `complete` upload per kind
 * (imu, gnss). A partial upload grows by append_chunk() (each chunk and the
 * new received_bytes commit together, guarded by the expected offset); when
 * it is whole it is validated and promoted with complete_upload(), which
 * replaces the previous complete file of that kind in one transaction (the
 * old one is marked superseded there and deleted by purge_superseded()).
 */
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <streambuf>
#include <string>
#include <vector>

#include "db/connection.hpp"

namespace strapgrav::db {

/// Chunk size used by the HTTP layer (1 MiB).
inline constexpr std::size_t kChunkBytes = 1 << 20;

/// The stored state of an upload.
struct UploadInfo {
  std::int64_t id = 0;                ///< upload id
  std::int64_t flight_id = 0;         ///< flight
  std::string kind;                   ///< imu | gnss
  std::string state;                  ///< partial | complete
  std::int64_t total_bytes = 0;       ///< declared size of the whole file
  std::int64_t received_bytes = 0;    ///< bytes stored so far
  int chunks = 0;                     ///< chunks stored so far (next seq)
  std::optional<std::string> sha256;  ///< hex SHA-256 of the whole file (complete only)
  std::string updated_at;             ///< ISO 8601
};

/// The upload of a flight and kind in a state (partial or complete), if any.
std::optional<UploadInfo> find_upload(Connection& c, std::int64_t flight_id,
                                      const std::string& kind, const std::string& state);

/// Starts a new partial upload, replacing any earlier partial one of that kind.
UploadInfo begin_upload(Connection& c, std::int64_t flight_id, const std::string& kind,
                        std::int64_t total_bytes);

/**
 * @brief Appends one chunk at `offset` (must equal received_bytes) and
 *        advances received_bytes, in one transaction. Throws DbError with
 *        SQLSTATE "40001" when the offset no longer matches (a concurrent
 *        upload of the same file). Commits without waiting for the WAL
 *        flush: a crash loses at most a suffix, and received_bytes with it.
 */
void append_chunk(Connection& c, const UploadInfo& u, int seq, std::int64_t offset,
                  const char* data, std::size_t size, const std::string& chunk_sha256_hex);

/// Promotes a whole partial upload to complete; the old complete one of that
/// flight and kind becomes `superseded` (invisible; see purge_superseded()).
void complete_upload(Connection& c, std::int64_t upload_id, const std::string& sha256_hex);

/// Deletes the superseded uploads (and their chunks) of a flight and kind;
/// returns how many. Called after the replacing upload's response is sent.
int purge_superseded(Connection& c, std::int64_t flight_id, const std::string& kind);

/// Deletes every superseded upload (all flights and kinds); returns how
/// many. Run at service start: a process that died between a replacing
/// upload's response and its purge_superseded() leaves one behind.
int purge_all_superseded(Connection& c);

/// Deletes an upload and its chunks.
void delete_upload(Connection& c, std::int64_t upload_id);

/**
 * @brief Passes the complete upload of a flight and kind to `sink` chunk by
 *        chunk (one chunk in memory), every chunk read from one snapshot: a
 *        REPEATABLE READ READ ONLY transaction (PostgreSQL docs, 13.2.2).
 *
 * Without the snapshot a replacing upload that completes and purges the old
 * file meanwhile ends the read early, and the reader got a truncated file
 * (the soak test's jobs failed on `imu.csv:47489: missing value`, issue 13).
 * Throws DbError ("XX001", data corrupted) when the chunks do not add up to
 * the upload's total_bytes. Returns the upload read, nullopt when there is none.
 * The connection must not be in a transaction.
 */
std::optional<UploadInfo> read_complete_upload(Connection& c, std::int64_t flight_id, const std::string& kind,
                                               const std::function<void(std::string_view)>& sink);

/**
 * @brief Reads a stored upload chunk by chunk (one chunk in memory) as a
 *        std::streambuf, for validation and for workers that fetch inputs.
 * The connection is used exclusively while the reader is alive.
 */
class ChunkReader : public std::streambuf {
 public:
  /// @param c connection to read with; @param upload_id the upload
  ChunkReader(Connection& c, std::int64_t upload_id);

 protected:
  /// Fetches the next chunk.
  int_type underflow() override;

 private:
  Connection& c_;
  std::int64_t upload_id_;
  int next_seq_ = 0;
  std::string chunk_;
};

}  // namespace strapgrav::db
