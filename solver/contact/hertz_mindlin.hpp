// Simplified Hertz–Mindlin contact of Ciantia et al. (2016) eqs 3–4 (PFC3D "hertz" model, Itasca 2008).
//   eq 3: k_N = 2<G> sqrt(2 R~) / (3 (1 - <nu>)) sqrt(U),  F_n = k_N U,   R~ = 2 R1 R2 / (R1 + R2)
//         which is Hertz F_n = 4/3 E* sqrt(R*) U^{3/2} with E* = <G>/(1-<nu>), R* = R~/2.
//   eq 4: k_s = 2 (<G>^2 3 (1-<nu>) R~)^{1/3} / (2 - <nu>) |F_n|^{1/3}
//         which is Mindlin's k_s = 8 G* a with G* = <G>/(2(2-<nu>)), a = sqrt(R* U).
// The shear force is updated incrementally (dF_s = -k_s du_s, PFC), rotated into the current tangent plane
// (magnitude kept, as LAMMPS granular does), and capped at mu F_n (Coulomb).
// Conventions (registry row "hertz_mindlin", the default): the contact point lies at the branch length
// r - U/2 from each centre, in the slip velocity and as the torque arm, at grains and walls alike (PFC); the
// history is the shear force, rotated with its magnitude kept whenever it left the tangent plane.
// A pure function: (pair geometry, history, parameters) -> (force, new history). No globals.
#pragma once
#include <algorithm>
#include <cmath>

#include "solver/contact/law.hpp"
#include "solver/types.hpp"

namespace cp {

struct HertzMindlin {
  // Effective parameters of one contact (ball–ball: paper's mean values; ball–wall: see pair_params_wall).
  struct Params {
    double Estar;  // E* = <G>/(1-<nu>)      [Pa]
    double Gstar;  // G* = <G>/(2(2-<nu>))   [Pa]
    double mu;     // friction coefficient (a huge value means "no sliding": the elastic probe model)
  };
  struct Geometry {
    Vec3 n;          // unit normal, pointing from j to i
    double overlap;  // U > 0 in contact
    double Rstar;    // R* = R1 R2/(R1+R2); a flat rigid wall gives R* = R_ball
    Vec3 vrel;       // velocity of i relative to j at the contact point
  };
  struct Result {
    Vec3 force;        // force on i (on j: -force)
    Vec3 shear;        // new shear-force history (the tangential part of force)
    double fn;         // normal force magnitude
    double kn_tangent; // dF_n/dU = 1.5 k_N: for the time step and the wall servo gain
    bool sliding;
  };

  static Params params(double G1, double nu1, double mu1, double G2, double nu2, double mu2) {
    const double G = 0.5 * (G1 + G2), nu = 0.5 * (nu1 + nu2);
    return {G / (1.0 - nu), G / (2.0 * (2.0 - nu)), std::min(mu1, mu2)};
  }

