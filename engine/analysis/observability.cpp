#include "engine/analysis/observability.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "engine/nav/error_state_model.hpp"
#include "engine/nav/gnss_observation.hpp"

namespace strapgrav {

namespace {

/// Extended precision for the exact rank (file comment of observability.hpp).
using Extended = long double;
/// Dynamic matrix in extended precision.
using ExtendedMatrix = Eigen::Matrix<Extended, Eigen::Dynamic, Eigen::Dynamic>;

/// A column is a pivot only if its largest remaining entry reaches this
/// fraction of the largest entry of the remaining rows (scaled coordinates).
constexpr double kPivotTolerance = 1e-2;
/// Terms whose scaled coefficient is below this fraction of the largest scaled
/// coefficient of the vector are left out of its text (not of the matrix).
constexpr double kCoefficientFloor = 1e-3;
/// Significant digits of the printed coefficients.
constexpr int kCoefficientDigits = 4;
/// Observation rows per epoch and kind.
constexpr int kAxes = 3;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

void require_sigma(double v, const char* name) {
  require(std::isfinite(v) && v > 0.0,
          std::string("observability scaling: ") + name + " must be finite and > 0");
}

/// Ξ in a given precision, Φ_k = I + F_k (t_{k+1} − t_k) formed in it.
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> build_xi(const SystemSequence& s) {
  using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  const Eigen::Index n = s.layout.size();
  const Eigen::Index p = s.h.front().rows();
  const auto epochs = static_cast<Eigen::Index>(s.h.size());
  Mat xi(p * epochs, n);
  Mat product = Mat::Identity(n, n);
  for (Eigen::Index k = 0; k < epochs; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    xi.middleRows(p * k, p).noalias() = s.h[uk].cast<Scalar>() * product;
    if (k + 1 == epochs) break;
    const auto dt = static_cast<Scalar>(s.time_s[uk + 1] - s.time_s[uk]);
    Mat phi = s.f[uk].cast<Scalar>() * dt;
    phi.diagonal().array() += Scalar(1);
    product = (phi * product).eval();
  }
  return xi;
}

std::string format_coefficient(double c) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", kCoefficientDigits, c);
  return buf;
}

}  // namespace

ErrorVector ObservabilityScaling::sigma() const {
  ErrorVector s;
  s.segment<3>(es::kPos).setConstant(position_m);
  s.segment<3>(es::kVel).setConstant(velocity_mps);
  s.segment<3>(es::kAtt).setConstant(attitude_rad);
  s.segment<3>(es::kBa).setConstant(accel_bias_mps2);
  s.segment<3>(es::kBg).setConstant(gyro_bias_radps);
  s.segment<9>(es::kDg).setConstant(gravity_mps2);
  return s;
}

void ObservabilityScaling::validate() const {
  require_sigma(position_m, "position_m");
  require_sigma(velocity_mps, "velocity_mps");
  require_sigma(attitude_rad, "attitude_rad");
  require_sigma(accel_bias_mps2, "accel_bias_mps2");
  require_sigma(gyro_bias_radps, "gyro_bias_radps");
  require_sigma(gravity_mps2, "gravity_mps2");
}

double ObservabilityOptions::exact_relative_tolerance() {
  return kExactToleranceEpsilons * static_cast<double>(std::numeric_limits<Extended>::epsilon());
}

void ObservabilityOptions::validate() const {
  scaling.validate();
  require(std::isfinite(relative_threshold) && relative_threshold > 0.0 &&
              relative_threshold < 1.0,
          "observability: relative_threshold must be in (0, 1)");
  require(lever_arm_b_m.allFinite(), "observability: lever_arm_b_m must be finite");
  require(observe_position || observe_velocity,
          "observability: at least one of position and velocity must be observed");
}

ErrorModelConfig study_model_config(const StateSelection& states, ErrorModelKind kind) {
  ErrorModelConfig c;
  c.kind = kind;
  c.states = states;
  c.gravity.kind = GravityProcessKind::kRandomConstant;
  c.sensor.accel_bias.correlation_time_s = std::numeric_limits<double>::infinity();
  c.sensor.gyro_bias.correlation_time_s = std::numeric_limits<double>::infinity();
  return c;
}

