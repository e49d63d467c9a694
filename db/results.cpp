#include "db/results.hpp"

#include <fstream>
#include <stdexcept>

namespace strapgrav::db {

namespace {

std::vector<std::string_view> split_csv(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    std::size_t p = line.find(',', start);
    out.push_back(line.substr(start, p == std::string_view::npos ? std::string_view::npos : p - start));
    if (p == std::string_view::npos) break;
    start = p + 1;
  }
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

void copy_gravity(Connection& c, std::int64_t job_id, const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("results: cannot read " + file.string());
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error("results: " + file.string() + " is empty");
  const auto& cols = gravity_columns();
  std::vector<int> index(cols.size(), -1);
  auto header = split_csv(line);
  for (std::size_t i = 0; i < header.size(); ++i)
    for (std::size_t k = 0; k < cols.size(); ++k)
      if (trim(header[i]) == cols[k]) index[k] = static_cast<int>(i);
  for (std::size_t k = 0; k < cols.size(); ++k)
    if (index[k] < 0)
      throw std::runtime_error("results: " + file.string() + " has no column " + cols[k]);
  std::string sql = "COPY gravity_rows (job_id, idx";
  for (const auto& col : cols) sql += ", " + col;
  sql += ") FROM STDIN";
  CopyIn copy(c, sql);
  std::string batch;
  const std::string job = std::to_string(job_id);
  long idx = 0;
  long lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (trim(line).empty()) continue;
    auto f = split_csv(line);
    batch += job;
    batch += '\t';
    batch += std::to_string(idx++);
    for (std::size_t k = 0; k < cols.size(); ++k) {
      std::size_t i = static_cast<std::size_t>(index[k]);
      if (i >= f.size())
        throw std::runtime_error("results: " + file.string() + " line " + std::to_string(lineno) +
                                 ": missing column " + cols[k]);
      std::string_view v = trim(f[i]);
      batch += '\t';
      if (v.empty() || v == "nan" || v == "NaN")
        batch += "\\N";
      else
        batch += copy_escape(v);
    }
    batch += '\n';
    if (batch.size() > (1 << 16)) {
      copy.write(batch);
      batch.clear();
    }
  }
  copy.write(batch);
  try {
    copy.finish();
  } catch (const DbError& e) {
    throw DbError("results: loading " + file.string() + ": " + e.what(), e.sqlstate());
  }
}

}  // namespace

void store_results(Connection& c, std::int64_t job_id, std::int64_t flight_id, const JobResults& r) {
  c.exec("INSERT INTO result_sets (job_id, flight_id, report, product, report_html) VALUES ($1, $2, $3, $4::jsonb, $5)",
         Params().int64(job_id).int64(flight_id).text(r.report).optional_text(r.product_json).optional_text(r.report_html));
  if (!r.gravity_csv.empty()) copy_gravity(c, job_id, r.gravity_csv);
  if (r.closure_json)
    c.exec("INSERT INTO closures (job_id, document) VALUES ($1, $2::jsonb)",
           Params().int64(job_id).text(*r.closure_json));
  if (r.lines_json)
    c.exec("INSERT INTO lines (job_id, document) VALUES ($1, $2::jsonb)",
           Params().int64(job_id).text(*r.lines_json));
}

std::optional<std::int64_t> latest_result_job(Connection& c, std::int64_t flight_id) {
  Result r = c.exec(
      "SELECT r.job_id FROM result_sets r JOIN jobs j ON j.id = r.job_id"
      " WHERE r.flight_id = $1 AND j.state = 'succeeded'"
      " ORDER BY j.finished_at DESC, r.job_id DESC LIMIT 1",
      Params().int64(flight_id));
  if (r.rows() == 0) return std::nullopt;
  return r.int64(0, 0);
}

long gravity_csv(Connection& c, std::int64_t job_id,
                 const std::function<void(std::string_view)>& sink) {
  std::string cols;
  for (const auto& col : gravity_columns()) cols += (cols.empty() ? "" : ", ") + col;
  // float8 output uses the shortest exact representation (extra_float_digits = 1).
  return c.copy_out("COPY (SELECT " + cols + " FROM gravity_rows WHERE job_id = " +
                        std::to_string(job_id) + " ORDER BY idx) TO STDOUT WITH (FORMAT csv, HEADER)",
                    sink);
}

