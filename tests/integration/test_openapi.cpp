// api/openapi.yaml must describe exactly the routes of the router, with the
// statuses the access rules imply (401 for authenticated routes, 403 for
// routes a viewer may not call).
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>

#include "api/service.hpp"
#include "db/pool.hpp"

using namespace strapgrav;

namespace {

struct Operation {
  std::set<std::string> statuses;
};

/// Reads paths → methods → response statuses from our OpenAPI layout
/// (2-space paths, 4-space methods, 8-space status keys).
std::map<std::string, Operation> read_spec(const std::string& file) {
  std::ifstream in(file);
  EXPECT_TRUE(in) << file;
  std::map<std::string, Operation> ops;
  bool in_paths = false;
  std::string path, method;
  bool in_responses = false;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::size_t indent = line.find_first_not_of(' ');
    if (indent == std::string::npos) continue;
    std::string text = line.substr(indent);
    if (indent == 0) {
      in_paths = text == "paths:";
      continue;
    }
    if (!in_paths) continue;
    if (indent == 2 && text.front() == '/' && text.back() == ':') {
      path = text.substr(0, text.size() - 1);
      method.clear();
    } else if (indent == 4) {
      static const std::set<std::string> methods = {"get:", "put:", "post:", "delete:", "patch:"};
      method.clear();
      in_responses = false;
      if (methods.count(text)) {
        method = text.substr(0, text.size() - 1);
        for (char& ch : method) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
        ops[method + " " + path];
      }
    } else if (indent == 6 && !method.empty()) {
      in_responses = text == "responses:";
    } else if (indent == 8 && in_responses && !method.empty() && text.size() > 5 && text[0] == '"') {
      ops[method + " " + path].statuses.insert(text.substr(1, 3));
    }
  }
  return ops;
}

}  // namespace

TEST(OpenApi, DescribesEveryRouteOfTheRouterAndNothingElse) {
  db::Pool pool("host=/nonexistent", 1);  // never connected: only the route table is used
  api::Service service(pool);
  auto spec = read_spec(std::string(STRAPGRAV_SOURCE_DIR) + "/api/openapi.yaml");
  std::set<std::string> routes;
  for (const api::Route& r : service.router().routes()) {
    const std::string key = r.method + " " + r.pattern;
    routes.insert(key);
    ASSERT_TRUE(spec.count(key)) << key << " is routed but missing from api/openapi.yaml";
    const auto& st = spec[key].statuses;
    bool has_2xx = false;
    for (const auto& s : st) has_2xx = has_2xx || s[0] == '2';
    EXPECT_TRUE(has_2xx) << key << ": no success response documented";
    if (r.access != api::Access::Public) {
      EXPECT_TRUE(st.count("401")) << key << ": 401 not documented";
    }
    if (r.access == api::Access::Write || r.access == api::Access::Admin) {
      EXPECT_TRUE(st.count("403")) << key << ": 403 not documented";
    }
    if (r.pattern.find('{') != std::string::npos) {
      EXPECT_TRUE(st.count("404")) << key << ": 404 not documented";
    }
    if (r.body == api::BodyKind::Json) {
      EXPECT_TRUE(st.count("400")) << key << ": 400 not documented";
    }
    if (r.body == api::BodyKind::Stream) {
      for (const char* s : {"409", "411", "413", "422"}) EXPECT_TRUE(st.count(s)) << key << ": " << s;
    }
  }
  EXPECT_GE(routes.size(), 20u);
  EXPECT_EQ(spec.size(), routes.size());
  for (const auto& [key, _] : spec)
    EXPECT_TRUE(routes.count(key)) << key << " is in api/openapi.yaml but not routed";
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
