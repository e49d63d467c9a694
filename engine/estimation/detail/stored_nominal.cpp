#include "engine/estimation/detail/stored_nominal.hpp"

namespace strapgrav::detail {

StoredNominal pack_nominal(const NavState& nav, const AuxiliaryState& aux, std::uint8_t flags) {
  StoredNominal s{};
  s.time_s = nav.time_s;
  s.lat_rad = nav.lat_rad;
  s.lon_rad = nav.lon_rad;
  s.h_m = nav.h_m;
  for (int i = 0; i < 3; ++i) s.vel[i] = nav.vel_ned_mps(i);
  s.q[0] = nav.q_nb.w();
  s.q[1] = nav.q_nb.x();
  s.q[2] = nav.q_nb.y();
  s.q[3] = nav.q_nb.z();
  const AuxVector a = aux.to_vector();
  for (int i = 0; i < kNumAuxStates; ++i) s.aux[i] = a(i);
  s.measurements = flags;
  return s;
}

void unpack_nominal(const StoredNominal& s, NavState& nav, AuxiliaryState& aux) {
  nav.time_s = s.time_s;
  nav.lat_rad = s.lat_rad;
  nav.lon_rad = s.lon_rad;
  nav.h_m = s.h_m;
  nav.vel_ned_mps = Eigen::Vector3d(s.vel[0], s.vel[1], s.vel[2]);
  nav.q_nb = Eigen::Quaterniond(s.q[0], s.q[1], s.q[2], s.q[3]);
  AuxVector a;
  for (int i = 0; i < kNumAuxStates; ++i) a(i) = s.aux[i];
  aux = AuxiliaryState::from_vector(a);
}

}  // namespace strapgrav::detail
