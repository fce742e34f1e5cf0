// Grain failure criterion of Russell & Muir Wood (2009), as used by Ciantia et al. (2016) eqs 1, 2, 5–7.
//   eq 1:   F >= sigma_lim pi r_H^2
//   eq 5:   r_H = (3 F r' / (4 E'))^{1/3}
//   eqs 6-7: r' = (1/r1 + 1/r2)^{-1},  E' = ((1 - nu1^2)/E1 + (1 - nu2^2)/E2)^{-1}
// Substituting eq 5 into eq 1 and solving for F gives the closed form used here (no cube root per contact):
//   F_lim = pi^3 sigma_lim^3 (3 r' / (4 E'))^2.
// eq 2 (size effect): mean sigma_lim = sigma_lim0 (d / d0)^{-3/m}; sigma_lim ~ Normal(mean, (var mean)^2).
#pragma once
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "solver/material.hpp"
#include "solver/rng.hpp"
#include "solver/types.hpp"

namespace cp {

struct CrushCriterion {
  // eq 6
  static double r_prime(double r1, double r2) { return r1 * r2 / (r1 + r2); }
  // eq 7, two grains
  static double e_prime(const Material& a, const Material& b) {
    return 1.0 / ((1 - a.nu * a.nu) / a.E() + (1 - b.nu * b.nu) / b.E());
  }
  // eq 7 against a wall: a rigid wall (infinite E) leaves E' = E/(1 - nu^2); r' = r_ball (flat wall, eq 6).
  static double e_prime_wall(const Material& a, const WallMaterial& w) { return 1.0 / inverse_e_prime_wall(a, w); }
  // Closed form of eqs 1 + 5: the force at which a grain of strength sigma_lim fails at this contact.
  static double limit_force(double sigma_lim, double rprime, double eprime) {
    const double c = 3.0 * rprime / (4.0 * eprime);
    return kPi * kPi * kPi * sigma_lim * sigma_lim * sigma_lim * c * c;
  }
  // eq 5, for reporting only.
  static double hertz_radius(double F, double rprime, double eprime) { return std::cbrt(3.0 * F * rprime / (4.0 * eprime)); }
};

// eq 2: mean strength of a grain of diameter d.
inline double mean_strength(double sigma_lim0, double d, double d0, double m) {
  return sigma_lim0 * std::pow(d / d0, -3.0 / m);
}

// One strength draw per grain id from the counter stream kStreamStrength: order and thread independent.
// sigma_lim = mean (1 + var z), z standard normal (paper §2.1: normal, mean of eq 2, coefficient of variation
// var), truncated symmetrically at |z| <= truncation (> 0; the mean stays that of eq 2) and always at
// sigma_lim > 0. Rejected draws are redrawn from counters id + k 2^40, k = 1, 2, ... (ids stay far below 2^40).
// Why truncate (issue 10): F_lim grows as sigma_lim^3, so the untruncated low tail (var 0.35: 1 % of grains
// below 0.2 of the mean, F_lim < 1 % of the mean's) broke grains during the 1 MPa confinement, far below any
// stress at which the paper's specimens crush. truncation <= 0: only non-positive draws are rejected.
inline double draw_strength(uint64_t seed, uint64_t id, double mean, double var, double truncation = 0) {
  for (uint64_t k = 0; k < 1000; ++k) {
    const double z = normal01(seed, kStreamStrength, id + (k << 40));
    const double s = mean * (1.0 + var * z);
    if (s > 0 && (truncation <= 0 || std::abs(z) <= truncation)) return s;
  }
  throw InputError("crushing: no admissible strength in 1000 draws (is var >> 1 or truncation tiny?)");
}

}  // namespace cp
