// Turntable geometry and pose sequences (see turntable.hpp).
#include "engine/simulation/turntable.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/units.hpp"
#include "engine/simulation/detail/elementary_rotations.hpp"

namespace strapgrav {

namespace {

constexpr const char* kAxisNames[3] = {"x", "y", "z"};

/// Signed axis label of a down direction, e.g. "down:+x-y".
std::string down_label(const Eigen::Vector3d& d) {
  std::string s = "down:";
  for (int i = 0; i < 3; ++i)
    if (std::abs(d[i]) > 1e-9) s += std::string(d[i] > 0 ? "+" : "-") + kAxisNames[i];
  return s;
}

std::string number_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

LabPose pose_for_down(const std::string& set, const Eigen::Vector3d& d) {
  const auto ab = table_angles_for_down(d.normalized());
  return {set, down_label(d), ab[0], ab[1]};
}

}  // namespace

using detail::rot_x;
using detail::rot_y;
using detail::rot_z;

Eigen::Vector3d table_down_direction(double a, double b) {
  return {-std::sin(b) * std::cos(a), std::sin(a), std::cos(b) * std::cos(a)};
}

Eigen::Matrix3d table_attitude(double azimuth_rad, double a, double b) {
  return rot_z(azimuth_rad) * rot_x(a) * rot_y(b);
}

std::array<double, 2> table_angles_for_down(const Eigen::Vector3d& d) {
  const double a = std::asin(std::clamp(d.y(), -1.0, 1.0));
  const double b = (std::abs(d.x()) < 1e-15 && std::abs(d.z()) < 1e-15) ? 0.0 : std::atan2(-d.x(), d.z());
  return {a, b};
}

std::vector<LabPose> lab_pose_sequence(const PoseSequenceSpec& p) {
  std::vector<LabPose> out;
  auto faces = [&] {
    for (int i = 0; i < 3; ++i)
      for (double sgn : {1.0, -1.0}) {
        Eigen::Vector3d d = Eigen::Vector3d::Zero();
        d[i] = sgn;
        out.push_back(pose_for_down("faces", d));
      }
  };
  auto edges = [&] {
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j)
        for (double si : {1.0, -1.0})
          for (double sj : {1.0, -1.0}) {
            Eigen::Vector3d d = Eigen::Vector3d::Zero();
            d[i] = si;
            d[j] = sj;
            out.push_back(pose_for_down("edges", d));
          }
  };
  auto corners = [&] {
    for (double sx : {1.0, -1.0})
      for (double sy : {1.0, -1.0})
        for (double sz : {1.0, -1.0}) out.push_back(pose_for_down("corners", Eigen::Vector3d(sx, sy, sz)));
  };
  for (const std::string& set : p.sets) {
    if (set == "level") {
      out.push_back({"level", "upright", 0.0, 0.0});
      out.push_back({"level", "upright-turned", M_PI, M_PI});
      out.push_back({"level", "inverted-about-outer", M_PI, 0.0});
      out.push_back({"level", "inverted-about-inner", 0.0, M_PI});
    } else if (set == "faces") {
      faces();
    } else if (set == "edges") {
      edges();
    } else if (set == "corners") {
      corners();
    } else if (set == "26") {
      faces();
      edges();
      corners();
    } else if (set == "grid") {
      for (std::size_t j = 0; j < p.grid_pitch_deg.size(); ++j) {
        const double pitch = p.grid_pitch_deg[j] * kDeg_rad;
        for (std::size_t i = 0; i < p.grid_roll_deg.size(); ++i) {
          const std::size_t ii = (j % 2 == 0) ? i : p.grid_roll_deg.size() - 1 - i;  // serpentine
          const double roll = p.grid_roll_deg[ii] * kDeg_rad;
          const Eigen::Vector3d d(-std::sin(pitch), std::sin(roll) * std::cos(pitch),
                                  std::cos(roll) * std::cos(pitch));
          const auto ab = table_angles_for_down(d);
          out.push_back({"grid", "r=" + number_label(p.grid_roll_deg[ii]) + ";p=" + number_label(p.grid_pitch_deg[j]),
                         ab[0], ab[1]});
        }
      }
    } else if (set == "custom") {
      for (const auto& c : p.custom_poses_deg)
        out.push_back({"custom", "o=" + number_label(c[0]) + ";i=" + number_label(c[1]), c[0] * kDeg_rad, c[1] * kDeg_rad});
    } else {
      throw InputError("lab.poses.sets: unknown pose set \"" + set + "\"");
    }
  }
  return out;
}

}  // namespace strapgrav
