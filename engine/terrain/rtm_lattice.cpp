// The lazily filled, trilinearly interpolated lattice of RTM effects.
#include "engine/terrain/rtm_lattice.hpp"

#include <cmath>
#include <cstring>
#include <iomanip>
#include <sstream>
#include <vector>

namespace strapgrav {

RtmLatticeSpacing default_lattice_spacing(const RtmModel& model) {
  return {model.fine().dlat_deg, model.fine().dlon_deg, 100.0};
}

namespace {

constexpr std::string_view kMagic = "strapgrav-rtm-lattice 1\n";

/// FNV-1a over raw bytes.
void fnv(std::uint64_t& h, const void* p, std::size_t n) {
  const auto* b = static_cast<const unsigned char*>(p);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= b[i];
    h *= 1099511628211ULL;
  }
}

void fnv_double(std::uint64_t& h, double v) { fnv(h, &v, sizeof v); }

}  // namespace

std::string rtm_cache_key(const RtmModel& model, RtmLatticeSpacing spacing) {
  std::uint64_t h = 1469598103934665603ULL;
  const DemGrid& f = model.fine();
  fnv(h, f.height_m.data(), f.height_m.size() * sizeof(double));
  for (double v : {f.south_deg, f.west_deg, f.dlat_deg, f.dlon_deg, static_cast<double>(f.rows), static_cast<double>(f.cols)})
    fnv_double(h, v);
  const RtmSettings& s = model.settings();
  for (double v : {s.density_kg_m3, s.radius_km, s.fine_arcsec, s.reference_arcmin, s.prism_factor, s.pm_factor, spacing.dlat_deg,
                   spacing.dlon_deg, spacing.dh_m})
    fnv_double(h, v);
  std::ostringstream o;
  o << std::hex << std::setw(16) << std::setfill('0') << h;
  return o.str();
}

RtmLatticeCache::RtmLatticeCache(const RtmModel& model, RtmLatticeSpacing spacing)
    : model_(model), spacing_(spacing), key_(rtm_cache_key(model, spacing)) {}

namespace {
constexpr std::int64_t kOff = 1 << 20;  ///< index offset of the keys: 21 bits per index, ±10⁶ nodes per axis
constexpr std::size_t kRecord = 3 * sizeof(std::int64_t) + 3 * sizeof(double);
}  // namespace

std::string RtmLatticeCache::serialize() const {
  std::string out(kMagic);
  out.append(key_).push_back('\n');
  const std::uint64_t n = nodes_.size();
  out.append(reinterpret_cast<const char*>(&n), sizeof n);
  for (const auto& [key, v] : nodes_) {
    const std::int64_t idx[3] = {static_cast<std::int64_t>(key >> 42) - kOff,
                                 static_cast<std::int64_t>((key >> 21) & 0x1FFFFF) - kOff,
                                 static_cast<std::int64_t>(key & 0x1FFFFF) - kOff};
    out.append(reinterpret_cast<const char*>(idx), sizeof idx);
    out.append(reinterpret_cast<const char*>(v.data()), 3 * sizeof(double));
  }
  return out;
}

bool RtmLatticeCache::deserialize(std::string_view bytes) {
  const std::string head = std::string(kMagic) + key_ + "\n";
  if (bytes.substr(0, head.size()) != head || bytes.size() < head.size() + sizeof(std::uint64_t)) return false;
  std::uint64_t n = 0;
  std::memcpy(&n, bytes.data() + head.size(), sizeof n);
  const std::size_t body = head.size() + sizeof n;
  if (n > (bytes.size() - body) / kRecord || bytes.size() != body + n * kRecord) return false;
  for (std::uint64_t r = 0; r < n; ++r) {
    const char* p = bytes.data() + body + r * kRecord;
    std::int64_t idx[3];
    Eigen::Vector3d v;
    std::memcpy(idx, p, sizeof idx);
    std::memcpy(v.data(), p + sizeof idx, 3 * sizeof(double));
    const std::uint64_t key = (static_cast<std::uint64_t>(idx[0] + kOff) << 42) |
                              (static_cast<std::uint64_t>(idx[1] + kOff) << 21) | static_cast<std::uint64_t>(idx[2] + kOff);
    nodes_.emplace(key, v);
  }
  return true;
}

const Eigen::Vector3d& RtmLatticeCache::node(std::int64_t i, std::int64_t j, std::int64_t k) {
  const std::uint64_t key = (static_cast<std::uint64_t>(i + kOff) << 42) | (static_cast<std::uint64_t>(j + kOff) << 21) |
                            static_cast<std::uint64_t>(k + kOff);
  auto it = nodes_.find(key);
  if (it != nodes_.end()) return it->second;
  const Eigen::Vector3d v = model_.effect_mgal(static_cast<double>(i) * spacing_.dlat_deg,
                                               static_cast<double>(j) * spacing_.dlon_deg,
                                               static_cast<double>(k) * spacing_.dh_m);
  return nodes_.emplace(key, v).first->second;
}

Eigen::Vector3d RtmLatticeCache::effect_mgal(double lat_deg, double lon_deg, double h_m) {
  const double fi = lat_deg / spacing_.dlat_deg, fj = lon_deg / spacing_.dlon_deg, fk = h_m / spacing_.dh_m;
  const auto i = static_cast<std::int64_t>(std::floor(fi)), j = static_cast<std::int64_t>(std::floor(fj)),
             k = static_cast<std::int64_t>(std::floor(fk));
  const double u = fi - static_cast<double>(i), v = fj - static_cast<double>(j), w = fk - static_cast<double>(k);
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int c = 0; c < 2; ++c) {
        const double wt = (a ? u : 1.0 - u) * (b ? v : 1.0 - v) * (c ? w : 1.0 - w);
        if (wt != 0.0) g += wt * node(i + a, j + b, k + c);
      }
  return g;
}

}  // namespace strapgrav
