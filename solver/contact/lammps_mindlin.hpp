// LAMMPS-compatible Hertz–Mindlin: the contact of LAMMPS GRANULAR (29 Sep 2021) `pair_style granular`
// `hertz/material E 0 nu damping viscoelastic tangential <mindlin|mindlin/force> NULL 0 mu` and of
// `fix wall/gran[/region] granular hertz k_n 0 tangential <mindlin|mindlin/force> k_t 0 mu`, without damping,
// written in LAMMPS's operation order (src/GRANULAR/pair_granular.cpp, PairGranular::compute) so that both
// codes agree to round-off. Registry rows "lammps_mindlin" (kForce = false) and "lammps_mindlin_force" (true).
//   Normal:     F_n = k_n a U, a = sqrt(R* U), k_n = 4/3 E*                 (Hertz; same as the paper's eq 3)
//   Tangential: k_t = 8 G* a (Mindlin);
//     mindlin       history h = tangential displacement, h += v_t dt, F_t = -k_t(a) h: the force re-scales with
//                   the current contact radius (LAMMPS TANGENTIAL_MINDLIN);
//     mindlin/force history h = tangential force, h -= k_t(a) v_t dt, F_t = h (incremental, as PFC);
//     Coulomb: if |F_t| > mu |F_n|, F_t -> mu |F_n| F_t/|F_t| and h follows (h = -F_t/k_t or h = F_t).
// Conventions that differ from the paper's PFC form (hertz_mindlin.hpp):
//   - slip velocity v_t = (v_i - v_j)_t - (r_i w_i + r_j w_j) x n: the full radii, not r - U/2;
//     pair torque arm r - U/2 (as PFC); at walls both the slip arm and the torque arm are the full radius R;
//   - history frame: h is projected onto the tangent plane (magnitude kept) only when |h.n| exceeds 1e-10 of
//     the Coulomb limit (|h.n| k_t for displacements), so a small normal component survives in h and in F_t;
//   - mixing of two materials: 1/E* = sum (1-nu^2)/E, 1/G* = sum 2(2-nu)(1+nu)/E (LAMMPS mix_stiffnessE/G; an
//     explicit pair_coeff i j in LAMMPS), friction min(mu_a, mu_b) as the paper.
#pragma once
#include <algorithm>
#include <cmath>

#include "solver/contact/law.hpp"

namespace cp {

template <bool kForce>
struct LammpsMindlinLaw {
  static constexpr const char* kHistory = kForce ? "tangential elastic force [N]" : "tangential displacement [m]";
  static constexpr double kFrameEpsilon = 1e-10;  // LAMMPS EPSILON of the frame update

  // v = {k_n coefficient 4/3 E*, k_t coefficient 8 G*, mu}: F_n = v0 U a, k_t = v1 a.
  static LawParams params(const Material& a, double mu_a, const Material& b, double mu_b) {
    const double Ea = a.E(), Eb = b.E();
    const double Es = 1 / ((1 - a.nu * a.nu) / Ea + (1 - b.nu * b.nu) / Eb);                       // mix_stiffnessE
    const double Gs = 1 / ((2 * (2 - a.nu) * (1 + a.nu) / Ea) + (2 * (2 - b.nu) * (1 + b.nu) / Eb));  // mix_stiffnessG
    return {{(4.0 / 3.0) * Es, 8 * Gs, std::min(mu_a, mu_b)}};
  }
  // Walls: LAMMPS is given k_n = 4/3 E* and k_t = 8 G* of the grain-wall pair explicitly.
  static LawParams wall_params(const WallConstants& c) { return {{(4.0 / 3.0) * c.Estar, 8.0 * c.Gstar, c.mu}}; }
  static double normal_force(double U, double Rstar, const double* prm) { return prm[0] * U * std::sqrt(U * Rstar); }

