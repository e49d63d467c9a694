/**
 * @file pose_log.hpp
 * @brief The pose log of a laboratory calibration session (poses.csv): one
 *        row per static hold of the turntable, in time order. The lab
 *        simulator writes it, the look-up-table calibration reads it.
 *
 * Columns:
 *   index,set,label,temp_index,repetition,t_start_s,t_end_s,outer_deg,inner_deg,
 *   roll_deg,pitch_deg,yaw_deg,oven_c,sensor_start_c,sensor_end_c,
 *   fx_mps2,fy_mps2,fz_mps2,wx_radps,wy_radps,wz_radps
 * The hold covers the IMU samples with t_start_s < time_s <= t_end_s. set is
 * "settle" for the holds at the home pose while the oven changes temperature
 * (repetition −1). fx..wz are the TRUE static specific force and angular rate
 * (with the deflection of the vertical): validation data, which no calibrator
 * reads (they know the table angles and the scalar gravity only).
 */
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace strapgrav {

/// One table pose of the sequence (table angles).
struct LabPose {
  std::string set;        ///< pose set: "level", "faces", "edges", "corners", "grid", "custom"
  std::string label;      ///< e.g. "down:+x-y", "r=-45,p=15"
  double outer_rad = 0.0; ///< outer axis angle a
  double inner_rad = 0.0; ///< inner axis angle b
};

/// One static hold of the session, as written to poses.csv.
struct LabHold {
  int index = 0;           ///< running number of the hold
  LabPose pose;            ///< the pose (set "settle" for the temperature-change holds)
  int temp_index = 0;      ///< index into the oven set points
  int repetition = 0;      ///< run of the sequence at that temperature (−1 for settle holds)
  double t_start_s = 0.0;  ///< GPS time at the start of the hold (end of the move)
  double t_end_s = 0.0;    ///< GPS time at its end
  double oven_c = 0.0;     ///< oven set point, °C
  double sensor_start_c = 0.0;  ///< sensor temperature at the start, °C
  double sensor_end_c = 0.0;    ///< sensor temperature at the end, °C
  Eigen::Vector3d euler_rad = Eigen::Vector3d::Zero();  ///< roll, pitch, yaw of C_b^n
  Eigen::Vector3d f_true_mps2 = Eigen::Vector3d::Zero();    ///< true f^b (with the deflection)
  Eigen::Vector3d w_true_radps = Eigen::Vector3d::Zero();   ///< true ω_ib^b
};

/// Writes the pose log (poses.csv; columns in the file comment).
void write_lab_poses_csv(const std::vector<LabHold>& holds, const std::string& path);

/// Reads a poses.csv written by write_lab_poses_csv (true f and ω included).
[[nodiscard]] std::vector<LabHold> read_lab_poses_csv(const std::string& path);

}  // namespace strapgrav
