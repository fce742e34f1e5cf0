// Simplified Hertz–Mindlin contact of Ciantia et al. (2016) eqs 3–4 (PFC3D "hertz" model, Itasca 2008).
//   eq 3: k_N = 2<G> sqrt(2 R~) / (3 (1 - <nu>)) sqrt(U),  F_n = k_N U,   R~ = 2 R1 R2 / (R1 + R2)
//         which is Hertz F_n = 4/3 E* sqrt(R*) U^{3/2} with E* = <G>/(1-<nu>), R* = R~/2.
//   eq 4: k_s = 2 (<G>^2 3 (1-<nu>) R~)^{1/3} / (2 - <nu>) |F_n|^{1/3}
//         which is Mindlin's k_s = 8 G* a with G* = <G>/(2(2-<nu>)), a = sqrt(R* U).
// The shear force is updated incrementally (dF_s = -k_s du_s, PFC), rotated into the current tangent plane
// (magnitude kept, as LAMMPS granular does), and capped at mu F_n (Coulomb).
// A pure function: (pair geometry, history, parameters) -> (force, new history). No loops, no globals.
#pragma once
#include <cmath>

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

  // Inlined into the pair loop: the call overhead was a third of the force time (perf).
  [[gnu::always_inline]] static Result evaluate(const Geometry& g, const Vec3& shear_old, const Params& p, double dt) {
    Result r;
    const double a = std::sqrt(g.Rstar * g.overlap);      // Hertz contact radius
    const double kn = (4.0 / 3.0) * p.Estar * a;           // secant k_N (eq 3)
    r.fn = kn * g.overlap;
    r.kn_tangent = 1.5 * kn;
    const double ks = 8.0 * p.Gstar * a;                   // eq 4 (= 8 G* a)
    // Rotate the old shear force into the current tangent plane, keeping its magnitude.
    Vec3 s = shear_old - shear_old.dot(g.n) * g.n;
    const double s_old2 = shear_old.squaredNorm(), s2 = s.squaredNorm();
    if (s2 > 0.0 && s2 != s_old2) s *= std::sqrt(s_old2 / s2);
    const Vec3 vt = g.vrel - g.vrel.dot(g.n) * g.n;
    s -= ks * dt * vt;
    const double cap = p.mu * r.fn;
    const double sn2 = s.squaredNorm();
    r.sliding = sn2 > cap * cap;
    if (r.sliding) s *= cap / std::sqrt(sn2);
    r.shear = s;
    r.force = r.fn * g.n + s;
    return r;
  }
};

}  // namespace cp
