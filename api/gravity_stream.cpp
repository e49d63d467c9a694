#include "api/gravity_stream.hpp"

#include "db/results.hpp"

namespace strapgrav::api {

namespace {

/// CSV field as COPY … (FORMAT csv) writes it: quoted when it holds a
/// separator, quote or line break, or is empty text (empty unquoted = NULL).
void append_csv_text(std::string& out, std::string_view v) {
  const bool quote = v.empty() || v.find_first_of(",\"\r\n") != std::string_view::npos || v == "\\.";
  if (!quote) {
    out.append(v);
    return;
  }
  out += '"';
  for (char ch : v) {
    if (ch == '"') out += '"';
    out += ch;
  }
  out += '"';
}

/// JSON string literal.
void append_json_string(std::string& out, std::string_view v) {
  static const char* hex = "0123456789abcdef";
  out += '"';
  for (char ch : v) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (u < 0x20) {
      out += "\\u00";
      out += hex[u >> 4];
      out += hex[u & 15];
    } else {
      out += ch;
    }
  }
  out += '"';
}

/// A number as PostgreSQL printed it (shortest exact form); null when not finite.
void append_json_number(std::string& out, std::string_view v) {
  if (v.empty() || v == "NaN" || v == "Infinity" || v == "-Infinity")
    out += "null";
  else
    out.append(v);
}

class GravityBody final : public BodySource {
 public:
  GravityBody(db::Pool& pool, std::int64_t job, GravityFormat format, int page_rows)
      : pool_(pool), job_(job), format_(format), page_rows_(page_rows > 0 ? page_rows : 4000) {}

  bool next(std::string& out) override {
    if (done_) return false;
    if (!started_) {
      started_ = true;
      head(out);
    }
    db::Result page = [&] {
      auto c = pool_.acquire();
      return db::gravity_page(*c, job_, last_idx_, page_rows_);
    }();
    const int n = page.rows();
    const int columns = page.columns();
    out.reserve(out.size() + static_cast<std::size_t>(n) * 180);
    for (int i = 0; i < n; ++i) {
      if (format_ == GravityFormat::Csv) {
        for (int k = 1; k < columns; ++k) {
          if (k > 1) out += ',';
          if (page.is_null(i, k)) continue;
          if (k == kLineColumn)
            append_csv_text(out, page.view(i, k));
          else
            out.append(page.view(i, k));
        }
        out += '\n';
      } else {
        out += rows_ == 0 ? "[" : ",[";
        for (int k = 1; k < columns; ++k) {
          if (k > 1) out += ',';
          if (page.is_null(i, k))
            out += "null";
          else if (k == kLineColumn)
            append_json_string(out, page.view(i, k));
          else
            append_json_number(out, page.view(i, k));
        }
        out += ']';
      }
      ++rows_;
    }
    if (n > 0) last_idx_ = static_cast<long>(page.int64(n - 1, 0));
    if (n < page_rows_) {
      if (format_ == GravityFormat::Json) out += "]}";
      done_ = true;
      return false;
    }
    return true;
  }

 private:
  static constexpr int kLineColumn = 5;  // idx, time_s, lat_deg, lon_deg, h_m, line, …
  db::Pool& pool_;
  std::int64_t job_;
  GravityFormat format_;
  int page_rows_;
  long last_idx_ = -1;
  long rows_ = 0;
  bool started_ = false;
  bool done_ = false;

  void head(std::string& out) const {
    const auto& cols = db::gravity_columns();
    if (format_ == GravityFormat::Csv) {
      for (std::size_t k = 0; k < cols.size(); ++k) out += (k ? "," : "") + cols[k];
      out += '\n';
      return;
    }
    out += "{\"job_id\":" + std::to_string(job_) + ",\"columns\":[";
    for (std::size_t k = 0; k < cols.size(); ++k) {
      if (k) out += ',';
      append_json_string(out, cols[k]);
    }
    out += "],\"rows\":[";
  }
};

}  // namespace

std::shared_ptr<BodySource> gravity_body(db::Pool& pool, std::int64_t job_id, GravityFormat format,
                                         int page_rows) {
  return std::make_shared<GravityBody>(pool, job_id, format, page_rows);
}

}  // namespace strapgrav::api
