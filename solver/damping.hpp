// Cundall local non-viscous damping (Cundall 1987), shared by the integration (forces.cpp) and the energy
// ledger (energy.cpp), which recomputes the same term to account the work it removes.
#pragma once
#include <cmath>

#include "solver/types.hpp"

namespace cp {

inline double damping_sign(double v) { return (v > 0) - (v < 0); }

// Per degree of freedom: F_d = -delta |F| sign(v), with the half-step velocities (PFC centred differences) or,
// at a LAMMPS start, the full-step ones. F and T become F + F_d and T + T_d.
// delta |F| sign(v) as copysign(delta |F|, v) times (v != 0): the same bits as the product by the sign for any
// v but NaN (delta |F| >= 0, so times +-1 is exact and times 0 is +0), without the integer sign's conversions.
// At v = +-0 it is +-0: F - (+-0) = F, as F is a sum that started at +0 and so is never -0.
inline double damping_term(double f, double v, double delta) {
  return std::copysign(delta * std::abs(f), v) * (double)(v != 0);
}
inline void cundall_damping(Vec3& F, Vec3& T, const Vec3& v, const Vec3& w, double delta) {
  for (int c = 0; c < 3; ++c) {
    F[c] -= damping_term(F[c], v[c], delta);
    T[c] -= damping_term(T[c], w[c], delta);
  }
}

}  // namespace cp
