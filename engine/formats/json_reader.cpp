#include "engine/formats/json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace strapgrav {

JsonObject::JsonObject(const nlohmann::json& j, std::string path) : j_(j), path_(std::move(path)) {
  if (!j_.is_object()) throw InputError(path_, "expected an object");
}

std::string JsonObject::path_of(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void JsonObject::fail(const std::string& key, const std::string& reason) const {
  throw InputError(path_of(key), reason);
}

bool JsonObject::contains(const std::string& key) {
  if (std::find(asked_.begin(), asked_.end(), key) == asked_.end()) asked_.push_back(key);
  return j_.contains(key);
}

bool JsonObject::has(const std::string& key) {
  if (!contains(key)) return false;
  known_.push_back(key);
  return true;
}

const nlohmann::json& JsonObject::get(const std::string& key) {
  if (!contains(key)) fail(key, "missing required field");
  known_.push_back(key);
  return j_.at(key);
}

const nlohmann::json* JsonObject::raw(const std::string& key) {
  if (!contains(key)) return nullptr;
  known_.push_back(key);
  return &j_.at(key);
}

double JsonObject::check_range(const std::string& key, double v, std::optional<double> min,
                               std::optional<double> max) const {
  if (!std::isfinite(v)) fail(key, "must be a finite number");
  if (min && v < *min) {
    std::ostringstream os;
    os << "must be >= " << *min << " (got " << v << ")";
    fail(key, os.str());
  }
  if (max && v > *max) {
    std::ostringstream os;
    os << "must be <= " << *max << " (got " << v << ")";
    fail(key, os.str());
  }
  return v;
}

double JsonObject::number(const std::string& key, std::optional<double> min,
                          std::optional<double> max) {
  const auto& v = get(key);
  if (!v.is_number()) fail(key, "expected a number");
  return check_range(key, v.get<double>(), min, max);
}

double JsonObject::number_or(const std::string& key, double def, std::optional<double> min,
                             std::optional<double> max) {
  if (!contains(key)) return def;
  return number(key, min, max);
}

long JsonObject::integer(const std::string& key, std::optional<long> min, std::optional<long> max) {
  const auto& v = get(key);
  if (!v.is_number_integer()) fail(key, "expected an integer");
  const long x = v.get<long>();
  if (min && x < *min) fail(key, "must be >= " + std::to_string(*min) + " (got " + std::to_string(x) + ")");
  if (max && x > *max) fail(key, "must be <= " + std::to_string(*max) + " (got " + std::to_string(x) + ")");
  return x;
}

long JsonObject::integer_or(const std::string& key, long def, std::optional<long> min,
                            std::optional<long> max) {
  if (!contains(key)) return def;
  return integer(key, min, max);
}

bool JsonObject::boolean_or(const std::string& key, bool def) {
  if (!contains(key)) return def;
  const auto& v = get(key);
  if (!v.is_boolean()) fail(key, "expected true or false");
  return v.get<bool>();
}

std::string JsonObject::string(const std::string& key) {
  const auto& v = get(key);
  if (!v.is_string()) fail(key, "expected a string");
  return v.get<std::string>();
}

std::string JsonObject::string_or(const std::string& key, const std::string& def,
                                  const std::vector<std::string>& allowed) {
  const std::string s = contains(key) ? string(key) : def;
  if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), s) == allowed.end()) {
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    fail(key, "must be one of " + list + " (got \"" + s + "\")");
  }
  return s;
}

std::array<double, 3> JsonObject::triple_or(const std::string& key, const std::array<double, 3>& def,
                                            std::optional<double> min, const std::string& axes) {
  const nlohmann::json* v = raw(key);
  if (v == nullptr) return def;
  std::array<double, 3> out{};
  if (v->is_number()) {
    out.fill(v->get<double>());
  } else if (v->is_array()) {
    const std::vector<double> a = numbers(key, 3);
    out = {a[0], a[1], a[2]};
  } else {
    fail(key, "expected a number or an array [" + axes + "]");
  }
  for (double x : out) {
    if (!std::isfinite(x)) fail(key, "must be finite");
    if (min && x < *min) fail(key, "must be >= " + std::to_string(*min));
  }
  return out;
}

std::vector<double> JsonObject::number_list(const std::string& key, std::size_t min_len) {
  const auto& v = get(key);
  if (!v.is_array()) fail(key, "expected an array of numbers");
  if (v.size() < min_len) fail(key, "expected at least " + std::to_string(min_len) + " numbers");
  std::vector<double> out;
  out.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string k = key + "[" + std::to_string(i) + "]";
    if (!v[i].is_number()) fail(k, "expected a number");
    out.push_back(check_range(k, v[i].get<double>(), {}, {}));
  }
  return out;
}

std::vector<double> JsonObject::numbers(const std::string& key, std::size_t n) {
  auto out = number_list(key, 0);
  if (out.size() != n) fail(key, "expected exactly " + std::to_string(n) + " numbers");
  return out;
}

std::vector<double> JsonObject::numbers_or(const std::string& key, std::vector<double> def) {
  if (!contains(key)) return def;
  return numbers(key, def.size());
}

JsonObject JsonObject::object(const std::string& key) {
  const auto& v = get(key);
  return JsonObject(v, path_of(key));
}

std::vector<JsonObject> JsonObject::objects(const std::string& key) {
  const auto& v = get(key);
  if (!v.is_array()) fail(key, "expected an array of objects");
  std::vector<JsonObject> out;
  for (std::size_t i = 0; i < v.size(); ++i)
    out.emplace_back(v[i], path_of(key) + "[" + std::to_string(i) + "]");
  return out;
}

namespace {

/// Optimal-string-alignment distance (Levenshtein with adjacent
/// transpositions, Damerau 1964): the edits a misspelt key is made of.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

/// The asked-for key nearest to `key`, when it is near enough to be a
/// misspelling: at most a third of the key's length in edits (at least one).
std::string nearest_key(const std::string& key, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(1, key.size() / 3) + 1;
  for (const std::string& c : candidates) {
    const std::size_t dist = edit_distance(key, c);
    if (dist < best_d) best_d = dist, best = c;
  }
  return best;
}

}  // namespace

void JsonObject::finish() const {
  for (auto it = j_.begin(); it != j_.end(); ++it) {
    if (std::find(known_.begin(), known_.end(), it.key()) != known_.end()) continue;
    const std::string near = nearest_key(it.key(), asked_);
    throw InputError(path_of(it.key()),
                     near.empty() ? "unknown field" : "unknown field (did you mean \"" + near + "\"?)");
  }
}

nlohmann::json read_json_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_json_text(ss.str(), path);
}

}  // namespace strapgrav
