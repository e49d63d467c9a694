// Look-up in the generated asset table (web_assets.cpp in the build tree).
#include "web/web_assets.hpp"

namespace strapgrav::web {

const Asset* find_asset(std::string_view name) noexcept {
  for (const Asset& a : assets())
    if (a.name == name) return &a;
  return nullptr;
}

}  // namespace strapgrav::web
