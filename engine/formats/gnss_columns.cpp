// The column map and delimiter of a GNSS CSV export (see gnss_columns.hpp).
#include "engine/formats/gnss_columns.hpp"

#include <algorithm>

namespace strapgrav {

namespace {

/// Levenshtein distance, for the "did you mean" of a misspelt column key.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

/// The spellings a config may give a delimiter in, and the character.
const std::vector<std::pair<std::string, char>>& delimiters() {
  static const std::vector<std::pair<std::string, char>> d{
      {",", ','}, {";", ';'}, {"|", '|'}, {"tab", '\t'}, {"\t", '\t'}, {"space", ' '}, {" ", ' '}};
  return d;
}

}  // namespace

const std::vector<std::string>& gnss_csv_column_names() {
  static const std::vector<std::string> names{"time_s", "lat_deg", "lon_deg", "h_m",     "vn_mps",
                                              "ve_mps", "vd_mps",  "sn_m",    "se_m",    "sd_m",
                                              "svn_mps", "sve_mps", "svd_mps"};
  return names;
}

std::string GnssCsvLayout::file_column(const std::string& ours) const {
  const auto it = columns.find(ours);
  return it == columns.end() ? ours : it->second;
}

std::string GnssCsvLayout::origin(const std::string& ours) const {
  return columns.count(ours) ? "config gnss.columns." + ours : std::string();
}

GnssCsvLayout gnss_csv_layout_from_json(JsonObject& gnss) {
  GnssCsvLayout layout;
  if (const nlohmann::json* c = gnss.raw("columns")) {
    if (!c->is_object()) gnss.fail("columns", "expected an object {\"time_s\": \"<the file's column>\", …}");
    const auto& known = gnss_csv_column_names();
    for (auto it = c->begin(); it != c->end(); ++it) {
      const std::string field = gnss.path_of("columns." + it.key());
      if (std::find(known.begin(), known.end(), it.key()) == known.end()) {
        const auto nearest = std::min_element(known.begin(), known.end(), [&](const std::string& a, const std::string& b) {
          return edit_distance(it.key(), a) < edit_distance(it.key(), b);
        });
        std::string hint;
        if (edit_distance(it.key(), *nearest) <= std::max<std::size_t>(2, it.key().size() / 2)) hint = "did you mean \"" + *nearest + "\"? ";
        std::string list;
        for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
        throw InputError(field, "unknown GNSS column; " + hint + "the keys are gnss.csv's columns: " + list);
      }
      if (!it->is_string() || it->get<std::string>().empty())
        throw InputError(field, "expected the file's column name (a non-empty string)");
      layout.columns[it.key()] = it->get<std::string>();
    }
  }
  if (gnss.has("delimiter")) {
    const std::string d = gnss.string("delimiter");
    const auto it = std::find_if(delimiters().begin(), delimiters().end(), [&](const auto& x) { return x.first == d; });
    if (it == delimiters().end())
      gnss.fail("delimiter", "must be one of \",\", \";\", \"|\", \"tab\", \"space\" (runs of blanks) (got \"" + d + "\")");
    layout.delimiter = it->second;
  }
  return layout;
}

std::string delimiter_name(char delimiter) {
  switch (delimiter) {
    case '\t': return "tab";
    case ' ': return "space";
    default: return std::string(1, delimiter);
  }
}

void add_to_json(const GnssCsvLayout& layout, nlohmann::json& gnss) {
  if (!layout.columns.empty()) {
    nlohmann::json c = nlohmann::json::object();
    for (const auto& [ours, theirs] : layout.columns) c[ours] = theirs;
    gnss["columns"] = c;
  }
  gnss["delimiter"] = delimiter_name(layout.delimiter);
}

}  // namespace strapgrav
