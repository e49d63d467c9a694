/**
 * @file fuzz_router.cpp
 * @brief libFuzzer target: the API's routing of a request (api/router.hpp)
 *        with the service's own route table: the target's percent-decoding
 *        and query split (parse_target), the match of method and path
 *        (404 / 405), and the id parameters every handler reads first
 *        (detail::id_param).
 *
 * Input: the method, a newline, the target (as a request line carries
 * them). Expected outcomes: a route, or an ApiError of 400 (bad escape),
 * 404 or 405; anything else is a finding. A route matched must be the
 * request's method (HEAD: GET's) and its parameters non-empty single
 * segments. The service is built on a pool that is never used: routing
 * touches no database (api/service.hpp).
 */
#include <cstddef>
#include <cstdint>
#include <string>

#include "api/detail/route_helpers.hpp"
#include "api/service.hpp"
#include "db/pool.hpp"
#include "fuzz_support.hpp"

namespace {

using namespace strapgrav;
using namespace strapgrav::fuzz;

/// Runs `f`; true when it returned, false on an ApiError whose status is in `allowed`; aborts otherwise.
template <class F>
bool api_expect(const char* what, std::initializer_list<int> allowed, F&& f) {
  try {
    f();
    return true;
  } catch (const api::ApiError& e) {
    for (int s : allowed)
      if (e.status() == s) return false;
    fuzz_require(false, std::string(what) + ": unexpected status " + std::to_string(e.status()) + ": " + e.what());
  }
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static db::Pool pool("", 1);
  static const api::Service service(pool);
  const std::string bytes = fuzz_bytes(data, size);
  const std::size_t nl = bytes.find('\n');
  if (nl == std::string::npos) return 0;
  api::Request r;
  r.method = bytes.substr(0, nl);
  r.target = bytes.substr(nl + 1);
  try {
    if (!api_expect("parse_target", {400}, [&] { api::parse_target(r.target, r.path, r.query); })) return 0;
    const api::Route* route = nullptr;
    if (!api_expect("route", {404, 405}, [&] { route = &service.route(r); })) return 0;
    fuzz_require(route->method == r.method || (r.method == "HEAD" && route->method == "GET"),
                 "matched a route of another method");
    for (const auto& param : r.params) {
      const std::string& name = param.first;
      const std::string& value = param.second;
      fuzz_require(route->pattern.find("{" + name + "}") != std::string::npos, "a parameter the pattern lacks");
      fuzz_require(!value.empty() && value.find('/') == std::string::npos, "a parameter that is not one segment");
      if (name.size() == 3 && name.substr(1) == "id")
        (void)api_expect("id_param", {404}, [&] { (void)api::detail::id_param(r, name, "resource"); });
    }
  } catch (const std::exception& e) {
    fuzz_require(false, std::string("routing threw ") + typeid(e).name() + ": " + e.what());
  }
  return 0;
}
