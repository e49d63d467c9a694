// The dashboard's files as the route table answers them (no database, no
// browser: runs everywhere, also where chromium is absent): every embedded
// file under its bundle URL with its content type, caching and ETag, 304 on
// If-None-Match (lists and weak tags too), the policy on every answer, and
// index.html naming only files that exist.
#include <gtest/gtest.h>

#include <regex>
#include <set>

#include "api/service.hpp"
#include "web/web_assets.hpp"

using namespace strapgrav;

namespace {

/// The answer of the service to GET `target` with extra `headers` (lower-case names).
api::Response get(const api::Service& s, const std::string& target,
                  std::map<std::string, std::string> headers = {}) {
  api::Request r;
  r.method = "GET";
  r.target = target;
  r.headers = std::move(headers);
  try {
    api::parse_target(r.target, r.path, r.query);
    const api::Route& route = s.route(r);
    s.authorize(route, r);  // public: never asks the database
    return s.handle(route, r);
  } catch (const api::ApiError& e) {
    return api::error_response(e);  // as the HTTP layer answers a route that does not match
  }
}

/// A header of `r`, or "".
std::string header(const api::Response& r, const std::string& name) {
  for (const auto& [k, v] : r.headers)
    if (k == name) return v;
  return "";
}

class DashboardFiles : public ::testing::Test {
 protected:
  db::Pool pool{"host=/nonexistent", 1};  // never connected
  api::Service service{pool};
};

}  // namespace

TEST_F(DashboardFiles, IndexNamesOnlyEmbeddedFilesUnderTheCurrentBundle) {
  const api::Response page = get(service, "/");
  ASSERT_EQ(page.status, 200) << page.body;
  EXPECT_EQ(page.content_type, "text/html; charset=utf-8");
  EXPECT_EQ(header(page, "Cache-Control"), "no-cache");
  EXPECT_EQ(header(page, "ETag"), std::string(web::index_page().etag));
  const std::regex ref("(src|href)=\"/static/([0-9a-f]+)/([^\"]+)\"");
  int refs = 0;
  for (std::sregex_iterator it(page.body.begin(), page.body.end(), ref), end; it != end; ++it, ++refs) {
    EXPECT_EQ((*it)[2].str(), std::string(web::bundle_id()));
    EXPECT_NE(web::find_asset((*it)[3].str()), nullptr) << (*it)[3];
  }
  EXPECT_GE(refs, 3) << page.body;  // uPlot's CSS, ours, the entry script
  EXPECT_EQ(page.body.find("<script>"), std::string::npos) << "no inline script";
  EXPECT_EQ(page.body.find("style="), std::string::npos) << "no inline style";
}

TEST_F(DashboardFiles, EveryFileWithItsTypeCachingEtagAndPolicy) {
  const std::string bundle = "/static/" + std::string(web::bundle_id()) + "/";
  std::set<std::string> names;
  for (const web::Asset& a : web::assets()) {
    SCOPED_TRACE(std::string(a.name));
    names.insert(std::string(a.name));
    const api::Response r = get(service, bundle + std::string(a.name));
    ASSERT_EQ(r.status, 200);
    EXPECT_EQ(r.body, a.body);
    EXPECT_FALSE(r.body.empty());
    const bool js = a.name.ends_with(".js"), css = a.name.ends_with(".css");
    EXPECT_TRUE(js || css);
    EXPECT_EQ(r.content_type, js ? "text/javascript; charset=utf-8" : "text/css; charset=utf-8");
    EXPECT_EQ(header(r, "Cache-Control"), "public, max-age=31536000, immutable");
    EXPECT_EQ(header(r, "X-Content-Type-Options"), "nosniff");
    const std::string csp = header(r, "Content-Security-Policy");
    EXPECT_EQ(csp.rfind("default-src 'self';", 0), 0u) << csp;
    EXPECT_EQ(csp.find("unsafe"), std::string::npos) << csp;
    EXPECT_EQ(header(r, "ETag").size(), 66u) << "a quoted SHA-256";
    // Conditional requests: the tag alone, in a list, weak; another tag gets the file.
    const std::string tag = header(r, "ETag");
    for (const std::string& inm : {tag, "\"x\", " + tag, "W/" + tag, std::string("*")}) {
      const api::Response again = get(service, bundle + std::string(a.name), {{"if-none-match", inm}});
      EXPECT_EQ(again.status, 304) << inm;
      EXPECT_TRUE(again.body.empty());
      EXPECT_EQ(header(again, "ETag"), tag);
    }
    EXPECT_EQ(get(service, bundle + std::string(a.name), {{"if-none-match", "\"other\""}}).status, 200);
  }
  for (const char* needed : {"app.js", "uPlot.esm.js", "uPlot.min.css", "style.css"}) EXPECT_TRUE(names.count(needed)) << needed;
  // Tags differ between files (content hashes).
  EXPECT_NE(header(get(service, bundle + "app.js"), "ETag"), header(get(service, bundle + "api.js"), "ETag"));
}

TEST_F(DashboardFiles, UnknownFileIs404AndAnOldBundleIsNotCached) {
  EXPECT_EQ(get(service, "/static/" + std::string(web::bundle_id()) + "/secret.txt").status, 404);
  EXPECT_EQ(get(service, "/static/" + std::string(web::bundle_id()) + "/..%2fCMakeLists.txt").status, 404);
  const api::Response old = get(service, "/static/0123456789abcdef/app.js");
  EXPECT_EQ(old.status, 200);
  EXPECT_EQ(header(old, "Cache-Control"), "no-cache");
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
