// What every contact law provides, and the plain values the solver hands it. A law is a struct of static pure
// functions of (pair geometry, history, parameters) -> (force, new history); the registry (registry.hpp)
// instantiates the pair kernel and the wall evaluation for it. A law must provide:
//   static constexpr const char* kHistory;             what its 3-vector history is ("shear force", ...)
//   static LawParams params(const Material& a, double mu_a, const Material& b, double mu_b);   grain-grain
//   static LawParams wall_params(const WallConstants& c);                                      grain-wall
//   template <bool kUpdate> static bool pair(n, U, ri, rj, Rstar, dv, wi, wj, h0, p0, p1, p2, dt, h, ft, fn, kn)
//       on plain components and branch-free (the pair kernel vectorises it across contacts): unit normal n
//       (from j to i), overlap U > 0, radii, R* = ri rj / (ri + rj), dv = v_i - v_j, spins, old history h0,
//       parameters, time step; out: new history h, tangential force on i ft, normal force fn, secant k_N;
//       returns "sliding". kUpdate = false is a setup evaluation (LAMMPS `run` setup): the history is neither
//       rotated nor incremented (only the Coulomb cap may rescale it).
//   template <bool kUpdate, bool kEnergy> static bool wall_lanes(n, U, R, dv, w, h0, p0, p1, p2, dt, h, f, tq, fn, kn, en)
//       a grain-wall contact on plain components (the wall loop vectorises it; wall_contact() below wraps it)
//   static double normal_force(double U, double Rstar, const double* prm)   F_n, the pair kernel's bits (outputs)
// The torque arm of pair contacts is the branch length r - U/2 for every registered law (the solver's gather
// applies it; LAMMPS pair granular uses the same arm); the arm in the slip velocity and at walls is the law's.
#pragma once
#include "solver/material.hpp"
#include "solver/types.hpp"

namespace cp {

// Three numbers per material pair, their meaning the law's (e.g. E*, G*, mu).
struct LawParams {
  double v[3];
};

// The physical constants of a grain-wall pair: two-body Hertz E*, Mindlin G* (G* such that k_t = 8 G* a), mu.
struct WallConstants {
  double Estar, Gstar, mu;
};

// One grain-wall contact: n = wall normal into the specimen, U = overlap (>= 0), R = grain radius,
// dv = v_grain - v_wall, w = grain spin, h0 = old history.
struct WallIn {
  Vec3 n;
  double U, R;
  Vec3 dv, w, h0;
};
struct WallOut {
  Vec3 h;            // new history
  Vec3 force;        // on the grain
  Vec3 torque;       // on the grain
  double fn;         // normal force magnitude
  double kn_tangent; // dF_n/dU (servo gain, time step)
  bool sliding;
};

// A grain-wall contact in the WallIn/WallOut form, for any law: its wall_lanes on plain components (one definition
// for every law; the registry's scalar wall evaluation).
template <class Law, bool kUpdate, bool kEnergy = false>
inline void wall_contact(const WallIn& in, const double* prm, double dt, WallOut& out, double* en = nullptr) {
  double h[3], f[3], tq[3];
  out.sliding = Law::template wall_lanes<kUpdate, kEnergy>(in.n.data(), in.U, in.R, in.dv.data(), in.w.data(), in.h0.data(),
                                                           prm[0], prm[1], prm[2], dt, h, f, tq, out.fn, out.kn_tangent, en);
  out.h = Vec3(h[0], h[1], h[2]);
  out.force = Vec3(f[0], f[1], f[2]);
  out.torque = Vec3(tq[0], tq[1], tq[2]);
}

}  // namespace cp
