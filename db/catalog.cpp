#include "db/catalog.hpp"

#include <sstream>

namespace strapgrav::db {

namespace {

std::string iso(const std::string& col) {
  return "to_char(" + col + " AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS\"Z\"')";
}

std::array<double, 3> parse_array3(const std::string& text) {
  // PostgreSQL array text: {x,y,z}
  std::array<double, 3> a{};
  std::string t = text;
  for (char& ch : t)
    if (ch == '{' || ch == '}' || ch == ',') ch = ' ';
  std::istringstream in(t);
  for (double& v : a) in >> v;
  return a;
}

std::string array3(const std::array<double, 3>& a) {
  std::ostringstream o;
  o.precision(17);
  o << '{' << a[0] << ',' << a[1] << ',' << a[2] << '}';
  return o.str();
}

Campaign read_campaign(const Result& r, int i) {
  Campaign k;
  k.id = r.int64(i, 0);
  k.org = r.text(i, 1);
  k.name = r.text(i, 2);
  k.imu_model = r.text(i, 3);
  k.imu_serial = r.text(i, 4);
  k.lever_arm_m = parse_array3(r.text(i, 5));
  k.created_at = r.text(i, 6);
  return k;
}

Flight read_flight(const Result& r, int i) {
  Flight f;
  f.id = r.int64(i, 0);
  f.campaign_id = r.int64(i, 1);
  f.org = r.text(i, 2);
  f.name = r.text(i, 3);
  f.date = r.text(i, 4);
  f.reference_json = r.text(i, 5);
  f.created_at = r.text(i, 6);
  f.gnss_format_json = r.text(i, 7);
  return f;
}

std::string campaign_select() {
  return "SELECT id, org, name, imu_model, imu_serial, lever_arm_m::text, " + iso("created_at") +
         " FROM campaigns";
}

std::string flight_select() {
  return "SELECT f.id, f.campaign_id, c.org, f.name, to_char(f.flight_date, 'YYYY-MM-DD'),"
         " f.reference::text, " + iso("f.created_at") + ", f.gnss_format::text" +
         " FROM flights f JOIN campaigns c ON c.id = f.campaign_id";
}

}  // namespace

std::int64_t create_campaign(Connection& c, const Campaign& k) {
  return c
      .exec("INSERT INTO campaigns (org, name, imu_model, imu_serial, lever_arm_m)"
            " VALUES ($1, $2, $3, $4, $5::float8[]) RETURNING id",
            Params().text(k.org).text(k.name).text(k.imu_model).text(k.imu_serial).text(
                array3(k.lever_arm_m)))
      .int64(0, 0);
}

std::optional<Campaign> get_campaign(Connection& c, std::int64_t id) {
  Result r = c.exec(campaign_select() + " WHERE id = $1", Params().int64(id));
  if (r.rows() == 0) return std::nullopt;
  return read_campaign(r, 0);
}

std::vector<Campaign> list_campaigns(Connection& c, const std::optional<std::string>& org) {
  Result r = org ? c.exec(campaign_select() + " WHERE org = $1 ORDER BY id", Params().text(*org))
                 : c.exec(campaign_select() + " ORDER BY id");
  std::vector<Campaign> out;
  for (int i = 0; i < r.rows(); ++i) out.push_back(read_campaign(r, i));
  return out;
}

std::int64_t create_flight(Connection& c, const Flight& f) {
  return c
      .exec("INSERT INTO flights (campaign_id, name, flight_date, reference, gnss_format)"
            " VALUES ($1, $2, $3::date, $4::jsonb, $5::jsonb) RETURNING id",
            Params().int64(f.campaign_id).text(f.name).text(f.date).text(f.reference_json).text(
                f.gnss_format_json))
      .int64(0, 0);
}

std::optional<Flight> get_flight(Connection& c, std::int64_t id) {
  Result r = c.exec(flight_select() + " WHERE f.id = $1", Params().int64(id));
  if (r.rows() == 0) return std::nullopt;
  return read_flight(r, 0);
}

std::vector<Flight> list_flights(Connection& c, std::int64_t campaign_id) {
  Result r = c.exec(flight_select() + " WHERE f.campaign_id = $1 ORDER BY f.flight_date, f.id",
                    Params().int64(campaign_id));
  std::vector<Flight> out;
  for (int i = 0; i < r.rows(); ++i) out.push_back(read_flight(r, i));
  return out;
}

std::int64_t create_calibration(Connection& c, const Calibration& k) {
  return c
      .exec("INSERT INTO calibrations (org, method, imu_serial, document)"
            " VALUES ($1, $2, $3, $4::jsonb) RETURNING id",
            Params().text(k.org).text(k.method).text(k.imu_serial).text(k.document_json))
      .int64(0, 0);
}

std::optional<Calibration> get_calibration(Connection& c, std::int64_t id) {
  Result r = c.exec("SELECT id, org, method, imu_serial, document::text, " + iso("created_at") +
                        " FROM calibrations WHERE id = $1",
                    Params().int64(id));
  if (r.rows() == 0) return std::nullopt;
  return Calibration{r.int64(0, 0), r.text(0, 1), r.text(0, 2),
                     r.text(0, 3),  r.text(0, 4), r.text(0, 5)};
}

}  // namespace strapgrav::db
