/**
 * @file web_assets.hpp
 * @brief The dashboard's files, embedded into the binary at build time
 *        (web/embed_assets.cmake generates their table from web/src and
 *        web/node_modules), with content type and ETag.
 */
#pragma once

#include <span>
#include <string_view>

namespace strapgrav::web {

/// One embedded file.
struct Asset {
  std::string_view name;          ///< file name, as in /static/BUNDLE/NAME
  std::string_view content_type;  ///< Content-Type header value
  std::string_view etag;          ///< strong ETag: the quoted SHA-256 of the content
  std::string_view body;          ///< the content
};

/// Every file served under /static/BUNDLE/ (scripts, styles, libraries).
std::span<const Asset> assets() noexcept;
/// index.html, with its asset URLs pointing at /static/BUNDLE/.
const Asset& index_page() noexcept;
/// The bundle id: 16 hex digits of the SHA-256 over every asset's hash (new with any change).
std::string_view bundle_id() noexcept;
/// The asset called `name`, or nullptr.
const Asset* find_asset(std::string_view name) noexcept;

}  // namespace strapgrav::web