  // The law on plain components, branch-free (selects instead of ifs), so that the batched pair loop can
  // vectorise it across contacts; evaluate() below is the same code, hence bit-identical results.
  // In: unit normal n, overlap U > 0, R*, relative contact velocity vr, old shear s0, parameters.
  // Out: new shear s (also the tangential force), normal force fn, secant k_N; returns "sliding".
  // kEnergy (the energy ledger, solver/energy.hpp; the kernel is instantiated apart, so the solver's default loop
  // is unchanged): en[4] = {normal elastic energy, tangential spring energy, energy of the old (rotated) shear
  // force at the new stiffness, energy removed by the Coulomb cap}; the force, history and flag are the same bits.
  template <bool kEnergy = false>
  [[gnu::always_inline]] static inline bool lanes(const double n[3], double U, double Rstar, const double vr[3],
                                                  const double s0[3], double Estar, double Gstar, double mu,
                                                  double dt, double s[3], double& fn, double& kn,
                                                  double* en = nullptr) {
    const double a = std::sqrt(Rstar * U);   // Hertz contact radius
    kn = (4.0 / 3.0) * Estar * a;            // secant k_N (eq 3)
    fn = kn * U;
    const double ks = 8.0 * Gstar * a;       // eq 4 (= 8 G* a)
    // Rotate the old shear force into the current tangent plane, keeping its magnitude.
    const double sn = s0[0] * n[0] + s0[1] * n[1] + s0[2] * n[2];
    for (int c = 0; c < 3; ++c) s[c] = s0[c] - sn * n[c];
    const double s_old2 = s0[0] * s0[0] + s0[1] * s0[1] + s0[2] * s0[2];
    const double s2 = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
    // Selects pick the operands, so every lane divides finite numbers (no speculation needed to vectorise);
    // where the select is false the factor is sqrt(1/1) = 1 and x 1.0 is exact.
    const bool turn = (s2 > 0.0) & (s2 != s_old2);
    const double rot = std::sqrt((turn ? s_old2 : 1.0) / (turn ? s2 : 1.0));
    const double vn = vr[0] * n[0] + vr[1] * n[1] + vr[2] * n[2];
    const double ksdt = ks * dt;
    for (int c = 0; c < 3; ++c) s[c] = s[c] * rot - ksdt * (vr[c] - vn * n[c]);  // dF_s = -k_s du_s
    const double cap = mu * fn;               // Coulomb
    const double sn2 = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
    const bool sliding = sn2 > cap * cap;
    const double scale = (sliding ? cap : 1.0) / std::sqrt(sliding ? sn2 : 1.0);
    for (int c = 0; c < 3; ++c) s[c] *= scale;
    if constexpr (kEnergy) {
      // Stored energies of the contact (non-contact lanes, U = 0, give finite zeros: ks is replaced by 1).
      //  normal: W_n = int_0^U F_n dU = 8/15 E* sqrt(R*) U^{5/2} = 2/5 F_n U (Hertz, F_n = 4/3 E* sqrt(R*) U^{3/2});
      //  tangential: the spring of the incremental law, W_t = |F_t|^2 / (2 k_s) with k_s = 8 G* a (eq 4);
      //  the Coulomb cap scales the trial force F_tr back to mu F_n: the slider dissipates mu F_n x slip, with the
      //  slip of the step (|F_tr| - mu F_n) / k_s. (The spring energy between the trial and the capped force,
      //  (|F_tr|^2 - (mu F_n)^2) / (2 k_s), exceeds it by k_s slip^2 / 2, work that no grain does: the trial force
      //  is never applied. In steady sliding mu F_n x slip is exactly the work of the applied forces.)
      const double inv2k = 0.5 / (ks > 0.0 ? ks : 1.0);
      const double srot2 = turn ? s_old2 : s2;  // |old shear force| after the rotation into the tangent plane
      en[0] = 0.4 * fn * U;
      en[1] = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) * inv2k;
      en[2] = srot2 * inv2k;
      // (sqrt of selected operands, then a select: a sqrt inside the select made the loop branch, unvectorised)
      const double trial = std::sqrt(sliding ? sn2 : 1.0);
      const double excess = sliding ? trial - cap : 0.0;
      en[3] = cap * excess * (2.0 * inv2k);
    }
    return sliding;
  }

  // Setup evaluation (no history update): the stored shear force, only capped at mu F_n.
  [[gnu::always_inline]] static inline bool lanes_setup(double U, double Rstar, const double s0[3], double Estar,
                                                        double mu, double s[3], double& fn, double& kn) {
    const double a = std::sqrt(Rstar * U);
    kn = (4.0 / 3.0) * Estar * a;
    fn = kn * U;
    const double cap = mu * fn;
    const double sn2 = s0[0] * s0[0] + s0[1] * s0[1] + s0[2] * s0[2];
    const bool sliding = sn2 > cap * cap;
    const double scale = (sliding ? cap : 1.0) / std::sqrt(sliding ? sn2 : 1.0);
    for (int c = 0; c < 3; ++c) s[c] = s0[c] * scale;
    return sliding;
  }

  // --- registry interface (solver/contact/law.hpp) ---
  static constexpr const char* kHistory = "shear force [N]";
  static LawParams params(const Material& a, double mu_a, const Material& b, double mu_b) {
    const Params p = params(a.G, a.nu, mu_a, b.G, b.nu, mu_b);
    return {{p.Estar, p.Gstar, p.mu}};
  }
  static LawParams wall_params(const WallConstants& c) { return {{c.Estar, c.Gstar, c.mu}}; }
  static double normal_force(double U, double Rstar, const double* prm) {
    return (4.0 / 3.0) * prm[0] * std::sqrt(Rstar * U) * U;  // as lanes(): kN = 4/3 E* a, F_n = kN U
  }