SystemSequence system_sequence(const std::vector<ScenarioEpoch>& trajectory,
                               const ErrorModelConfig& config,
                               const ObservabilityOptions& options) {
  config.validate();
  options.validate();
  require(!trajectory.empty(), "observability: empty trajectory");
  SystemSequence s;
  s.layout = ErrorStateLayout(config);
  const int rows = kAxes * ((options.observe_position ? 1 : 0) + (options.observe_velocity ? 1 : 0));
  for (const char* kind : {"pos_", "vel_"}) {
    if ((kind[0] == 'p' && !options.observe_position) || (kind[0] == 'v' && !options.observe_velocity))
      continue;
    for (const char* axis : {"n", "e", "d"}) s.output_names.push_back(std::string(kind) + axis);
  }
  s.time_s.reserve(trajectory.size());
  s.f.reserve(trajectory.size());
  s.h.reserve(trajectory.size());
  s.phi.reserve(trajectory.size());
  Eigen::MatrixXd h_full(rows, kNumErrorStates);
  for (std::size_t k = 0; k < trajectory.size(); ++k) {
    const ScenarioEpoch& e = trajectory[k];
    if (k > 0)
      require(e.nav.time_s > trajectory[k - 1].nav.time_s,
              "observability: trajectory times must increase (epoch " + std::to_string(k) + ")");
    s.time_s.push_back(e.nav.time_s);
    const ErrorMatrix f = system_matrix(scenario_linearization_point(e), config);
    s.f.push_back(s.layout.select(f));
    if (k + 1 < trajectory.size())
      s.phi.push_back(s.layout.select(
          transition_first_order(f, trajectory[k + 1].nav.time_s - e.nav.time_s)));
    Eigen::Index row = 0;
    if (options.observe_position) {
      h_full.middleRows(row, kAxes) = observation_position(e.nav, options.lever_arm_b_m);
      row += kAxes;
    }
    if (options.observe_velocity)
      h_full.middleRows(row, kAxes) =
          observation_velocity(e.nav, e.omega_ib_b_radps, options.lever_arm_b_m);
    s.h.push_back(s.layout.select_columns(h_full));
  }
  return s;
}

Eigen::MatrixXd observability_matrix(const SystemSequence& system) {
  require(!system.h.empty(), "observability_matrix: empty system sequence");
  return build_xi<double>(system);
}

StructureGraphResult structure_graph_test(const SystemSequence& system) {
  return StructureGraph(system.f, system.h, system.layout.names(), system.output_names).test();
}

ObservabilityResult analyse_observability(const SystemSequence& system,
                                          const ObservabilityOptions& options) {
  options.validate();
  require(!system.h.empty(), "analyse_observability: empty system sequence");
  const int n = system.layout.size();
  const ErrorVector sigma_all = options.scaling.sigma();
  Eigen::VectorXd sigma(n);
  for (int j = 0; j < n; ++j) sigma(j) = sigma_all(system.layout.indices()[static_cast<std::size_t>(j)]);

  const ExtendedMatrix xi = build_xi<Extended>(system) * sigma.cast<Extended>().asDiagonal();
  const Eigen::JacobiSVD<ExtendedMatrix> svd(xi, Eigen::ComputeFullV);
  const auto& sv = svd.singularValues();
  const Extended largest = sv.size() > 0 ? sv(0) : Extended(0);

  ObservabilityResult r;
  r.state_names = system.layout.names();
  r.states = n;
  r.relative_threshold = options.relative_threshold;
  r.exact_relative_tolerance = ObservabilityOptions::exact_relative_tolerance();
  r.relative_singular_values = Eigen::VectorXd::Zero(n);
  for (Eigen::Index i = 0; i < sv.size(); ++i) {
    const double rel = largest > 0 ? static_cast<double>(sv(i) / largest) : 0.0;
    r.relative_singular_values(i) = rel;
    if (rel > r.relative_threshold) ++r.rank;
    if (rel > r.exact_relative_tolerance) ++r.exact_rank;
  }
  r.rank_deficiency = n - r.rank;
  r.exact_rank_deficiency = n - r.exact_rank;

  const Eigen::MatrixXd v = svd.matrixV().cast<double>();
  const auto physical = [&](int first) -> Eigen::MatrixXd {
    return sigma.asDiagonal() * v.rightCols(n - first);
  };
  r.unobservable = describe_subspace(physical(r.rank), sigma, r.state_names, &r.unobservable_basis);
  r.exact_unobservable =
      describe_subspace(physical(r.exact_rank), sigma, r.state_names, &r.exact_unobservable_basis);
  return r;
}

