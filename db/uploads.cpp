#include "db/uploads.hpp"

namespace strapgrav::db {

namespace {

constexpr const char* kColumns =
    "id, flight_id, kind, state, total_bytes, received_bytes,"
    " (SELECT count(*) FROM upload_chunks k WHERE k.upload_id = u.id), sha256,"
    " to_char(updated_at AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS\"Z\"')";

UploadInfo read_upload(const Result& r, int i) {
  UploadInfo u;
  u.id = r.int64(i, 0);
  u.flight_id = r.int64(i, 1);
  u.kind = r.text(i, 2);
  u.state = r.text(i, 3);
  u.total_bytes = r.int64(i, 4);
  u.received_bytes = r.int64(i, 5);
  u.chunks = static_cast<int>(r.int64(i, 6));
  u.sha256 = r.optional_text(i, 7);
  u.updated_at = r.text(i, 8);
  return u;
}

}  // namespace

std::optional<UploadInfo> find_upload(Connection& c, std::int64_t flight_id,
                                      const std::string& kind, const std::string& state) {
  Result r = c.exec(std::string("SELECT ") + kColumns +
                        " FROM uploads u WHERE flight_id = $1 AND kind = $2 AND state = $3",
                    Params().int64(flight_id).text(kind).text(state));
  if (r.rows() == 0) return std::nullopt;
  return read_upload(r, 0);
}

UploadInfo begin_upload(Connection& c, std::int64_t flight_id, const std::string& kind,
                        std::int64_t total_bytes) {
  Transaction tx(c);
  c.exec("DELETE FROM uploads WHERE flight_id = $1 AND kind = $2 AND state = 'partial'",
         Params().int64(flight_id).text(kind));
  Result r = c.exec(std::string("INSERT INTO uploads AS u (flight_id, kind, state, total_bytes)"
                                " VALUES ($1, $2, 'partial', $3) RETURNING ") + kColumns,
                    Params().int64(flight_id).text(kind).int64(total_bytes));
  UploadInfo u = read_upload(r, 0);
  tx.commit();
  return u;
}

void append_chunk(Connection& c, const UploadInfo& u, int seq, std::int64_t offset,
                  const char* data, std::size_t size, const std::string& chunk_sha256_hex) {
  Transaction tx(c);
  // A chunk and received_bytes commit together, so a crash can only lose a
  // suffix that the client then re-sends (it resumes at the stored offset):
  // no need to wait for the WAL flush here. complete_upload() commits
  // synchronously, so a 201 response means the whole file is durable.
  c.exec("SET LOCAL synchronous_commit = off");
  Result r = c.exec(
      "UPDATE uploads SET received_bytes = received_bytes + $3, updated_at = now()"
      " WHERE id = $1 AND state = 'partial' AND received_bytes = $2 AND received_bytes + $3 <= total_bytes",
      Params().int64(u.id).int64(offset).int64(static_cast<std::int64_t>(size)));
  if (r.affected() != 1)
    throw DbError("upload " + std::to_string(u.id) + ": offset " + std::to_string(offset) +
                      " no longer matches the stored upload (concurrent upload?)",
                  "40001");
  c.exec("INSERT INTO upload_chunks (upload_id, seq, offset_bytes, size, sha256, data)"
         " VALUES ($1, $2, $3, $4, decode($5, 'hex'), $6)",
         Params()
             .int64(u.id)
             .int64(seq)
             .int64(offset)
             .int64(static_cast<std::int64_t>(size))
             .text(chunk_sha256_hex)
             .binary(data, size));
  tx.commit();
}

void complete_upload(Connection& c, std::int64_t upload_id, const std::string& sha256_hex) {
  Transaction tx(c);
  Result r = c.exec("SELECT flight_id, kind FROM uploads WHERE id = $1 AND state = 'partial'"
                    " AND received_bytes = total_bytes FOR UPDATE",
                    Params().int64(upload_id));
  if (r.rows() != 1)
    throw DbError("upload " + std::to_string(upload_id) + " is not a whole partial upload", "40001");
  c.exec("UPDATE uploads SET state = 'superseded', updated_at = now()"
         " WHERE flight_id = $1 AND kind = $2 AND state = 'complete'",
         Params().int64(r.int64(0, 0)).text(r.text(0, 1)));
  c.exec("UPDATE uploads SET state = 'complete', sha256 = $2, completed_at = now(), updated_at = now()"
         " WHERE id = $1",
         Params().int64(upload_id).text(sha256_hex));
  tx.commit();
}

int purge_superseded(Connection& c, std::int64_t flight_id, const std::string& kind) {
  Result r = c.exec("DELETE FROM uploads WHERE flight_id = $1 AND kind = $2 AND state = 'superseded'",
                    Params().int64(flight_id).text(kind));
  return static_cast<int>(r.affected());
}

int purge_all_superseded(Connection& c) {
  return static_cast<int>(c.exec("DELETE FROM uploads WHERE state = 'superseded'").affected());
}

void delete_upload(Connection& c, std::int64_t upload_id) {
  c.exec("DELETE FROM uploads WHERE id = $1", Params().int64(upload_id));
}

std::optional<UploadInfo> read_complete_upload(Connection& c, std::int64_t flight_id, const std::string& kind,
                                               const std::function<void(std::string_view)>& sink) {
  Transaction tx(c, "ISOLATION LEVEL REPEATABLE READ READ ONLY");
  auto u = find_upload(c, flight_id, kind, "complete");
  if (!u) return std::nullopt;
  std::int64_t bytes = 0;
  for (int seq = 0;; ++seq) {
    Result r = c.exec_binary("SELECT data FROM upload_chunks WHERE upload_id = $1 AND seq = $2",
                             Params().int64(u->id).int64(seq));
    if (r.rows() == 0) break;
    const std::string_view chunk = r.view(0, 0);
    bytes += static_cast<std::int64_t>(chunk.size());
    sink(chunk);
  }
  if (bytes != u->total_bytes)
    throw DbError("upload " + std::to_string(u->id) + " (flight " + std::to_string(flight_id) + " " + kind +
                      "): its chunks hold " + std::to_string(bytes) + " bytes of " + std::to_string(u->total_bytes),
                  "XX001");
  tx.commit();
  return u;
}

ChunkReader::ChunkReader(Connection& c, std::int64_t upload_id) : c_(c), upload_id_(upload_id) {}

ChunkReader::int_type ChunkReader::underflow() {
  if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
  Result r = c_.exec_binary("SELECT data FROM upload_chunks WHERE upload_id = $1 AND seq = $2",
                            Params().int64(upload_id_).int64(next_seq_));
  if (r.rows() == 0) return traits_type::eof();
  ++next_seq_;
  chunk_.assign(r.view(0, 0));
  if (chunk_.empty()) return underflow();
  setg(chunk_.data(), chunk_.data(), chunk_.data() + chunk_.size());
  return traits_type::to_int_type(*gptr());
}

}  // namespace strapgrav::db