Result gravity_page(Connection& c, std::int64_t job_id, long after_idx, int limit) {
  static const std::string sql = [] {
    std::string s = "SELECT idx";
    for (const auto& col : gravity_columns()) s += ", " + col;
    return s + " FROM gravity_rows WHERE job_id = $1 AND idx > $2 ORDER BY idx LIMIT $3";
  }();
  return c.exec(sql, Params().int64(job_id).int64(after_idx).int64(limit));
}

long gravity_row_count(Connection& c, std::int64_t job_id) {
  return static_cast<long>(
      c.exec("SELECT count(*) FROM gravity_rows WHERE job_id = $1", Params().int64(job_id))
          .int64(0, 0));
}

std::optional<std::string> closure_document(Connection& c, std::int64_t job_id) {
  Result r = c.exec("SELECT document::text FROM closures WHERE job_id = $1", Params().int64(job_id));
  if (r.rows() == 0) return std::nullopt;
  return r.text(0, 0);
}

std::optional<std::string> lines_document(Connection& c, std::int64_t job_id) {
  Result r = c.exec("SELECT document::text FROM lines WHERE job_id = $1", Params().int64(job_id));
  if (r.rows() == 0) return std::nullopt;
  return r.text(0, 0);
}

std::optional<std::string> product_document(Connection& c, std::int64_t job_id) {
  Result r = c.exec("SELECT product::text FROM result_sets WHERE job_id = $1 AND product IS NOT NULL",
                    Params().int64(job_id));
  if (r.rows() == 0) return std::nullopt;
  return r.text(0, 0);
}

std::optional<std::string> report_html_document(Connection& c, std::int64_t job_id) {
  Result r = c.exec("SELECT report_html FROM result_sets WHERE job_id = $1 AND report_html IS NOT NULL",
                    Params().int64(job_id));
  if (r.rows() == 0) return std::nullopt;
  return r.text(0, 0);
}

std::vector<ClosureRow> campaign_closures(Connection& c, std::int64_t campaign_id) {
  // One row per flight; the latest successful job with a closure, without
  // (p) and with (t) a calibration, each found through jobs(flight_id).
  Result r = c.exec(
      "SELECT f.id, f.name, to_char(f.flight_date, 'YYYY-MM-DD'), extract(doy FROM f.flight_date)::int,"
      " p.document, t.document, p.job_id, t.job_id, t.calibration_id, t.method"
      " FROM flights f"
      " LEFT JOIN LATERAL (SELECT j.id AS job_id, k.document::text AS document FROM jobs j"
      "   JOIN closures k ON k.job_id = j.id"
      "   WHERE j.flight_id = f.id AND j.state = 'succeeded' AND j.calibration_id IS NULL"
      "   ORDER BY j.finished_at DESC, j.id DESC LIMIT 1) p ON true"
      " LEFT JOIN LATERAL (SELECT j.id AS job_id, k.document::text AS document, j.calibration_id,"
      "   cal.method FROM jobs j JOIN closures k ON k.job_id = j.id"
      "   LEFT JOIN calibrations cal ON cal.id = j.calibration_id"
      "   WHERE j.flight_id = f.id AND j.state = 'succeeded' AND j.calibration_id IS NOT NULL"
      "   ORDER BY j.finished_at DESC, j.id DESC LIMIT 1) t ON true"
      " WHERE f.campaign_id = $1 ORDER BY f.flight_date, f.id",
      Params().int64(campaign_id));
  auto opt_int = [&](int i, int k) {
    return r.is_null(i, k) ? std::nullopt : std::optional<std::int64_t>(r.int64(i, k));
  };
  std::vector<ClosureRow> out;
  for (int i = 0; i < r.rows(); ++i) {
    ClosureRow row;
    row.flight_id = r.int64(i, 0);
    row.flight_name = r.text(i, 1);
    row.date = r.text(i, 2);
    row.day_of_year = static_cast<int>(r.int64(i, 3));
    row.plain_json = r.optional_text(i, 4);
    row.thermal_json = r.optional_text(i, 5);
    row.plain_job = opt_int(i, 6);
    row.thermal_job = opt_int(i, 7);
    row.calibration_id = opt_int(i, 8);
    row.calibration_method = r.optional_text(i, 9);
    out.push_back(std::move(row));
  }
  return out;
}

}  // namespace strapgrav::db
