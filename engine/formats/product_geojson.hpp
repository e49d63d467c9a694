/**
 * @file product_geojson.hpp
 * @brief The gravity product as a GeoJSON FeatureCollection (RFC 7946;
 *        DESIGN.md "Products"; `strapgrav export --format geojson`).
 *
 * One Feature per line (a run of consecutive rows with one line id; rows
 * off the lines are left out), its geometry a LineString of [lon, lat, h]
 * positions (RFC 7946 §3.1.1: longitude first, WGS84 degrees, height in m
 * above the ellipsoid; rows without a finite position are left out, and a
 * line with fewer than two positions gets a null geometry, §3.2, since a
 * LineString needs two, §3.1.4). Its properties: the line id, its kind
 * (line or tie: id starting with T), the flight, the line's statistics and,
 * per vertex (a position holds only coordinates, §3.1.1), the arrays
 * time_s and dgd_mgal (null where the product has no value).
 *
 * The statistics are lines.json's entry of the line when the product has
 * one (the product of `process`); a product without lines.json (e.g. the
 * adjusted products of `crossovers`, whose δg_D differs from the
 * lines.json of the flight) gets them computed from its own rows with the
 * definitions of lines.json (means and RMS over the rows with a value),
 * without heading, and `"statistics_source"` says which.
 *
 * The product's metadata (product_metadata.hpp) is a foreign member
 * `"strapgrav"` of the FeatureCollection (RFC 7946 §6.1): it describes the
 * collection as a whole (software, filter, datum, inputs), so repeating it
 * in every Feature would only multiply it, and GIS readers that do not know
 * the member ignore it rather than showing it as an attribute column.
 */
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/formats/gravity_csv.hpp"
#include "engine/formats/product_metadata.hpp"

namespace strapgrav {

/**
 * @brief The FeatureCollection of the product.
 * @param rows       gravity.csv's rows (time order)
 * @param meta       the product's metadata
 * @param flight     the flight's name (the product directory)
 * @param lines_json the product's lines.json document, or null when it has none
 */
[[nodiscard]] nlohmann::json product_geojson(const std::vector<ProductRow>& rows, const ProductMetadata& meta,
                                             const std::string& flight, const nlohmann::json& lines_json);

}  // namespace strapgrav
