/**
 * @file fuzz_documents.hpp
 * @brief The check shared by the JSON document fuzz targets (processing
 *        config, scenarios, calibration): text → strict parser → the
 *        document's reader, and, for a document accepted, the two ways it
 *        comes back:
 *  - as stored: the service keeps the accepted JSON as `dump()` text and a
 *    worker reads that text again (api/routes_jobs.cpp, routes_calibrations.cpp),
 *    so the dump must be accepted too;
 *  - as written: `to_json()` of what was read (what `simulate`, `calibrate`
 *    and the products write) must be read again, and give the same JSON
 *    (numbers to 1e-12 relative: units are converted on the way).
 */
#pragma once

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/formats/json_text.hpp"
#include "fuzz_support.hpp"

namespace strapgrav::fuzz {

/// True when `a` and `b` are the same JSON, numbers within 1e-12 relative (both NaN counts as equal).
inline bool json_near(const nlohmann::json& a, const nlohmann::json& b) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    if (std::isnan(x) || std::isnan(y)) return std::isnan(x) && std::isnan(y);
    return x == y || std::abs(x - y) <= 1e-12 * std::max(std::abs(x), std::abs(y));
  }
  if (a.type() != b.type()) return false;
  if (a.is_object()) {
    if (a.size() != b.size()) return false;
    for (auto it = a.begin(); it != a.end(); ++it)
      if (!b.contains(it.key()) || !json_near(it.value(), b.at(it.key()))) return false;
    return true;
  }
  if (a.is_array()) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (!json_near(a[i], b[i])) return false;
    return true;
  }
  return a == b;
}

/**
 * @brief Parses `text` strictly and reads it with `read` (json → T); for an
 *        accepted document checks the stored and the written round trips.
 *        Aborts on any exception but InputError and on a failed round trip.
 * @return true when the document was accepted
 */
template <class T, class Read>
bool check_document(const std::string& text, const char* what, Read read) {
  nlohmann::json j;
  if (!fuzz_expect("parse_json_text", [&] { j = parse_json_text(text, what); })) return false;
  T doc{};
  if (!fuzz_expect(what, [&] { doc = read(j); })) return false;
  // As stored: the dump of the accepted JSON.
  const bool stored = fuzz_expect(what, [&] { (void)read(parse_json_text(j.dump(), what)); });
  fuzz_require(stored, std::string(what) + ": the dump of an accepted document is refused");
  // As written: to_json of what was read.
  std::string written;
  fuzz_expect(what, [&] { written = to_json(doc).dump(); });
  fuzz_require(!written.empty(), std::string(what) + ": to_json of an accepted document fails");
  T again{};
  const bool reread = fuzz_expect(what, [&] { again = read(parse_json_text(written, what)); });
  fuzz_require(reread, std::string(what) + ": what to_json writes is refused: " + written);
  fuzz_require(json_near(to_json(again), nlohmann::json::parse(written)),
               std::string(what) + ": to_json does not round-trip: " + written);
  return true;
}

}  // namespace strapgrav::fuzz