std::vector<std::string> describe_subspace(const Eigen::MatrixXd& basis,
                                           const Eigen::VectorXd& sigma,
                                           const std::vector<std::string>& names,
                                           Eigen::MatrixXd* echelon) {
  const Eigen::Index n = basis.rows();
  require(sigma.size() == n && static_cast<Eigen::Index>(names.size()) == n,
          "describe_subspace: basis, sigma and names disagree in size");
  // Rows of m: the basis in scaled coordinates, orthonormalised.
  Eigen::MatrixXd z = sigma.cwiseInverse().asDiagonal() * basis;
  if (z.cols() > 0) {
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(z);
    z = qr.householderQ() * Eigen::MatrixXd::Identity(n, z.cols());
  }
  Eigen::MatrixXd m = z.transpose();
  const Eigen::Index r = m.rows();
  std::vector<Eigen::Index> pivots;
  Eigen::Index row = 0;
  for (Eigen::Index col = 0; col < n && row < r; ++col) {
    Eigen::Index best = row;
    for (Eigen::Index i = row + 1; i < r; ++i)
      if (std::abs(m(i, col)) > std::abs(m(best, col))) best = i;
    const double largest = m.bottomRightCorner(r - row, n - col).cwiseAbs().maxCoeff();
    if (std::abs(m(best, col)) <= kPivotTolerance * largest) continue;
    m.row(row).swap(m.row(best));
    m.row(row) /= m(row, col);
    for (Eigen::Index i = 0; i < r; ++i)
      if (i != row) m.row(i) -= m(i, col) * m.row(row);
    pivots.push_back(col);
    ++row;
  }

  std::vector<std::string> out;
  Eigen::MatrixXd result = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(pivots.size()));
  for (std::size_t k = 0; k < pivots.size(); ++k) {
    const auto kk = static_cast<Eigen::Index>(k);
    const Eigen::Index piv = pivots[k];
    for (Eigen::Index j = 0; j < n; ++j) result(j, kk) = sigma(j) * m(kk, j) / sigma(piv);
    result(piv, kk) = 1.0;  // physical units, pivot coefficient 1
    const double floor = kCoefficientFloor * m.row(kk).cwiseAbs().maxCoeff();
    std::ostringstream text;
    text << names[static_cast<std::size_t>(piv)];
    for (Eigen::Index j = 0; j < n; ++j) {
      if (j == piv || std::abs(m(kk, j)) < floor) continue;
      const double c = result(j, kk);
      const std::string mag = format_coefficient(std::abs(c));
      text << (c < 0 ? " - " : " + ") << (mag == "1" ? "" : mag + " ")
           << names[static_cast<std::size_t>(j)];
    }
    out.push_back(text.str());
  }
  if (echelon) *echelon = result;
  return out;
}

std::array<bool, 3> parse_axes(std::string_view text, std::string_view axes) {
  require(axes.size() == 3, "parse_axes: three axis letters expected");
  std::string t(text);
  for (char& c : t) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::array<bool, 3> out{false, false, false};
  const std::string accepted = "'none' or a subset of " + std::string(axes);
  require(!t.empty(), "axes: empty value, expected " + accepted);
  if (t == "none" || t == "-") return out;
  for (char c : t) {
    bool found = false;
    for (std::size_t i = 0; i < 3; ++i) {
      if (std::tolower(static_cast<unsigned char>(axes[i])) != c) continue;
      require(!out[i], "axes '" + std::string(text) + "': letter '" + std::string(1, axes[i]) +
                           "' given twice");
      out[i] = true;
      found = true;
    }
    require(found, "axes '" + std::string(text) + "': expected " + accepted);
  }
  return out;
}

std::string axes_label(const std::array<bool, 3>& active, std::string_view axes,
                       std::string_view none) {
  std::string s;
  for (std::size_t i = 0; i < 3; ++i)
    if (active[i]) s += axes[i];
  return s.empty() ? std::string(none) : s;
}

