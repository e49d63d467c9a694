// Routes of the dashboard (DESIGN.md "Dashboard", issue 15): GET / answers
// index.html and GET /static/{bundle}/{file} its scripts, styles and
// libraries, all embedded into the binary (web/web_assets.hpp). Public: the
// files carry no data; the page reads the token from the URL fragment (never
// sent to the server) and calls the /v1 routes with it.
#include "api/service.hpp"

#include "web/web_assets.hpp"

namespace strapgrav::api {

namespace {

/// The Content-Security-Policy of every dashboard file: only our own
/// scripts, styles and API (no inline script, no other host), blob: and
/// data: images for the canvas and the downloads; no framing.
constexpr const char* kPolicy =
    "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data: blob:; "
    "connect-src 'self'; object-src 'none'; base-uri 'none'; form-action 'self'; frame-ancestors 'none'";

/// True when an If-None-Match header names `etag` (a list, or "*").
bool etag_matches(const std::string& if_none_match, std::string_view etag) {
  if (if_none_match.empty()) return false;
  if (if_none_match == "*") return true;
  std::size_t i = 0;
  while (i < if_none_match.size()) {
    std::size_t j = if_none_match.find(',', i);
    if (j == std::string::npos) j = if_none_match.size();
    std::string_view tag(if_none_match.data() + i, j - i);
    while (!tag.empty() && tag.front() == ' ') tag.remove_prefix(1);
    while (!tag.empty() && tag.back() == ' ') tag.remove_suffix(1);
    if (tag.rfind("W/", 0) == 0) tag.remove_prefix(2);  // weak comparison (RFC 9110 13.1.2)
    if (tag == etag) return true;
    i = j + 1;
  }
  return false;
}

/// The answer for one embedded file: 200 with it, or 304 when the client has it.
Response file_response(const Request& r, const web::Asset& a, const char* cache_control) {
  Response out;
  out.headers = {{"ETag", std::string(a.etag)},
                 {"Cache-Control", cache_control},
                 {"Content-Security-Policy", kPolicy},
                 {"X-Content-Type-Options", "nosniff"},
                 {"Referrer-Policy", "no-referrer"}};
  out.content_type = std::string(a.content_type);
  if (etag_matches(r.header("if-none-match"), a.etag)) {
    out.status = 304;
    return out;
  }
  out.body = std::string(a.body);
  return out;
}

}  // namespace

void Service::add_dashboard_routes() {
  router_.add({"GET", "/", Access::Public, BodyKind::None, "the dashboard (HTML; sign-in through the URL fragment)",
               [](Request& r) {
                 // Revalidated on every load, so that a new binary's bundle is picked up at once.
                 return file_response(r, web::index_page(), "no-cache");
               },
               {}});
  router_.add({"GET", "/static/{bundle}/{file}", Access::Public, BodyKind::None,
               "a script, style or library of the dashboard",
               [](Request& r) {
                 const web::Asset* a = web::find_asset(r.params.at("file"));
                 if (!a) throw ApiError(404, "not_found", "no dashboard file " + r.params.at("file"));
                 // Under the current bundle's URL the content never changes; an old
                 // bundle's URL still answers (a page open across an upgrade) but is
                 // not cached, since its content is the new one.
                 const bool current = r.params.at("bundle") == web::bundle_id();
                 return file_response(r, *a, current ? "public, max-age=31536000, immutable" : "no-cache");
               },
               {}});
}

}  // namespace strapgrav::api