  // The tangential part shared by pairs and walls, from the slip velocity vtr onwards (LAMMPS order).
  // In: n, F_n, a, old history h0, k_t coefficient, mu; out: h, F_t; returns "sliding".
  // kEnergy (the energy ledger): en[1..3] = tangential spring energy |F_t|^2 / (2 k_t), that of the old (rotated)
  // history at the new k_t, and the energy the Coulomb cap dissipates, mu F_n (|F_tr| - mu F_n) / k_t, as in
  // hertz_mindlin.hpp; the caller sets en[0].
  template <bool kUpdate, bool kEnergy = false>
  [[gnu::always_inline]] static inline bool tangential(const double n[3], double fn, double a, const double vtr[3],
                                                       const double h0[3], double ktc, double mu, double dt,
                                                       double h[3], double fs[3], double* en = nullptr) {
    const double Fscrit = mu * std::abs(fn);
    const double kt = ktc * a;
    for (int c = 0; c < 3; ++c) h[c] = h0[c];
    if constexpr (kUpdate) {
      // Rotate into the tangent plane keeping the magnitude, only past the threshold (Luding 2008 eq 17).
      const double rsht = h0[0] * n[0] + h0[1] * n[1] + h0[2] * n[2];
      const bool frame = kForce ? std::abs(rsht) > kFrameEpsilon * Fscrit : std::abs(rsht) * kt > kFrameEpsilon * Fscrit;
      const double shrmag = std::sqrt(h0[0] * h0[0] + h0[1] * h0[1] + h0[2] * h0[2]);
      double p[3];
      for (int c = 0; c < 3; ++c) p[c] = h0[c] - rsht * n[c];
      const double prjmag = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
      const double scalefac = prjmag > 0 ? shrmag / (prjmag > 0 ? prjmag : 1.0) : 0.0;
      for (int c = 0; c < 3; ++c) h[c] = frame ? p[c] * scalefac : h0[c];
      if constexpr (kEnergy) {  // the rotated old history's force: h (force history) or -k_t h (displacement)
        const double hr2 = h[0] * h[0] + h[1] * h[1] + h[2] * h[2];
        en[2] = kForce ? hr2 * (0.5 / (kt > 0 ? kt : 1.0)) : 0.5 * kt * hr2;
      }
      // Increment: displacement (mindlin) or force (mindlin/force, Thornton et al. 2013 eq 18).
      for (int c = 0; c < 3; ++c) h[c] = kForce ? h[c] - kt * vtr[c] * dt : h[c] + vtr[c] * dt;
    }
    for (int c = 0; c < 3; ++c) fs[c] = kForce ? h[c] : -kt * h[c];
    const double fsm = std::sqrt(fs[0] * fs[0] + fs[1] * fs[1] + fs[2] * fs[2]);
    const bool sliding = fsm > Fscrit;  // (fsm > 0 here, and so is |h|)
    const double fsd = sliding ? fsm : 1.0, ktd = kt != 0 ? kt : 1.0;
    for (int c = 0; c < 3; ++c) {
      const double capped = Fscrit * fs[c] / fsd;
      h[c] = sliding ? (kForce ? capped : -1.0 / ktd * capped) : h[c];
      fs[c] = sliding ? fs[c] * (Fscrit / fsd) : fs[c];
    }
    if constexpr (kEnergy) {
      const double inv2k = 0.5 / ktd;
      en[1] = (fs[0] * fs[0] + fs[1] * fs[1] + fs[2] * fs[2]) * inv2k;
      en[3] = sliding ? Fscrit * (fsm - Fscrit) / ktd : 0.0;  // mu F_n x slip, slip = (|F_tr| - mu F_n) / k_t
    }
    return sliding;
  }

  template <bool kUpdate, bool kEnergy = false>
  [[gnu::always_inline]] static inline bool pair(const double n[3], double U, double ri, double rj, double Rstar,
                                                 const double dv[3], const double wi[3], const double wj[3],
                                                 const double h0[3], double knc, double ktc, double mu, double dt,
                                                 double h[3], double ft[3], double& fn, double& kn,
                                                 double* en = nullptr) {
    const double a = std::sqrt(U * Rstar);  // dR = delta Reff; a = sqrt(dR)
    fn = knc * U * a;                       // Fne = knfac delta; Fne *= a
    kn = knc * a;
    const double vnnr = dv[0] * n[0] + dv[1] * n[1] + dv[2] * n[2];
    double wr[3], vt[3];
    for (int c = 0; c < 3; ++c) {
      vt[c] = dv[c] - n[c] * vnnr;
      wr[c] = ri * wi[c] + rj * wj[c];  // full radii
    }
    const double vtr[3] = {vt[0] - (n[2] * wr[1] - n[1] * wr[2]), vt[1] - (n[0] * wr[2] - n[2] * wr[0]),
                           vt[2] - (n[1] * wr[0] - n[0] * wr[1])};
    if constexpr (kEnergy) en[0] = 0.4 * fn * U;  // Hertz: int_0^U F_n dU = 2/5 F_n U
    return tangential<kUpdate, kEnergy>(n, fn, a, vtr, h0, ktc, mu, dt, h, ft, en);
  }

  // fix wall/gran: R* = R, slip arm and torque arm the full radius R (plain components, branch-free: the wall
  // loop vectorises it across entries). kEnergy: en[4] as pair().
  template <bool kUpdate, bool kEnergy = false>
  [[gnu::always_inline]] static inline bool wall_lanes(const double n[3], double U, double R, const double dv[3],
                                                       const double w[3], const double h0[3], double knc, double ktc,
                                                       double mu, double dt, double h[3], double f[3], double tq[3],
                                                       double& fn, double& kt, double* en = nullptr) {
    const double a = std::sqrt(U * R);
    fn = knc * U * a;
    const double vnnr = dv[0] * n[0] + dv[1] * n[1] + dv[2] * n[2];
    double wr[3], vt[3];
    for (int c = 0; c < 3; ++c) {
      vt[c] = dv[c] - n[c] * vnnr;
      wr[c] = R * w[c];
    }
    const double vtr[3] = {vt[0] - (n[2] * wr[1] - n[1] * wr[2]), vt[1] - (n[0] * wr[2] - n[2] * wr[0]),
                           vt[2] - (n[1] * wr[0] - n[0] * wr[1])};
    double fs[3];
    if constexpr (kEnergy) en[0] = 0.4 * fn * U;
    const bool sl = tangential<kUpdate, kEnergy>(n, fn, a, vtr, h0, ktc, mu, dt, h, fs, en);
    kt = 1.5 * knc * a;
    const double tor[3] = {n[1] * fs[2] - n[2] * fs[1], n[2] * fs[0] - n[0] * fs[2], n[0] * fs[1] - n[1] * fs[0]};
    for (int c = 0; c < 3; ++c) {
      f[c] = n[c] * fn + fs[c];
      tq[c] = -R * tor[c];
    }
    return sl;
  }
};

using LammpsMindlin = LammpsMindlinLaw<false>;      // tangential mindlin (displacement history)
using LammpsMindlinForce = LammpsMindlinLaw<true>;  // tangential mindlin/force (force history)

}  // namespace cp
