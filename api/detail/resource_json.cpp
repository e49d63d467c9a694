#include "api/detail/resource_json.hpp"

#include <optional>

#include "db/results.hpp"
#include "db/uploads.hpp"

namespace strapgrav::api::detail {

using nlohmann::json;

namespace {

json opt(const std::optional<std::string>& v) { return v ? json(*v) : json(nullptr); }

json upload_json(const std::optional<db::UploadInfo>& u) {
  if (!u) return nullptr;
  json j = {{"id", u->id}, {"total_bytes", u->total_bytes}, {"received_bytes", u->received_bytes},
            {"updated_at", u->updated_at}};
  if (u->sha256) j["sha256"] = *u->sha256;
  return j;
}

}  // namespace

json campaign_json(const db::Campaign& k) {
  return {{"id", k.id},
          {"org", k.org},
          {"name", k.name},
          {"imu", {{"model", k.imu_model}, {"serial", k.imu_serial}}},
          {"lever_arm_m", k.lever_arm_m},
          {"created_at", k.created_at}};
}

json upload_status(db::Connection& c, std::int64_t flight, const std::string& kind) {
  return {{"kind", kind},
          {"complete", upload_json(db::find_upload(c, flight, kind, "complete"))},
          {"partial", upload_json(db::find_upload(c, flight, kind, "partial"))}};
}

json flight_json(db::Connection& c, const db::Flight& f) {
  json j = {{"id", f.id},
            {"campaign_id", f.campaign_id},
            {"name", f.name},
            {"date", f.date},
            {"reference", json::parse(f.reference_json)},
            {"gnss", json::parse(f.gnss_format_json)},
            {"created_at", f.created_at}};
  j["uploads"] = {{"imu", upload_status(c, f.id, "imu")}, {"gnss", upload_status(c, f.id, "gnss")}};
  auto latest = db::latest_result_job(c, f.id);
  j["latest_result_job_id"] = latest ? json(*latest) : json(nullptr);
  return j;
}

json job_json(const db::JobStatus& s) {
  return {{"job_id", s.id},
          {"flight_id", s.flight_id ? json(*s.flight_id) : json(nullptr)},
          {"kind", s.kind},
          {"state", to_string(s.state)},
          {"progress", s.progress},
          {"stage", s.stage},
          {"error", opt(s.error)},
          {"attempt", s.attempt},
          {"failures", s.failures},
          {"max_attempts", s.max_attempts},
          {"cancel_requested", s.cancel_requested},
          {"created_at", s.created_at},
          {"started_at", opt(s.started_at)},
          {"finished_at", opt(s.finished_at)}};
}

}  // namespace strapgrav::api::detail
