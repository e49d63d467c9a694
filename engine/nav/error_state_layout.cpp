#include "engine/nav/error_state_layout.hpp"

#include <stdexcept>

#include "engine/nav/error_model_config.hpp"

namespace strapgrav {

namespace {

constexpr std::array<std::string_view, kNumErrorStates> kStateNames = {
    "dr_n",  "dr_e",  "dr_d",  "dv_n",  "dv_e",  "dv_d",  "psi_n", "psi_e",
    "psi_d", "ba_x",  "ba_y",  "ba_z",  "bg_x",  "bg_y",  "bg_z",  "dg_n",
    "dg_e",  "dg_d",  "dg1_n", "dg1_e", "dg1_d", "dg2_n", "dg2_e", "dg2_d"};

}  // namespace

StateMask active_mask(const ErrorModelConfig& c) {
  StateMask m{};
  for (int i = 0; i < 6; ++i) m[static_cast<std::size_t>(i)] = true;
  const bool gm3 = c.gravity.kind == GravityProcessKind::kGaussMarkov3;
  for (std::size_t i = 0; i < 3; ++i) {
    m[es::kAtt + i] = c.states.psi[i];
    m[es::kBa + i] = c.states.ba[i];
    m[es::kBg + i] = c.states.bg[i];
    m[es::kDg + i] = c.states.dg[i];
    m[es::kDg1 + i] = c.states.dg[i] && gm3;
    m[es::kDg2 + i] = c.states.dg[i] && gm3;
  }
  return m;
}

ErrorStateLayout::ErrorStateLayout(const ErrorModelConfig& config)
    : ErrorStateLayout(active_mask(config)) {}

ErrorStateLayout::ErrorStateLayout(const StateMask& mask) : mask_(mask) {
  for (int i = 0; i < kNumErrorStates; ++i)
    if (mask_[static_cast<std::size_t>(i)]) indices_.push_back(i);
}

Eigen::MatrixXd ErrorStateLayout::select(const ErrorMatrix& m) const {
  const Eigen::Index n = size();
  Eigen::MatrixXd out(n, n);
  for (Eigen::Index r = 0; r < n; ++r)
    for (Eigen::Index c = 0; c < n; ++c)
      out(r, c) = m(indices_[static_cast<std::size_t>(r)], indices_[static_cast<std::size_t>(c)]);
  return out;
}

Eigen::MatrixXd ErrorStateLayout::select_columns(const Eigen::MatrixXd& m) const {
  if (m.cols() != kNumErrorStates)
    throw std::invalid_argument("ErrorStateLayout::select_columns: matrix has " +
                                std::to_string(m.cols()) + " columns, expected 24");
  Eigen::MatrixXd out(m.rows(), size());
  for (Eigen::Index c = 0; c < out.cols(); ++c)
    out.col(c) = m.col(indices_[static_cast<std::size_t>(c)]);
  return out;
}

std::vector<std::string> ErrorStateLayout::names() const {
  std::vector<std::string> out;
  out.reserve(indices_.size());
  for (int i : indices_) out.emplace_back(name(i));
  return out;
}

std::string_view ErrorStateLayout::name(int i) {
  if (i < 0 || i >= kNumErrorStates)
    throw std::out_of_range("ErrorStateLayout::name: index " + std::to_string(i));
  return kStateNames[static_cast<std::size_t>(i)];
}

}  // namespace strapgrav
