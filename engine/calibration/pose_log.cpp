// The pose log of a laboratory session (see pose_log.hpp).
#include "engine/calibration/pose_log.hpp"

#include "engine/core/units.hpp"
#include "engine/formats/csv.hpp"

namespace strapgrav {

namespace {
const std::vector<std::string> kPoseColumns{
    "index",    "set",       "label",   "temp_index", "repetition",     "t_start_s",    "t_end_s",
    "outer_deg", "inner_deg", "roll_deg", "pitch_deg", "yaw_deg",       "oven_c",       "sensor_start_c",
    "sensor_end_c", "fx_mps2", "fy_mps2", "fz_mps2",   "wx_radps",       "wy_radps",     "wz_radps"};

}  // namespace

void write_lab_poses_csv(const std::vector<LabHold>& holds, const std::string& path) {
  CsvWriter w(path, kPoseColumns);
  for (const LabHold& h : holds) {
    w.num(h.index);
    w.text(h.pose.set);
    w.text(h.pose.label);
    w.num(h.temp_index);
    w.num(h.repetition);
    w.num(h.t_start_s);
    w.num(h.t_end_s);
    w.num(h.pose.outer_rad / kDeg_rad);
    w.num(h.pose.inner_rad / kDeg_rad);
    for (int i = 0; i < 3; ++i) w.num(h.euler_rad[i] / kDeg_rad);
    w.num(h.oven_c);
    w.num(h.sensor_start_c);
    w.num(h.sensor_end_c);
    for (int i = 0; i < 3; ++i) w.num(h.f_true_mps2[i]);
    for (int i = 0; i < 3; ++i) w.num(h.w_true_radps[i]);
    w.end_row();
  }
  w.close();
}

std::vector<LabHold> read_lab_poses_csv(const std::string& path) {
  CsvReader r(path, kPoseColumns);
  std::vector<LabHold> out;
  while (r.next()) {
    LabHold h;
    h.index = static_cast<int>(r.value(0));
    h.pose.set = std::string(r.text(1));
    h.pose.label = std::string(r.text(2));
    h.temp_index = static_cast<int>(r.value(3));
    h.repetition = static_cast<int>(r.value(4));
    h.t_start_s = r.value(5);
    h.t_end_s = r.value(6);
    if (!(h.t_end_s > h.t_start_s)) r.fail("t_end_s must be after t_start_s");
    if (!out.empty() && h.t_start_s < out.back().t_end_s) r.fail("holds overlap or are not in time order");
    h.pose.outer_rad = r.value(7) * kDeg_rad;
    h.pose.inner_rad = r.value(8) * kDeg_rad;
    h.euler_rad = Eigen::Vector3d(r.value(9), r.value(10), r.value(11)) * kDeg_rad;
    h.oven_c = r.value(12);
    h.sensor_start_c = r.value(13);
    h.sensor_end_c = r.value(14);
    h.f_true_mps2 = Eigen::Vector3d(r.value(15), r.value(16), r.value(17));
    h.w_true_radps = Eigen::Vector3d(r.value(18), r.value(19), r.value(20));
    out.push_back(h);
  }
  return out;
}

}  // namespace strapgrav
