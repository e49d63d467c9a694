#include "api/router.hpp"

namespace strapgrav::api {

namespace {

std::vector<std::string> segments(const std::string& path) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '/') {
      ++i;
      continue;
    }
    std::size_t j = path.find('/', i);
    if (j == std::string::npos) j = path.size();
    out.push_back(path.substr(i, j - i));
    i = j;
  }
  return out;
}

std::string decode(const std::string& s, bool plus_is_space) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    char ch = s[i];
    if (ch == '%') {
      auto hexval = [](char h) -> int {
        if (h >= '0' && h <= '9') return h - '0';
        if (h >= 'a' && h <= 'f') return h - 'a' + 10;
        if (h >= 'A' && h <= 'F') return h - 'A' + 10;
        return -1;
      };
      int hi = i + 1 < s.size() ? hexval(s[i + 1]) : -1;
      int lo = i + 2 < s.size() ? hexval(s[i + 2]) : -1;
      if (hi < 0 || lo < 0)
        throw ApiError(400, "bad_request", "malformed percent-escape in the request target");
      out += static_cast<char>(hi * 16 + lo);
      i += 2;
    } else if (ch == '+' && plus_is_space) {
      out += ' ';
    } else {
      out += ch;
    }
  }
  return out;
}

}  // namespace

void parse_target(const std::string& target, std::string& path,
                  std::map<std::string, std::string>& query) {
  auto q = target.find('?');
  path = decode(target.substr(0, q), false);
  query.clear();
  if (q == std::string::npos) return;
  std::string qs = target.substr(q + 1);
  std::size_t i = 0;
  while (i <= qs.size()) {
    std::size_t j = qs.find('&', i);
    if (j == std::string::npos) j = qs.size();
    std::string kv = qs.substr(i, j - i);
    if (!kv.empty()) {
      auto eq = kv.find('=');
      std::string k = decode(kv.substr(0, eq), true);
      std::string v = eq == std::string::npos ? "" : decode(kv.substr(eq + 1), true);
      query[k] = v;
    }
    i = j + 1;
  }
}

void Router::add(Route r) { routes_.push_back(std::move(r)); }

bool Router::match_pattern(const std::string& pattern, const std::string& path,
                           std::map<std::string, std::string>& params) {
  auto ps = segments(pattern);
  auto xs = segments(path);
  if (ps.size() != xs.size()) return false;
  std::map<std::string, std::string> found;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const std::string& p = ps[i];
    if (p.size() > 2 && p.front() == '{' && p.back() == '}') {
      if (xs[i].empty()) return false;
      found[p.substr(1, p.size() - 2)] = xs[i];
    } else if (p != xs[i]) {
      return false;
    }
  }
  params = std::move(found);
  return true;
}

const Route& Router::match(Request& request) const {
  bool path_seen = false;
  std::string allowed;
  for (const Route& r : routes_) {
    std::map<std::string, std::string> params;
    if (!match_pattern(r.pattern, request.path, params)) continue;
    path_seen = true;
    if (r.method == request.method || (request.method == "HEAD" && r.method == "GET")) {
      request.params = std::move(params);
      return r;
    }
    allowed += (allowed.empty() ? "" : ", ") + r.method;
  }
  if (path_seen)
    throw ApiError(405, "method_not_allowed",
                   request.method + " is not allowed on " + request.path + " (allowed: " + allowed + ")");
  throw ApiError(404, "not_found", "no route for " + request.path);
}

}  // namespace strapgrav::api
