// BSC / BSSC multi-position calibration (see calibration_bsc.hpp).
#include "engine/calibration/calibration_bsc.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/calibration/detail/adjustment.hpp"
#include "engine/calibration/detail/document_json.hpp"
#include "engine/core/error.hpp"
#include "engine/core/units.hpp"
#include "engine/earth/earth.hpp"

namespace strapgrav {

using detail::kGyroSignificance;
using detail::kMinSigma_mps2;
using detail::num_or_null;
using detail::required_number_or_null;
using detail::vec3;

namespace {

/// Parameters per triad part.
constexpr int kBscParams = 9;
constexpr int kBsscParams = 12;
/// Extra distinct poses required beyond the parameter count (redundancy).
constexpr int kPoseRedundancy = 3;
/// Gauss–Newton step below which the adjustment has converged (SI units:
/// 1e-13 m/s² ≈ 1e-8 µg, 1e-13 = 1e-7 ppm or rad).
constexpr double kStepTolerance = 1e-13;
/// Smallest accepted σ of an interval mean (noise-free data), rad/s (m/s²:
/// detail::kMinSigma_mps2).
constexpr double kMinSigma_radps = 1e-16;
/// Relative eigenvalue of the scaled normal matrix below which a parameter
/// combination counts as undetermined.
constexpr double kRankTolerance = 1e-10;
/// A reading counts as clearly positive/negative above this fraction of g
/// (BSSC needs both signs on every axis).
constexpr double kSignedReadingFraction = 0.3;

std::array<bool, 3> negative_of(const Eigen::Vector3d& v) { return {v.x() < 0.0, v.y() < 0.0, v.z() < 0.0}; }

std::string join_names(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

// ----------------------------------------------------------------------------

Eigen::Matrix3d AccelBscModel::matrix(const std::array<bool, 3>& neg) const {
  Eigen::Matrix3d a = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 3; ++i)
    a(i, i) += scale[i] + (neg[static_cast<std::size_t>(i)] ? scale_negative[i] : 0.0);
  a(1, 0) = nonorth_rad[0];
  a(2, 0) = nonorth_rad[1];
  a(2, 1) = nonorth_rad[2];
  return a;
}

Eigen::Vector3d AccelBscModel::measured(const Eigen::Vector3d& x) const {
  return matrix(negative_of(x)) * x + bias_mps2;
}

Eigen::Vector3d AccelBscModel::corrected(const Eigen::Vector3d& y) const {
  const Eigen::Vector3d d = y - bias_mps2;
  return matrix(negative_of(d)).triangularView<Eigen::Lower>().solve(d);
}

AccelBscCorrector::AccelBscCorrector(const AccelBscModel& m) : bias_(m.bias_mps2) {
  for (int idx = 0; idx < 8; ++idx) {
    const std::array<bool, 3> neg{(idx & 1) != 0, (idx & 2) != 0, (idx & 4) != 0};
    inv_[static_cast<std::size_t>(idx)] = m.matrix(neg).inverse();
  }
}

const std::vector<std::string>& bsc_parameter_names(bool asymmetric) {
  static const std::vector<std::string> bsc{"bias_x", "bias_y", "bias_z", "scale_x", "scale_y",
                                            "scale_z", "nonorth_yx", "nonorth_zx", "nonorth_zy"};
  static const std::vector<std::string> bssc = [] {
    std::vector<std::string> v = bsc;
    for (const char* n : {"scale_negative_x", "scale_negative_y", "scale_negative_z"}) v.emplace_back(n);
    return v;
  }();
  return asymmetric ? bssc : bsc;
}

Eigen::VectorXd bsc_parameter_vector(const AccelBscModel& m, bool asymmetric) {
  Eigen::VectorXd p(asymmetric ? kBsscParams : kBscParams);
  p.segment<3>(0) = m.bias_mps2;
  p.segment<3>(3) = m.scale;
  p.segment<3>(6) = m.nonorth_rad;
  if (asymmetric) p.segment<3>(9) = m.scale_negative;
  return p;
}

AccelBscModel bsc_model_from_vector(const Eigen::VectorXd& p) {
  AccelBscModel m;
  m.bias_mps2 = p.segment<3>(0);
  m.scale = p.segment<3>(3);
  m.nonorth_rad = p.segment<3>(6);
  if (p.size() >= kBsscParams) m.scale_negative = p.segment<3>(9);
  return m;
}

Eigen::VectorXd BscResult::sigmas() const { return covariance.diagonal().cwiseSqrt(); }

// ----------------------------------------------------------------------------

namespace {

/// Gyro biases from the earth rate (see the file comment of the header).
void fit_gyro_bias(const std::vector<StaticAverage>& iv, const AccelBscModel& accel, double lat_rad,
                   BscResult& r) {
  const double omega = earth::kOmegaIe_radps;
  const bool vertical = std::isfinite(lat_rad);
  const double up_rate = vertical ? omega * std::sin(lat_rad) : 0.0;
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  const std::size_t per = vertical ? 2 : 1;
  const auto rows = static_cast<Eigen::Index>(iv.size() * per);
  Eigen::MatrixXd j(rows, 3);
  Eigen::VectorXd res(rows), w(rows);
  for (int it = 0; it < 20; ++it) {
    for (std::size_t k = 0; k < iv.size(); ++k) {
      const Eigen::Vector3d d = iv[k].omega_radps - b;
      const double sig = std::max(iv[k].omega_sigma_radps().mean(), kMinSigma_radps);
      const auto row = static_cast<Eigen::Index>(k * per);
      j.row(row) = -d.transpose() / d.norm();
      res[row] = d.norm() - omega;
      w[row] = 1.0 / (sig * sig);
      if (vertical) {
        const Eigen::Vector3d up = accel.corrected(iv[k].f_mps2).normalized();  // f points up at rest
        j.row(row + 1) = -up.transpose();
        res[row + 1] = up.dot(d) - up_rate;
        w[row + 1] = 1.0 / (sig * sig);
      }
    }
    const Eigen::Matrix3d n = j.transpose() * w.asDiagonal() * j;
    const Eigen::Vector3d step = -n.ldlt().solve(j.transpose() * w.asDiagonal() * res);
    b += step;
    if (step.cwiseAbs().maxCoeff() < kMinSigma_radps) break;
  }
  const Eigen::Matrix3d n = j.transpose() * w.asDiagonal() * j;
  const double redundancy = static_cast<double>(rows) - 3.0;
  const double s0sq = redundancy > 0 ? res.dot(w.asDiagonal() * res) / redundancy : 1.0;
  const Eigen::Matrix3d cov = s0sq * n.inverse();
  r.gyro_bias_radps = b;
  r.gyro_bias_sigma_radps = cov.diagonal().cwiseSqrt();
  r.gyro_estimated = true;
  r.gyro_observable = (b.cwiseAbs().array() > kGyroSignificance * r.gyro_bias_sigma_radps.array()).any();
  r.gyro_applied = r.gyro_observable;
}

/// Refuses intervals that cannot determine the u parameters: fewer distinct
/// poses than required, or (BSSC) an axis never read with both signs.
void check_pose_coverage(const std::vector<StaticAverage>& iv, const BscOptions& o, const std::string& method,
                         int u, const BscResult& r) {
  const int min_poses = o.min_distinct_poses > 0 ? o.min_distinct_poses : u + kPoseRedundancy;
  if (r.distinct_poses < min_poses) {
    std::ostringstream m;
    m << method << ": " << r.distinct_poses << " distinct poses in " << iv.size()
      << " static intervals (directions closer than " << o.pose_separation_deg
      << " deg merged); the " << u << " parameters need at least " << min_poses
      << ": use the 26 face/edge/corner poses (the 6 faces alone do not determine the non-orthogonalities)";
    throw InputError(m.str());
  }
  if (o.asymmetric) {
    for (int i = 0; i < 3; ++i) {
      bool pos = false, neg = false;
      for (const StaticAverage& s : iv) {
        pos = pos || s.f_mps2[i] > kSignedReadingFraction * o.gravity_mps2;
        neg = neg || s.f_mps2[i] < -kSignedReadingFraction * o.gravity_mps2;
      }
      if (!pos || !neg)
        throw InputError(method + ": no static pose with a " + (pos ? "negative" : "positive") + " " +
                         std::string(1, "xyz"[i]) + " reading: scale_negative_" + "xyz"[i] +
                         " is not determined (BSSC needs every axis up and down)");
    }
  }
}

/// Mean, minimum and maximum sensor temperature of the intervals (NaN
/// without temperatures).
void temperature_range(const std::vector<StaticAverage>& iv, BscResult& r) {
  double tsum = 0.0;
  int tn = 0;
  r.temp_min_c = std::numeric_limits<double>::infinity();
  r.temp_max_c = -r.temp_min_c;
  for (const StaticAverage& s : iv)
    if (std::isfinite(s.temp_mean_c)) {
      tsum += s.temp_mean_c;
      ++tn;
      r.temp_min_c = std::min(r.temp_min_c, s.temp_min_c);
      r.temp_max_c = std::max(r.temp_max_c, s.temp_max_c);
    }
  if (tn > 0) {
    r.temp_mean_c = tsum / tn;
  } else {
    r.temp_min_c = r.temp_max_c = kNaN;
  }
}

/// The observation equations r_k = ‖A⁻¹(ȳ_k − b)‖ − g linearised at par:
/// Jacobian j, residuals res and weights w (one row per interval).
void linearize(const std::vector<StaticAverage>& iv, const BscOptions& o, const Eigen::VectorXd& par,
               Eigen::MatrixXd& j, Eigen::VectorXd& res, Eigen::VectorXd& w) {
  const auto k_count = static_cast<Eigen::Index>(iv.size());
  const AccelBscModel m = bsc_model_from_vector(par);
  for (Eigen::Index k = 0; k < k_count; ++k) {
    const StaticAverage& s = iv[static_cast<std::size_t>(k)];
    const Eigen::Vector3d d = s.f_mps2 - m.bias_mps2;
    const auto neg = negative_of(d);
    const Eigen::Matrix3d a = m.matrix(neg);
    const Eigen::Vector3d x = a.triangularView<Eigen::Lower>().solve(d);
    const double nx = x.norm();
    const Eigen::Vector3d wv = a.transpose().triangularView<Eigen::Upper>().solve(x) / nx;  // A⁻ᵀx/‖x‖
    res[k] = nx - o.gravity_mps2;
    for (int i = 0; i < 3; ++i) {
      j(k, i) = -wv[i];
      j(k, 3 + i) = -wv[i] * x[i];
      if (o.asymmetric) j(k, 9 + i) = neg[static_cast<std::size_t>(i)] ? -wv[i] * x[i] : 0.0;
    }
    j(k, 6) = -wv[1] * x[0];
    j(k, 7) = -wv[2] * x[0];
    j(k, 8) = -wv[2] * x[1];
    const Eigen::Vector3d un = x / nx;
    const double sig = std::max(un.cwiseProduct(s.f_sigma_mps2()).norm(), kMinSigma_mps2);
    w[k] = std::isfinite(sig) ? 1.0 / (sig * sig) : 1.0 / (kMicroG_mps2 * kMicroG_mps2);
  }
}

/// Observability of the geometry at the starting point: refuses a normal
/// matrix that leaves a parameter (or a combination) undetermined.
void check_observability(const Eigen::MatrixXd& j, const Eigen::VectorXd& w, int u, const std::string& method,
                         const BscResult& r) {
  const Eigen::MatrixXd n = j.transpose() * w.asDiagonal() * j;
  const Eigen::VectorXd diag = n.diagonal();
  std::vector<std::string> missing;
  for (int i = 0; i < u; ++i)
    if (!(diag[i] > 0.0)) missing.push_back(r.parameter_names[static_cast<std::size_t>(i)]);
  if (missing.empty()) {
    const Eigen::VectorXd d = diag.cwiseSqrt().cwiseInverse();
    const Eigen::MatrixXd ns = d.asDiagonal() * n * d.asDiagonal();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(ns);
    const double ratio = es.eigenvalues()[0] / es.eigenvalues()[u - 1];
    if (!(ratio > kRankTolerance)) {
      Eigen::Index worst = 0;
      es.eigenvectors().col(0).cwiseAbs().maxCoeff(&worst);
      missing.push_back(r.parameter_names[static_cast<std::size_t>(worst)] + " (combined with others)");
    }
  }
  if (!missing.empty())
    throw InputError(method + ": the " + std::to_string(r.distinct_poses) +
                     " poses do not determine " + join_names(missing) +
                     ": add edge and corner poses (the 26-pose set)");
}

/// Gauss–Newton from p until the step is below kStepTolerance; the
/// iterations done go to r. @throws InputError without convergence
void gauss_newton(const std::vector<StaticAverage>& iv, const BscOptions& o, const std::string& method,
                  Eigen::VectorXd& p, Eigen::MatrixXd& j, Eigen::VectorXd& res, Eigen::VectorXd& w, BscResult& r) {
  bool converged = false;
  for (int it = 0; it < o.max_iterations; ++it) {
    if (it > 0) linearize(iv, o, p, j, res, w);
    const Eigen::MatrixXd n = j.transpose() * w.asDiagonal() * j;
    const Eigen::VectorXd step = -n.ldlt().solve(j.transpose() * w.asDiagonal() * res);
    p += step;
    r.iterations = it + 1;
    if (!step.allFinite()) break;
    if (step.cwiseAbs().maxCoeff() < kStepTolerance) {
      converged = true;
      break;
    }
  }
  if (!converged || !p.allFinite())
    throw InputError(method + ": the Gauss-Newton adjustment did not converge in " +
                     std::to_string(o.max_iterations) + " iterations (inconsistent static data?)");
}

}  // namespace

BscResult fit_bsc(const std::vector<StaticAverage>& iv, const BscOptions& o) {
  const std::string method = o.asymmetric ? "bssc" : "bsc";
  const int u = o.asymmetric ? kBsscParams : kBscParams;
  if (!(std::isfinite(o.gravity_mps2) && o.gravity_mps2 > 0.0))
    throw InputError(method + ": the local scalar gravity is required (lab.json site.gravity_mps2 or --gravity-mps2)");
  BscResult r;
  r.asymmetric = o.asymmetric;
  r.gravity_mps2 = o.gravity_mps2;
  r.parameter_names = bsc_parameter_names(o.asymmetric);
  r.intervals = static_cast<int>(iv.size());
  r.pose_of_interval = group_poses(iv, o.pose_separation_deg * M_PI / 180.0);
  r.distinct_poses =
      r.pose_of_interval.empty() ? 0 : 1 + *std::max_element(r.pose_of_interval.begin(), r.pose_of_interval.end());
  check_pose_coverage(iv, o, method, u, r);
  temperature_range(iv, r);

  const auto k_count = static_cast<Eigen::Index>(iv.size());
  Eigen::VectorXd p = Eigen::VectorXd::Zero(u);
  Eigen::MatrixXd j(k_count, u);
  Eigen::VectorXd res(k_count), w(k_count);
  linearize(iv, o, p, j, res, w);
  check_observability(j, w, u, method, r);
  gauss_newton(iv, o, method, p, j, res, w, r);
  linearize(iv, o, p, j, res, w);
  const Eigen::MatrixXd n = j.transpose() * w.asDiagonal() * j;
  const double redundancy = static_cast<double>(k_count - u);
  const double s0sq = redundancy > 0 ? res.dot(w.asDiagonal() * res) / redundancy : 1.0;
  r.sigma0 = std::sqrt(s0sq);
  r.parameters = p;
  r.covariance = s0sq * n.inverse();
  r.accel = bsc_model_from_vector(p);
  r.residuals_mps2.assign(res.data(), res.data() + res.size());
  r.rms_residual_mps2 = std::sqrt(res.squaredNorm() / static_cast<double>(k_count));
  if (o.estimate_gyro_bias) fit_gyro_bias(iv, r.accel, o.latitude_rad, r);
  return r;
}

// ----------------------------------------------------------------------------

nlohmann::json to_json(const AccelBscModel& m, bool asymmetric) {
  nlohmann::json j = {
      {"bias_ug", {m.bias_mps2.x() / kMicroG_mps2, m.bias_mps2.y() / kMicroG_mps2, m.bias_mps2.z() / kMicroG_mps2}},
      {"scale_ppm", {m.scale.x() * 1e6, m.scale.y() * 1e6, m.scale.z() * 1e6}},
      {"nonorth_arcsec",
       {{"yx", m.nonorth_rad[0] / kArcsec_rad},
        {"zx", m.nonorth_rad[1] / kArcsec_rad},
        {"zy", m.nonorth_rad[2] / kArcsec_rad}}}};
  if (asymmetric)
    j["scale_negative_ppm"] = {m.scale_negative.x() * 1e6, m.scale_negative.y() * 1e6, m.scale_negative.z() * 1e6};
  return j;
}

AccelBscModel accel_bsc_model_from_json(JsonObject& o, bool asymmetric) {
  AccelBscModel m;
  m.bias_mps2 = vec3(o.numbers("bias_ug", 3)) * kMicroG_mps2;
  m.scale = vec3(o.numbers("scale_ppm", 3)) * 1e-6;
  JsonObject n = o.object("nonorth_arcsec");
  m.nonorth_rad = Eigen::Vector3d(n.number("yx"), n.number("zx"), n.number("zy")) * kArcsec_rad;
  n.finish();
  if (asymmetric) m.scale_negative = vec3(o.numbers("scale_negative_ppm", 3)) * 1e-6;
  o.finish();
  return m;
}

nlohmann::json to_json(const BscResult& r) {
  AccelBscModel sig = bsc_model_from_vector(r.sigmas());
  nlohmann::json cov = nlohmann::json::array();
  for (Eigen::Index i = 0; i < r.covariance.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index k = 0; k < r.covariance.cols(); ++k) row.push_back(r.covariance(i, k));
    cov.push_back(row);
  }
  nlohmann::json res = nlohmann::json::array();
  for (double x : r.residuals_mps2) res.push_back(x / kMicroG_mps2);
  const Eigen::Vector3d bg = r.gyro_bias_radps / kDegPerHour_radps;
  const Eigen::Vector3d sg = r.gyro_bias_sigma_radps / kDegPerHour_radps;
  return {{"model", r.asymmetric ? "bssc" : "bsc"},
          {"gravity_mps2", r.gravity_mps2},
          {"accel", to_json(r.accel, r.asymmetric)},
          {"accel_sigma", to_json(sig, r.asymmetric)},
          {"gyro",
           {{"estimated", r.gyro_estimated},
            {"bias_deg_per_h", {bg.x(), bg.y(), bg.z()}},
            {"sigma_deg_per_h", {num_or_null(sg.x()), num_or_null(sg.y()), num_or_null(sg.z())}},
            {"observable", r.gyro_observable},
            {"applied", r.gyro_applied}}},
          {"fit",
           {{"intervals", r.intervals},
            {"distinct_poses", r.distinct_poses},
            {"iterations", r.iterations},
            {"sigma0", num_or_null(r.sigma0)},
            {"rms_residual_ug", num_or_null(r.rms_residual_mps2 / kMicroG_mps2)},
            {"temp_mean_c", num_or_null(r.temp_mean_c)},
            {"temp_min_c", num_or_null(r.temp_min_c)},
            {"temp_max_c", num_or_null(r.temp_max_c)},
            {"residuals_ug", res},
            {"pose_of_interval", r.pose_of_interval}}},
          {"covariance_si", cov}};
}

BscResult bsc_result_from_json(JsonObject& o) {
  BscResult r;
  const std::string model = o.string_or("model", "bsc", {"bsc", "bssc"});
  r.asymmetric = model == "bssc";
  r.parameter_names = bsc_parameter_names(r.asymmetric);
  r.gravity_mps2 = o.number("gravity_mps2", 9.7, 9.9);
  {
    JsonObject a = o.object("accel");
    r.accel = accel_bsc_model_from_json(a, r.asymmetric);
  }
  {
    JsonObject a = o.object("accel_sigma");
    (void)accel_bsc_model_from_json(a, r.asymmetric);  // informational (the covariance holds it)
  }
  {
    JsonObject g = o.object("gyro");
    r.gyro_estimated = g.boolean_or("estimated", false);
    r.gyro_bias_radps = vec3(g.numbers("bias_deg_per_h", 3)) * kDegPerHour_radps;
    const nlohmann::json* sv = g.raw("sigma_deg_per_h");
    if (sv != nullptr && sv->is_array() && sv->size() == 3)
      for (std::size_t i = 0; i < 3; ++i)
        r.gyro_bias_sigma_radps[static_cast<Eigen::Index>(i)] =
            (*sv)[i].is_number() ? (*sv)[i].get<double>() * kDegPerHour_radps : kNaN;
    r.gyro_observable = g.boolean_or("observable", false);
    r.gyro_applied = g.boolean_or("applied", false);
    g.finish();
  }
  {
    JsonObject f = o.object("fit");
    r.intervals = static_cast<int>(f.integer("intervals", 0));
    r.distinct_poses = static_cast<int>(f.integer("distinct_poses", 0));
    r.iterations = static_cast<int>(f.integer("iterations", 0));
    r.sigma0 = required_number_or_null(f, "sigma0");
    r.rms_residual_mps2 = required_number_or_null(f, "rms_residual_ug") * kMicroG_mps2;
    r.temp_mean_c = required_number_or_null(f, "temp_mean_c");
    r.temp_min_c = required_number_or_null(f, "temp_min_c");
    r.temp_max_c = required_number_or_null(f, "temp_max_c");
    for (double x : f.number_list("residuals_ug")) r.residuals_mps2.push_back(x * kMicroG_mps2);
    for (double x : f.number_list("pose_of_interval")) r.pose_of_interval.push_back(static_cast<int>(x));
    f.finish();
  }
  const int u = r.parameter_count();
  r.covariance = Eigen::MatrixXd::Zero(u, u);
  const nlohmann::json* cv = o.raw("covariance_si");
  if (cv == nullptr || !cv->is_array() || cv->size() != static_cast<std::size_t>(u))
    o.fail("covariance_si", "expected a " + std::to_string(u) + "x" + std::to_string(u) + " array");
  for (int i = 0; i < u; ++i) {
    const auto& row = (*cv)[static_cast<std::size_t>(i)];
    if (!row.is_array() || row.size() != static_cast<std::size_t>(u))
      o.fail("covariance_si", "row " + std::to_string(i) + ": expected " + std::to_string(u) + " numbers");
    for (int k = 0; k < u; ++k) {
      if (!row[static_cast<std::size_t>(k)].is_number()) o.fail("covariance_si", "expected numbers");
      r.covariance(i, k) = row[static_cast<std::size_t>(k)].get<double>();
    }
  }
  r.parameters = bsc_parameter_vector(r.accel, r.asymmetric);
  o.finish();
  return r;
}

}  // namespace strapgrav
