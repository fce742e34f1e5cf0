// Cundall local non-viscous damping (Cundall 1987), shared by the integration (forces.cpp) and the energy
// ledger (energy.cpp), which recomputes the same term to account the work it removes.
#pragma once
#include <cmath>

#include "solver/types.hpp"

namespace cp {

inline double damping_sign(double v) { return (v > 0) - (v < 0); }

// Per degree of freedom: F_d = -delta |F| sign(v), with the half-step velocities (PFC centred differences) or,
// at a LAMMPS start, the full-step ones. F and T become F + F_d and T + T_d.
inline void cundall_damping(Vec3& F, Vec3& T, const Vec3& v, const Vec3& w, double delta) {
  for (int c = 0; c < 3; ++c) {
    F[c] -= delta * std::abs(F[c]) * damping_sign(v[c]);
    T[c] -= delta * std::abs(T[c]) * damping_sign(w[c]);
  }
}

}  // namespace cp
