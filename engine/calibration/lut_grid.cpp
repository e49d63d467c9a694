// Sample spaces and the regular grid of the look-up tables (see lut_grid.hpp).
#include "engine/calibration/lut_grid.hpp"

#include <algorithm>
#include <utility>

#include "engine/core/error.hpp"

namespace strapgrav {

std::string to_string(SampleSpace s) {
  switch (s) {
    case SampleSpace::T: return "T";
    case SampleSpace::TS: return "TS";
    case SampleSpace::TRP: return "TRP";
    case SampleSpace::TPS: return "TPS";
    case SampleSpace::TRS: return "TRS";
  }
  return "TRP";
}

SampleSpace sample_space_from_string(const std::string& s) {
  for (SampleSpace x : {SampleSpace::T, SampleSpace::TS, SampleSpace::TRP, SampleSpace::TPS, SampleSpace::TRS})
    if (to_string(x) == s) return x;
  throw InputError("lut: unknown sample space \"" + s + "\" (known: T, TS, TRP, TPS, TRS)");
}

std::string sample_space_axes(SampleSpace s, bool with_reading) {
  std::string a = to_string(s);
  if (!with_reading) a.erase(std::remove(a.begin(), a.end(), 'S'), a.end());
  return a;
}

// ----------------------------------------------------------------------------

RegularGrid::RegularGrid(std::vector<GridAxis> axes, int components) : axes_(std::move(axes)), comps_(components) {
  if (axes_.empty() || axes_.size() > 3) throw InputError("lut grid: 1 to 3 axes");
  if (comps_ < 1) throw InputError("lut grid: at least one component");
  nodes_ = 1;
  for (std::size_t k = 0; k < axes_.size(); ++k) {
    if (axes_[k].count < 1) throw InputError("lut grid: axis count must be >= 1");
    if (!(axes_[k].step > 0.0)) throw InputError("lut grid: axis step must be > 0");
    stride_[k] = nodes_;
    nodes_ *= static_cast<std::size_t>(axes_[k].count);
  }
  values.assign(nodes_ * static_cast<std::size_t>(comps_), 0.0);
  covered.assign(nodes_, 1);
}

std::size_t RegularGrid::node_index(const std::array<int, 3>& idx) const {
  std::size_t n = 0;
  for (std::size_t k = 0; k < axes_.size(); ++k) n += static_cast<std::size_t>(idx[k]) * stride_[k];
  return n;
}

std::array<int, 3> RegularGrid::node_indices(std::size_t node) const {
  std::array<int, 3> idx{0, 0, 0};
  for (std::size_t k = 0; k < axes_.size(); ++k) {
    idx[k] = static_cast<int>(node % static_cast<std::size_t>(axes_[k].count));
    node /= static_cast<std::size_t>(axes_[k].count);
  }
  return idx;
}

double RegularGrid::coordinate(std::size_t node, int k) const {
  const auto idx = node_indices(node);
  const GridAxis& a = axes_[static_cast<std::size_t>(k)];
  return a.min + a.step * idx[static_cast<std::size_t>(k)];
}

unsigned RegularGrid::interpolate(const double* x, double* out) const {
  if (axes_.size() == 3 && comps_ == 3) return interpolate3(x, out);
  unsigned flags = 0;
  std::size_t base = 0;
  double w[3] = {0.0, 0.0, 0.0};
  std::size_t st[3] = {0, 0, 0};
  const std::size_t d = axes_.size();
  for (std::size_t k = 0; k < d; ++k) {
    const GridAxis& a = axes_[k];
    const double last = static_cast<double>(a.count - 1);
    double u = (x[k] - a.min) / a.step;
    if (!(u >= 0.0)) {  // below, or NaN
      if (!(u >= -kGridRangeTolerance)) flags |= 1u << k;
      u = 0.0;
    } else if (u > last) {
      if (u > last + kGridRangeTolerance) flags |= 1u << k;
      u = last;
    }
    if (a.count == 1) continue;
    auto i = static_cast<std::size_t>(u);
    if (i >= static_cast<std::size_t>(a.count - 1)) i = static_cast<std::size_t>(a.count - 2);
    w[k] = u - static_cast<double>(i);
    st[k] = stride_[k];
    base += i * stride_[k];
  }
  const auto comps = static_cast<std::size_t>(comps_);
  for (std::size_t c = 0; c < comps; ++c) out[c] = 0.0;
  const unsigned corners = 1u << d;
  for (unsigned corner = 0; corner < corners; ++corner) {
    double wt = 1.0;
    std::size_t idx = base;
    for (std::size_t k = 0; k < d; ++k) {
      if ((corner >> k) & 1u) {
        wt *= w[k];
        idx += st[k];
      } else {
        wt *= 1.0 - w[k];
      }
    }
    if (wt == 0.0) continue;
    if (covered[idx] == 0) flags |= kGridUncoveredBit;
    const double* v = &values[idx * comps];
    for (std::size_t c = 0; c < comps; ++c) out[c] += wt * v[c];
  }
  return flags;
}

unsigned RegularGrid::interpolate3(const double* x, double* out) const {
  // The TRP case (3 axes, 3 components) unrolled: what processing calls per sample.
  unsigned flags = 0;
  std::size_t base = 0;
  double w[3];
  std::size_t st[3];
  for (std::size_t k = 0; k < 3; ++k) {
    const GridAxis& a = axes_[k];
    const double last = static_cast<double>(a.count - 1);
    double u = (x[k] - a.min) / a.step;
    if (!(u >= 0.0)) {
      if (!(u >= -kGridRangeTolerance)) flags |= 1u << k;
      u = 0.0;
    } else if (u > last) {
      if (u > last + kGridRangeTolerance) flags |= 1u << k;
      u = last;
    }
    if (a.count == 1) {
      w[k] = 0.0;
      st[k] = 0;
      continue;
    }
    auto i = static_cast<std::size_t>(u);
    if (i >= static_cast<std::size_t>(a.count - 1)) i = static_cast<std::size_t>(a.count - 2);
    w[k] = u - static_cast<double>(i);
    st[k] = stride_[k];
    base += i * stride_[k];
  }
  const double w0[2] = {1.0 - w[0], w[0]}, w1[2] = {1.0 - w[1], w[1]}, w2[2] = {1.0 - w[2], w[2]};
  double o0 = 0.0, o1 = 0.0, o2 = 0.0;
  for (int c2 = 0; c2 < 2; ++c2)
    for (int c1 = 0; c1 < 2; ++c1)
      for (int c0 = 0; c0 < 2; ++c0) {
        const std::size_t idx = base + (c0 != 0 ? st[0] : 0) + (c1 != 0 ? st[1] : 0) + (c2 != 0 ? st[2] : 0);
        const double wt = w0[c0] * w1[c1] * w2[c2];
        const double* v = &values[idx * 3];
        o0 += wt * v[0];
        o1 += wt * v[1];
        o2 += wt * v[2];
        if (covered[idx] == 0 && wt != 0.0) flags |= kGridUncoveredBit;
      }
  out[0] = o0;
  out[1] = o1;
  out[2] = o2;
  return flags;
}

}  // namespace strapgrav