  // The pair kernel's call: slip velocity at the branch lengths l = r - U/2 (PFC), then lanes().
  // kEnergy (kUpdate only): en[4] as lanes().
  template <bool kUpdate, bool kEnergy = false>
  [[gnu::always_inline]] static inline bool pair(const double n[3], double U, double ri, double rj, double Rstar,
                                                 const double dv[3], const double wi[3], const double wj[3],
                                                 const double h0[3], double Estar, double Gstar, double mu,
                                                 double dt, double h[3], double ft[3], double& fn, double& kn,
                                                 double* en = nullptr) {
    bool sl;
    if constexpr (kUpdate) {
      const double li = ri - 0.5 * U, lj = rj - 0.5 * U;  // branch lengths to the contact point
      double c[3];  // li wi + lj wj
      for (int a = 0; a < 3; ++a) c[a] = li * wi[a] + lj * wj[a];
      const double cxn[3] = {c[1] * n[2] - c[2] * n[1], c[2] * n[0] - c[0] * n[2], c[0] * n[1] - c[1] * n[0]};
      double vr[3];
      for (int a = 0; a < 3; ++a) vr[a] = dv[a] - cxn[a];
      sl = lanes<kEnergy>(n, U, Rstar, vr, h0, Estar, Gstar, mu, dt, h, fn, kn, en);
    } else {
      sl = lanes_setup(U, Rstar, h0, Estar, mu, h, fn, kn);
    }
    for (int a = 0; a < 3; ++a) ft[a] = h[a];
    return sl;
  }

  // Grain-wall on plain components, branch-free (the wall loop vectorises it across entries): R* = R (flat
  // rigid wall), branch length l = R - U/2 for the slip velocity and the torque. n: wall normal into the
  // specimen, dv = v - v_wall; out: new history h, force f and torque tq on the grain, F_n, dF_n/dU.
  // kEnergy (kUpdate only): en[4] as lanes().
  template <bool kUpdate, bool kEnergy = false>
  [[gnu::always_inline]] static inline bool wall_lanes(const double n[3], double U, double R, const double dv[3],
                                                       const double w[3], const double h0[3], double Estar,
                                                       double Gstar, double mu, double dt, double h[3], double f[3],
                                                       double tq[3], double& fn, double& kt, double* en = nullptr) {
    const double l = R - 0.5 * U;
    double kn;
    bool sl;
    if constexpr (kUpdate) {
      const double c[3] = {l * w[0], l * w[1], l * w[2]};
      const double vr[3] = {dv[0] - (c[1] * n[2] - c[2] * n[1]), dv[1] - (c[2] * n[0] - c[0] * n[2]),
                            dv[2] - (c[0] * n[1] - c[1] * n[0])};
      sl = lanes<kEnergy>(n, U, R, vr, h0, Estar, Gstar, mu, dt, h, fn, kn, en);
    } else {
      sl = lanes_setup(U, R, h0, Estar, mu, h, fn, kn);
    }
    kt = 1.5 * kn;
    const double cr[3] = {n[1] * h[2] - n[2] * h[1], n[2] * h[0] - n[0] * h[2], n[0] * h[1] - n[1] * h[0]};
    for (int a = 0; a < 3; ++a) {
      f[a] = fn * n[a] + h[a];
      tq[a] = -l * cr[a];
    }
    return sl;
  }

  template <bool kEnergy = false>
  static Result evaluate(const Geometry& g, const Vec3& shear_old, const Params& p, double dt, double* en = nullptr) {
    Result r;
    double s[3], kn;
    r.sliding = lanes<kEnergy>(g.n.data(), g.overlap, g.Rstar, g.vrel.data(), shear_old.data(), p.Estar, p.Gstar,
                               p.mu, dt, s, r.fn, kn, en);
    r.kn_tangent = 1.5 * kn;
    r.shear = Vec3(s[0], s[1], s[2]);
    r.force = r.fn * g.n + r.shear;
    return r;
  }
};

}  // namespace cp
