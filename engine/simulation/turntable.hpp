/**
 * @file turntable.hpp
 * @brief Geometry of the 2-axis turntable of the laboratory simulator and
 *        the pose sequences it runs (the pose sets of PoseSequenceSpec).
 *
 * Geometry. The table has a horizontal outer axis pointing at the azimuth
 * α_T (clockwise from north) and an inner axis, perpendicular to it, carried
 * by the outer frame; with outer angle a and inner angle b the IMU attitude is
 *
 *   C_b^n = R_z(α_T) · R_x(a) · R_y(b)          (IMU body FRD mounted on the inner axis)
 *
 * (R_x, R_y, R_z: right-handed elementary rotations). The IMU reference point
 * is at the intersection of the two axes, so the table motion adds no
 * translational acceleration. Any gravity direction in the body can be
 * reached: for the body-frame gravity direction d (unit vector, "d points
 * down"), a = asin(d_y), b = atan2(−d_x, d_z). Roll and pitch (Z-Y-X Euler
 * angles of C_b^n) follow from d alone; the yaw does not, and a 2-axis table
 * imposes it: a pose at roll φ and pitch θ has d = (−sin θ, sin φ cos θ,
 * cos φ cos θ) and a yaw that changes with (φ, θ) (written to poses.csv).
 */
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "engine/calibration/pose_log.hpp"
#include "engine/simulation/lab_scenario.hpp"

namespace strapgrav {

/// The body-frame gravity direction d of a table pose (unit, points down).
[[nodiscard]] Eigen::Vector3d table_down_direction(double outer_rad, double inner_rad);
/// C_b^n of a table pose (table azimuth in rad).
[[nodiscard]] Eigen::Matrix3d table_attitude(double azimuth_rad, double outer_rad, double inner_rad);
/// Table angles (a, b) that put the body direction d (unit) down, a ∈ [−π/2, π/2].
[[nodiscard]] std::array<double, 2> table_angles_for_down(const Eigen::Vector3d& d);
/// The pose sequence of the scenario (the selected sets, in order).
[[nodiscard]] std::vector<LabPose> lab_pose_sequence(const PoseSequenceSpec& p);

}  // namespace strapgrav
