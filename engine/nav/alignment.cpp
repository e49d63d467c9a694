#include "engine/core/units.hpp"
#include "engine/nav/alignment.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/earth/earth.hpp"

namespace strapgrav {

namespace {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

/// Smallest rotation information (in units of the squared vector norm) for
/// which the Wahba covariance is formed.
constexpr double kMinWahbaInformation = 1e-12;
/// Lever-arm iterations of the in-motion alignment.
constexpr int kLeverArmIterations = 2;

std::string at(double t) { return " at t = " + std::to_string(t) + " s"; }

/// Interval start of sample k (the first one: one sample interval before it).
double interval_start(std::span<const ImuSample> s, std::size_t k) {
  if (k > 0) return s[k - 1].time_s;
  return s[0].time_s - (s[1].time_s - s[0].time_s);
}

void check_sample(const ImuSample& s, double t_prev) {
  if (!std::isfinite(s.time_s) || !s.dv_mps.allFinite() || !s.dtheta_rad.allFinite())
    throw std::invalid_argument("alignment: non-finite IMU sample" + at(s.time_s));
  if (!(s.time_s > t_prev))
    throw std::invalid_argument("alignment: IMU time not increasing" + at(s.time_s));
}

}  // namespace

StaticAlignment align_static(std::span<const ImuSample> samples, double lat_rad, double h_m,
                             const SensorNoise& noise, const StaticAlignmentOptions& options) {
  if (samples.size() < 2)
    throw std::invalid_argument("align_static: needs at least 2 IMU samples, got " +
                                std::to_string(samples.size()));
  if (!std::isfinite(lat_rad) || !std::isfinite(h_m))
    throw std::invalid_argument("align_static: non-finite latitude or height");
  Vector3d sum_dv = Vector3d::Zero();
  Vector3d sum_dth = Vector3d::Zero();
  const double t0 = interval_start(samples, 0);
  double t_prev = t0;
  for (const ImuSample& s : samples) {
    check_sample(s, t_prev);
    sum_dv += s.dv_mps;
    sum_dth += s.dtheta_rad;
    t_prev = s.time_s;
  }
  const double duration = t_prev - t0;
  StaticAlignment a;
  a.t0_s = t0;
  a.t1_s = t_prev;
  const Vector3d f = sum_dv / duration;
  const Vector3d w = sum_dth / duration;
  a.mean_specific_force_b = f;
  a.mean_angular_rate_b = w;

  const double gamma = earth::normal_gravity_ned(lat_rad, h_m).norm();
  if (std::abs(f.norm() - gamma) > options.max_gravity_deviation_mps2)
    throw std::invalid_argument("align_static: mean specific force " + std::to_string(f.norm()) +
                                " m/s² differs from gravity " + std::to_string(gamma) +
                                " m/s² over [" + std::to_string(t0) + ", " +
                                std::to_string(t_prev) + "] s: not static (or not m/s)");
  if (w.norm() > options.max_mean_rate_radps)
    throw std::invalid_argument("align_static: mean angular rate " + std::to_string(w.norm()) +
                                " rad/s over [" + std::to_string(t0) + ", " +
                                std::to_string(t_prev) + "] s: the vehicle turned");

  // Levelling (Groves eq. 5.101).
  a.roll_rad = std::atan2(-f.y(), -f.z());
  a.pitch_rad = std::atan2(f.x(), std::hypot(f.y(), f.z()));
  // Gyrocompassing in the levelled frame (Groves eq. 5.104).
  const Vector3d w_h = Eigen::AngleAxisd(a.pitch_rad, Vector3d::UnitY()) *
                       (Eigen::AngleAxisd(a.roll_rad, Vector3d::UnitX()) * w);
  a.yaw_rad = std::atan2(-w_h.y(), w_h.x());
  a.q_nb = earth::euler_to_quaternion(a.roll_rad, a.pitch_rad, a.yaw_rad);

  const double ba = noise.accel_bias.sigma;
  const double bg = noise.gyro_bias.sigma;
  const double vrw = noise.vrw_mps_per_sqrts;
  const double arw = noise.arw_rad_per_sqrts;
  const double sigma_tilt = std::sqrt(ba * ba + vrw * vrw / duration) / gamma;
  const double horizontal_rate = earth::kOmegaIe_radps * std::abs(std::cos(lat_rad));
  const double gyro_part = std::sqrt(bg * bg + arw * arw / duration) / horizontal_rate;
  const double tilt_part = std::abs(std::tan(lat_rad)) * sigma_tilt;
  const double sigma_yaw = std::hypot(gyro_part, tilt_part);
  a.sigma_rpy_rad = Vector3d(sigma_tilt, sigma_tilt, sigma_yaw);
  a.sigma_ned_rad = a.sigma_rpy_rad;
  return a;
}

MotionAlignment align_in_motion(const GnssFix& fix, const MotionAlignmentOptions& options) {
  if (!fix.has_velocity())
    throw std::invalid_argument("align_in_motion: GNSS fix" + at(fix.time_s) + " has no velocity");
  const Vector3d& v = fix.vel_ned_mps;
  const double vh = std::hypot(v.x(), v.y());
  if (vh < options.min_track_speed_mps)
    throw std::invalid_argument("align_in_motion: ground speed " + std::to_string(vh) +
                                " m/s" + at(fix.time_s) + " is below " +
                                std::to_string(options.min_track_speed_mps) +
                                " m/s: no track heading");
  MotionAlignment m;
  m.time_s = fix.time_s;
  m.roll_rad = 0.0;
  m.pitch_rad = std::atan2(-v.z(), vh);
  m.yaw_rad = std::atan2(v.y(), v.x());
  m.q_nb = earth::euler_to_quaternion(m.roll_rad, m.pitch_rad, m.yaw_rad);
  m.sigma_ned_rad = Vector3d(options.track_tilt_sigma_rad, options.track_tilt_sigma_rad,
                             options.track_heading_sigma_rad);
  m.heading = HeadingSource::kGnssTrack;
  m.epochs = 1;
  return m;
}

namespace {

/// The GNSS epochs with velocity inside the IMU span [imu_start, imu_end].
std::vector<const GnssFix*> fixes_in_span(std::span<const GnssFix> gnss, double imu_start,
                                          double imu_end) {
  std::vector<const GnssFix*> fixes;
  for (const GnssFix& f : gnss) {
    if (!f.has_velocity() || f.time_s < imu_start || f.time_s > imu_end) continue;
    if (!std::isfinite(f.lat_rad) || !std::isfinite(f.h_m))
      throw std::invalid_argument("align_in_motion: non-finite GNSS fix" + at(f.time_s));
    if (!fixes.empty() && !(f.time_s > fixes.back()->time_s))
      throw std::invalid_argument("align_in_motion: GNSS time not increasing" + at(f.time_s));
    fixes.push_back(&f);
  }
  return fixes;
}

/// The IMU side of the vector matching at the GNSS epochs t_j.
struct BodyVectors {
  std::vector<Vector3d> alpha;      ///< α_j = ∫ C_b^{b0} f_b dt
  std::vector<Quaterniond> q_b0b;   ///< C_b^{b0}(t_j)
  std::vector<Vector3d> rate;       ///< ω_ib^b of the sample containing t_j
};

/// IMU: α_j and C_b^{b0}(t_j), splitting the samples at the epochs.
BodyVectors integrate_body(std::span<const ImuSample> imu,
                           const std::vector<const GnssFix*>& fixes, double imu_start) {
  const std::size_t m = fixes.size();
  BodyVectors b{std::vector<Vector3d>(m, Vector3d::Zero()),
                std::vector<Quaterniond>(m, Quaterniond::Identity()),
                std::vector<Vector3d>(m, Vector3d::Zero())};
  Quaterniond q = Quaterniond::Identity();
  Vector3d a = Vector3d::Zero();
  std::size_t j = 1;
  const double t0 = fixes[0]->time_s;
  double t_prev = imu_start;
  bool have_rate0 = false;
  for (std::size_t k = 0; k < imu.size() && j < m; ++k) {
    const ImuSample& s = imu[k];
    check_sample(s, t_prev);
    const double ts = t_prev;
    t_prev = s.time_s;
    if (s.time_s < t0) continue;
    if (!have_rate0) {  // the sample that contains t0
      b.rate[0] = s.dtheta_rad / (s.time_s - ts);
      have_rate0 = true;
    }
    const double span = s.time_s - ts;
    double cur = std::max(ts, t0);
    auto integrate = [&](double to) {
      const double frac = (to - cur) / span;
      const Vector3d dv = frac * s.dv_mps;
      const Vector3d dth = frac * s.dtheta_rad;
      a += q * (dv + 0.5 * dth.cross(dv));
      q = (q * earth::rotation_vector_to_quaternion(dth)).normalized();
      cur = to;
    };
    while (j < m && fixes[j]->time_s <= s.time_s) {
      integrate(fixes[j]->time_s);
      b.alpha[j] = a;
      b.q_b0b[j] = q;
      b.rate[j] = s.dtheta_rad / span;
      ++j;
    }
    if (cur < s.time_s) integrate(s.time_s);
  }
  return b;
}

/// The navigation-frame side at the GNSS epochs t_j.
struct NavFrames {
  std::vector<Quaterniond> q_n0n;  ///< C_n^{n0}(t_j)
  std::vector<Vector3d> w_ie;      ///< ω_ie^n
  std::vector<Vector3d> g_n;       ///< normal gravity g^n
};

/// GNSS: C_n^{n0}(t_j) from the frame rate ω_in^n.
NavFrames integrate_frames(const std::vector<const GnssFix*>& fixes) {
  const std::size_t m = fixes.size();
  NavFrames n{std::vector<Quaterniond>(m, Quaterniond::Identity()), std::vector<Vector3d>(m),
              std::vector<Vector3d>(m)};
  std::vector<Vector3d> w_in(m);
  for (std::size_t j = 0; j < m; ++j) {
    const GnssFix& f = *fixes[j];
    n.w_ie[j] = earth::earth_rate_ned(f.lat_rad);
    w_in[j] = n.w_ie[j] + earth::transport_rate_ned(f.lat_rad, f.h_m, f.vel_ned_mps);
    n.g_n[j] = earth::normal_gravity_ned(f.lat_rad, f.h_m);
    if (j > 0) {
      const double dt = f.time_s - fixes[j - 1]->time_s;
      n.q_n0n[j] = (n.q_n0n[j - 1] *
                    earth::rotation_vector_to_quaternion(0.5 * (w_in[j - 1] + w_in[j]) * dt))
                       .normalized();
    }
  }
  return n;
}

/// Solution of Wahba's problem β_j = C_{b0}^{n0} α_j.
struct WahbaSolution {
  Matrix3d c = Matrix3d::Identity();  ///< C_{b0}^{n0}
  std::vector<Vector3d> beta;         ///< β_j
};

/// Wahba, with the lever arm removed from the GNSS velocities.
WahbaSolution solve_wahba(const std::vector<const GnssFix*>& fixes, const BodyVectors& body,
                          const NavFrames& frames, const MotionAlignmentOptions& options) {
  const std::size_t m = fixes.size();
  std::vector<Vector3d> v(m);
  for (std::size_t j = 0; j < m; ++j) v[j] = fixes[j]->vel_ned_mps;
  const bool lever = !options.lever_arm_b_m.isZero();
  WahbaSolution w;
  Matrix3d& c = w.c;
  w.beta.assign(m, Vector3d::Zero());
  std::vector<Vector3d>& beta = w.beta;
  for (int iter = 0; iter < (lever ? kLeverArmIterations + 1 : 1); ++iter) {
    if (iter > 0) {
      for (std::size_t j = 0; j < m; ++j) {
        const Matrix3d c_bn = frames.q_n0n[j].conjugate() * c * body.q_b0b[j];
        const Vector3d l_n = c_bn * options.lever_arm_b_m;
        v[j] = fixes[j]->vel_ned_mps - c_bn * body.rate[j].cross(options.lever_arm_b_m) +
               frames.w_ie[j].cross(l_n);
      }
    }
    Vector3d integral = Vector3d::Zero();
    Vector3d h_prev = frames.q_n0n[0] * (frames.w_ie[0].cross(v[0]) - frames.g_n[0]);
    Matrix3d b = Matrix3d::Zero();
    for (std::size_t j = 1; j < m; ++j) {
      const double dt = fixes[j]->time_s - fixes[j - 1]->time_s;
      const Vector3d h = frames.q_n0n[j] * (frames.w_ie[j].cross(v[j]) - frames.g_n[j]);
      integral += 0.5 * (h_prev + h) * dt;
      h_prev = h;
      beta[j] = frames.q_n0n[j] * v[j] - v[0] + integral;
      b += beta[j] * body.alpha[j].transpose();
    }
    const Eigen::JacobiSVD<Matrix3d> svd(b, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Matrix3d d = Matrix3d::Identity();
    d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
    c = svd.matrixU() * d * svd.matrixV().transpose();
  }
  return w;
}

/// The attitude at the window end with its σ; the GNSS track heading when
/// the Wahba heading is not observable in the window.
MotionAlignment window_attitude(const std::vector<const GnssFix*>& fixes, const BodyVectors& body,
                                const NavFrames& frames, const WahbaSolution& wahba,
                                const MotionAlignmentOptions& options) {
  const std::size_t m = fixes.size();
  const Matrix3d& c = wahba.c;
  const std::vector<Vector3d>& beta = wahba.beta;
  // Residuals and the attitude covariance (linearized Wahba LS):
  // θ = −J⁻¹ Σ [u_j×]ᵀ r_j with J = Σ [u_j×]ᵀ[u_j×]: white residuals give
  // σ_r² J⁻¹; the error of v(t0), common to every β_j (variance ≈ σ_r²/2,
  // half of a difference of two epochs), adds σ_r²/2 · J⁻¹ SᵀS J⁻¹ with
  // S = Σ [u_j×].
  double ss = 0.0;
  Matrix3d info = Matrix3d::Zero();
  Matrix3d s_sum = Matrix3d::Zero();
  double ah2 = 0.0;
  for (std::size_t j = 1; j < m; ++j) {
    const Vector3d u = c * body.alpha[j];
    ss += (beta[j] - u).squaredNorm();
    info += u.squaredNorm() * Matrix3d::Identity() - u * u.transpose();
    s_sum += earth::skew(u);
    const double dt = fixes[j]->time_s - fixes[j - 1]->time_s;
    const Vector3d dbeta = (beta[j] - beta[j - 1]) / dt + frames.g_n[j];  // ≈ kinematic acceleration
    ah2 += dbeta.head<2>().squaredNorm();
  }
  const double vectors = static_cast<double>(m - 1);
  const double sigma_r2 = ss / std::max(1.0, 3.0 * vectors - 3.0);
  const double ah = std::sqrt(ah2 / vectors);
  MotionAlignment out;
  out.time_s = fixes.back()->time_s;
  out.epochs = static_cast<int>(m);
  out.rms_residual_mps = std::sqrt(ss / vectors);
  const Matrix3d c_bn_end = frames.q_n0n.back().conjugate() * c * body.q_b0b.back();
  const Vector3d rpy = earth::quaternion_to_euler(Quaterniond(c_bn_end));
  const double gamma = frames.g_n.back().norm();
  const double tilt_floor = options.noise.accel_bias.sigma / gamma;
  Vector3d sigma = Vector3d::Constant(std::numeric_limits<double>::infinity());
  if (info.determinant() > kMinWahbaInformation * std::pow(info.trace(), 3)) {
    const Matrix3d j_inv = info.inverse();
    const Matrix3d cov0 =
        sigma_r2 * (j_inv + 0.5 * j_inv * s_sum.transpose() * s_sum * j_inv);  // n0 frame
    const Matrix3d r = frames.q_n0n.back().conjugate().toRotationMatrix();  // n0 → n
    sigma = (r * cov0 * r.transpose()).diagonal().cwiseMax(0.0).cwiseSqrt();
  }
  sigma.x() = std::hypot(sigma.x(), tilt_floor);
  sigma.y() = std::hypot(sigma.y(), tilt_floor);
  sigma.z() = std::hypot(sigma.z(), options.noise.accel_bias.sigma / std::max(ah, 1e-3));
  out.roll_rad = rpy.x();
  out.pitch_rad = rpy.y();
  if (std::isfinite(sigma.z()) && sigma.z() <= options.max_wahba_heading_sigma_rad) {
    out.yaw_rad = rpy.z();
    out.heading = HeadingSource::kWahba;
    out.sigma_ned_rad = sigma;
  } else {
    // Heading not observable in the window: keep the tilt, take the track.
    const MotionAlignment track = align_in_motion(*fixes.back(), options);
    out.yaw_rad = track.yaw_rad;
    out.heading = HeadingSource::kGnssTrack;
    out.sigma_ned_rad = Vector3d(std::isfinite(sigma.x()) ? sigma.x() : options.track_tilt_sigma_rad,
                                 std::isfinite(sigma.y()) ? sigma.y() : options.track_tilt_sigma_rad,
                                 options.track_heading_sigma_rad);
  }
  out.q_nb = earth::euler_to_quaternion(out.roll_rad, out.pitch_rad, out.yaw_rad);
  return out;
}

}  // namespace

MotionAlignment align_in_motion(std::span<const ImuSample> imu, std::span<const GnssFix> gnss,
                                const MotionAlignmentOptions& options) {
  if (imu.size() < 2) throw std::invalid_argument("align_in_motion: needs IMU samples");
  const double imu_start = interval_start(imu, 0);
  const double imu_end = imu.back().time_s;
  const std::vector<const GnssFix*> fixes = fixes_in_span(gnss, imu_start, imu_end);
  const std::size_t m = fixes.size();
  if (m < 3)
    throw std::invalid_argument("align_in_motion: needs at least 3 GNSS epochs with velocity "
                                "inside the IMU span, got " + std::to_string(m));
  const BodyVectors body = integrate_body(imu, fixes, imu_start);
  const NavFrames frames = integrate_frames(fixes);
  const WahbaSolution wahba = solve_wahba(fixes, body, frames, options);
  return window_attitude(fixes, body, frames, wahba, options);
}

}  // namespace strapgrav
