#include "engine/simulation/trajectory.hpp"

#include <cmath>

#include "engine/earth/earth.hpp"

namespace strapgrav {

using Eigen::Vector3d;

Trajectory::Trajectory(const FlightPath& path, double start_gps_s, const DisturbanceField* field)
    : path_(path),
      start_(start_gps_s),
      duration_(path.duration_s),
      lat_(0.0, path.dt_s, path.dlat_rad),
      lon_(0.0, path.dt_s, path.dlon_rad),
      h_(0.0, path.dt_s, path.h_m),
      roll_(0.0, path.dt_s, path.roll_rad),
      pitch_(0.0, path.dt_s, path.pitch_rad),
      yaw_(0.0, path.dt_s, path.yaw_rad) {
  const auto n = static_cast<std::size_t>(std::ceil(duration_ / dg_dt_)) + 3;
  dg_.assign(n, Vector3d::Zero());
  if (field != nullptr) {
    for (std::size_t i = 0; i < n; ++i) {
      const double t = (static_cast<double>(i) - 1.0) * dg_dt_;
      const double lat = path.lat0_rad + lat_.eval(t).value;
      const double lon = path.lon0_rad + lon_.eval(t).value;
      dg_[i] = field->disturbance_ned(lat, lon, h_.eval(t).value);
    }
  }
}

Vector3d Trajectory::disturbance(double t_rel) const {
  // Catmull–Rom interpolation; sample i sits at (i − 1)·dg_dt_.
  const double s = std::clamp(t_rel / dg_dt_ + 1.0, 1.0, static_cast<double>(dg_.size()) - 2.0001);
  const auto i = static_cast<std::size_t>(s);
  const double u = s - static_cast<double>(i);
  const Vector3d& p0 = dg_[i - 1];
  const Vector3d& p1 = dg_[i];
  const Vector3d& p2 = dg_[i + 1];
  const Vector3d& p3 = dg_[std::min(i + 2, dg_.size() - 1)];
  const double u2 = u * u, u3 = u2 * u;
  return 0.5 * ((2.0 * p1) + (-p0 + p2) * u + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * u2 +
                (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * u3);
}

TruthPoint Trajectory::at_rel(double t) const {
  const SplineValue la = lat_.eval(t), lo = lon_.eval(t), hh = h_.eval(t);
  const SplineValue ro = roll_.eval(t), pi = pitch_.eval(t), ya = yaw_.eval(t);
  const double lat = path_.lat0_rad + la.value;
  const double lon = path_.lon0_rad + lo.value;
  const double h = hh.value;

  // Radii and their latitude derivatives.
  const double sl = std::sin(lat), cl = std::cos(lat);
  const double w2 = 1.0 - earth::kE2 * sl * sl;
  const double w = std::sqrt(w2);
  const double n_r = earth::kA_m / w;
  const double m_r = n_r * (1.0 - earth::kE2) / w2;
  const double dn_dlat = n_r * earth::kE2 * sl * cl / w2;   // dN/dφ
  const double dm_dlat = 3.0 * m_r * earth::kE2 * sl * cl / w2;  // dM/dφ

  TruthPoint p;
  p.nav.time_s = start_ + t;
  p.nav.lat_rad = lat;
  p.nav.lon_rad = lon;
  p.nav.h_m = h;
  const Vector3d v((m_r + h) * la.d1, (n_r + h) * cl * lo.d1, -hh.d1);
  p.nav.vel_ned_mps = v;
  p.accel_ned_mps2 = Vector3d(
      (dm_dlat * la.d1 + hh.d1) * la.d1 + (m_r + h) * la.d2,
      (dn_dlat * la.d1 + hh.d1) * cl * lo.d1 - (n_r + h) * sl * la.d1 * lo.d1 + (n_r + h) * cl * lo.d2,
      -hh.d2);

  const double r = ro.value, th = pi.value, ps = ya.value;
  p.euler_rad = Vector3d(r, th, ps);
  p.nav.q_nb = earth::euler_to_quaternion(r, th, ps);
  const Eigen::Matrix3d c_nb = p.nav.q_nb.toRotationMatrix();

  // Body rate relative to NED from the Z-Y-X Euler rates.
  const double sr = std::sin(r), cr = std::cos(r), st = std::sin(th), ct = std::cos(th);
  p.omega_nb_b_radps = Vector3d(ro.d1 - ya.d1 * st, pi.d1 * cr + ya.d1 * sr * ct,
                                -pi.d1 * sr + ya.d1 * cr * ct);
  const earth::Radii radii{m_r, n_r};
  const Vector3d wie = earth::earth_rate_ned(lat);
  const Vector3d wen = earth::transport_rate_ned(lat, h, v, radii);
  p.omega_ib_b_radps = p.omega_nb_b_radps + c_nb.transpose() * (wie + wen);

  p.dg_ned_mps2 = disturbance(t);
  const Vector3d g = earth::normal_gravity_ned(lat, h) + p.dg_ned_mps2;
  const Vector3d f_n = p.accel_ned_mps2 + (2.0 * wie + wen).cross(v) - g;
  p.f_b_mps2 = c_nb.transpose() * f_n;
  return p;
}

ImuSample Trajectory::increments_rel(double t0, double t1) const {
  // 4-point Gauss–Legendre on [t0, t1].
  static constexpr double kX[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                                   0.8611363115940526};
  static constexpr double kW[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                                   0.3478548451374538};
  const double mid = 0.5 * (t0 + t1);
  const double half = 0.5 * (t1 - t0);
  ImuSample s;
  s.time_s = start_ + t1;
  for (int k = 0; k < 4; ++k) {
    const TruthPoint p = at_rel(mid + half * kX[k]);
    s.dv_mps += (kW[k] * half) * p.f_b_mps2;
    s.dtheta_rad += (kW[k] * half) * p.omega_ib_b_radps;
  }
  return s;
}

}  // namespace strapgrav