std::string_view model_name(ErrorModelKind kind) {
  return kind == ErrorModelKind::kSimplified ? "simplified" : "full";
}

ErrorModelKind parse_model(std::string_view text) {
  std::string t(text);
  for (char& c : t) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (t == "simplified") return ErrorModelKind::kSimplified;
  if (t == "full") return ErrorModelKind::kFull;
  throw std::invalid_argument("model '" + std::string(text) + "': expected simplified or full");
}

std::vector<StateSelection> study_selections() {
  constexpr std::array<bool, 3> kNone{false, false, false};
  constexpr std::array<bool, 3> kAll{true, true, true};
  const std::array<std::array<bool, 3>, 4> ba_sets{kNone, {true, true, false}, {false, false, true}, kAll};
  const std::array<std::array<bool, 3>, 2> bg_sets{kNone, kAll};
  const std::array<std::array<bool, 3>, 4> dg_sets{kNone, {true, true, false}, {false, false, true}, kAll};
  std::vector<StateSelection> rows;
  StateSelection first;
  first.psi = {true, true, false};
  first.ba = first.bg = first.dg = kNone;
  rows.push_back(first);
  for (const auto& ba : ba_sets)
    for (const auto& bg : bg_sets)
      for (const auto& dg : dg_sets) {
        StateSelection s;
        s.psi = kAll;
        s.ba = ba;
        s.bg = bg;
        s.dg = dg;
        rows.push_back(s);
      }
  return rows;
}

StudyTable run_observability_study(const ScenarioSetup& setup,
                                   const ObservabilityOptions& options) {
  setup.validate();
  options.validate();
  StudyTable table;
  table.setup = setup;
  table.options = options;
  const std::vector<StateSelection> selections = study_selections();
  table.rows.resize(selections.size());
  for (std::size_t r = 0; r < selections.size(); ++r) table.rows[r].states = selections[r];
  for (std::size_t si = 0; si < 4; ++si) {
    const std::vector<ScenarioEpoch> trajectory =
        scenario_trajectory(kAllObservabilityScenarios[si], setup);
    for (std::size_t r = 0; r < selections.size(); ++r)
      for (std::size_t mi = 0; mi < 2; ++mi) {
        const SystemSequence sys =
            system_sequence(trajectory, study_model_config(selections[r], kStudyModels[mi]), options);
        StudyCell& cell = table.rows[r].cells[si][mi];
        cell.algebraic = analyse_observability(sys, options);
        cell.graph = structure_graph_test(sys);
      }
  }
  return table;
}

std::string study_markdown(const StudyTable& table) {
  std::ostringstream out;
  const auto write = [&](bool exact) {
    out << "| ψ | b_a | b_ω | δg | n | S1 | S2 | S3 | S4 |\n";
    out << "|---|---|---|---|---|---|---|---|---|\n";
    for (const StudyRow& row : table.rows) {
      out << "| " << axes_label(row.states.psi, "NED") << " | " << axes_label(row.states.ba, "xyz")
          << " | " << axes_label(row.states.bg, "xyz") << " | " << axes_label(row.states.dg, "NED")
          << " | " << row.cells[0][0].algebraic.states << " |";
      for (const auto& scenario : row.cells) {
        const ObservabilityResult& s = scenario[0].algebraic;
        const ObservabilityResult& f = scenario[1].algebraic;
        out << ' ' << (exact ? s.exact_rank_deficiency : s.rank_deficiency) << " / "
            << (exact ? f.exact_rank_deficiency : f.rank_deficiency) << " |";
      }
      out << '\n';
    }
  };
  const ScenarioSetup& su = table.setup;
  out << "Rank deficiency r = n − rank(Ξ), cells simplified / full; latitude " << su.lat_deg
      << "°, " << su.h_m << " m, " << su.speed_mps << " m/s north, dt = " << su.dt_s
      << " s over " << su.window_s << " s; position and velocity observed every epoch.\n\n";
  out << "Practical rank (states scaled by a-priori σ, singular values above "
      << format_coefficient(table.options.relative_threshold) << " of the largest):\n\n";
  write(false);
  out << "\nExact rank (singular values above "
      << format_coefficient(ObservabilityOptions::exact_relative_tolerance())
      << " of the largest, extended precision):\n\n";
  write(true);
  return out.str();
}

}  // namespace strapgrav
