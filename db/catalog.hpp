/**
 * @file catalog.hpp
 * @brief Campaigns, flights and calibration documents.
 *
 * Every row carries (directly or through its campaign) the organization that
 * owns it; access checks are the caller's (api/), these functions only store.
 */
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "db/connection.hpp"

namespace strapgrav::db {

/// A survey campaign: one IMU installation, many flights.
struct Campaign {
  std::int64_t id = 0;                  ///< id
  std::string org;                      ///< owning organization
  std::string name;                     ///< campaign name
  std::string imu_model;                ///< IMU model
  std::string imu_serial;               ///< IMU serial number
  std::array<double, 3> lever_arm_m{};  ///< IMU → GNSS antenna, body FRD [m]
  std::string created_at;               ///< ISO 8601
};

/// A flight of a campaign.
struct Flight {
  std::int64_t id = 0;           ///< id
  std::int64_t campaign_id = 0;  ///< campaign
  std::string org;               ///< organization of the campaign
  std::string name;              ///< flight name
  std::string date;              ///< YYYY-MM-DD
  std::string reference_json;    ///< parking-position reference gravity (JSON array)
  /// How the flight's GNSS CSV export names its columns and separates its
  /// fields (JSON object {"columns", "delimiter"} as the processing config's
  /// "gnss" has them; "{}": gnss.csv or a format found by its content).
  std::string gnss_format_json = "{}";
  std::string created_at;        ///< ISO 8601
};

/// A calibration document (JSON of the engine's calibration format).
struct Calibration {
  std::int64_t id = 0;         ///< id
  std::string org;             ///< owning organization
  std::string method;          ///< bsc | bssc | thermal | lut | …
  std::string imu_serial;      ///< IMU it belongs to
  std::string document_json;   ///< the document
  std::string created_at;      ///< ISO 8601
};

/// Inserts a campaign (id and created_at ignored); returns its id.
std::int64_t create_campaign(Connection& c, const Campaign& k);
/// A campaign by id.
std::optional<Campaign> get_campaign(Connection& c, std::int64_t id);
/// Campaigns of one organization, or of all when `org` is empty.
std::vector<Campaign> list_campaigns(Connection& c, const std::optional<std::string>& org);

/// Inserts a flight (id, org and created_at ignored); returns its id.
std::int64_t create_flight(Connection& c, const Flight& f);
/// A flight by id (with its campaign's organization).
std::optional<Flight> get_flight(Connection& c, std::int64_t id);
/// Flights of a campaign, by date.
std::vector<Flight> list_flights(Connection& c, std::int64_t campaign_id);

/// Inserts a calibration document; returns its id.
std::int64_t create_calibration(Connection& c, const Calibration& k);
/// A calibration by id.
std::optional<Calibration> get_calibration(Connection& c, std::int64_t id);

}  // namespace strapgrav::db
