// The grain-wall loop, written once and templated on the contact law (law.hpp), instantiated by the registry
// like the pair kernel, so that the law's wall_lanes() is inlined into it. Entries [c0, c1) of the flat wall
// candidate list (stored by grain, so a thread's block of grains owns a contiguous block of entries); per entry
// it stores the force, torque, normal force, tangent stiffness, overlap, touch and sliding flags, and the new
// history (non-contacts: zeros, history reset). Three passes: scalar, what depends on the entry's wall (history,
// normal, wall velocity, overlap, touch: the original operations); vectorised across entries, the law; scalar,
// histories and flags stored back. Cloned per instruction set like the pair kernel: the same bits.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "solver/contact/law.hpp"

namespace cp {

struct WallKernelArgs {
  const uint32_t* wk;       // particle index of each entry
  const unsigned char* wwl; // wall of each entry (2 axis + side)
  const double* X;          // positions, velocities, spins: 3 per grain
  const double* V;
  const double* W;
  const double* R;
  const int32_t* mat;
  const LawParams* wp;      // per material
  const double* wall_pos;   // [6]
  const double* wall_vel;   // [6] velocity of each wall along its axis
  const bool* nearer_only;  // [3] only the nearer plane of the axis acts (LAMMPS fix wall/gran)
  const bool* touch_at_zero;// [6] s = r touches
  Vec3* const* hist;        // [6] per-particle histories of each wall
  double dt;
  Vec3* wf;
  Vec3* wt;
  double* wfn;
  double* wkn;
  double* wover;
  unsigned char* wtouch;
  unsigned char* wslide;
  double* energy = nullptr;  // the energy ledger's loop only: 4 per entry (the law's en[4]; non-contacts zeros)
};
using WallKernel = void (*)(const WallKernelArgs&, size_t c0, size_t c1, std::vector<double>& scratch);

// kEnergy: the energy ledger's copy (solver/energy.hpp), picked by the solver only while the ledger is on.
template <class Law, bool kUpdate, bool kEnergy = false>
[[gnu::always_inline]] inline void wall_kernel_body(const WallKernelArgs& A, size_t c0, size_t c1,
                                                    std::vector<double>& scratch) {
  constexpr size_t kS = 16;  // scratch per entry: h0[3], n[3], wall velocity[3], U, touch | h[3], sliding
  const size_t m = c1 - c0;
  scratch.resize(kS * m);
  double* __restrict sc = scratch.data();
  // Pass 1, scalar: what depends on the entry's wall (a pointer or a plane per wall: no vector gathers).
  for (size_t c = c0; c < c1; ++c) {
    const uint32_t k = A.wk[c], wl = A.wwl[c], a = wl / 2;
    double* s = sc + kS * (c - c0);
    const Vec3& h = A.hist[wl][k];
    const bool low = wl % 2 == 0;
    const double xa = A.X[3 * k + a];
    const double gap = (low ? 1.0 : -1.0) * (xa - A.wall_pos[wl]);
    const double U = A.R[k] - gap;
    // LAMMPS fix wall/gran with two planes: only the nearer acts (del1 < del2: the low one, else the high one).
    const bool other_nearer = A.nearer_only[a] && (low != (xa - A.wall_pos[2 * a] < A.wall_pos[2 * a + 1] - xa));
    const bool touch = (U > 0 || (U == 0 && A.touch_at_zero[wl])) && !other_nearer;
    for (int q = 0; q < 3; ++q) {
      s[q] = h[q];
      s[3 + q] = q == (int)a ? (low ? 1.0 : -1.0) : 0.0;  // normal into the specimen
      s[6 + q] = q == (int)a ? A.wall_vel[wl] : 0.0;
    }
    s[9] = touch ? U : 0.0;  // non-contacts: finite lanes, discarded
    s[10] = touch ? 1.0 : 0.0;
  }
  const uint32_t* __restrict wk = A.wk;
  const double* __restrict V = A.V;
  const double* __restrict W = A.W;
  const double* __restrict R = A.R;
  const int32_t* __restrict mat = A.mat;
  const double* __restrict wp = A.wp->v;
  double* __restrict wf = A.wf->data();
  double* __restrict wt = A.wt->data();
  double* __restrict wfn = A.wfn;
  double* __restrict wkn = A.wkn;
  double* __restrict wover = A.wover;
  double* __restrict energy = A.energy;  // (restrict, as the pair kernel's)
  const double dt = A.dt;
  // Pass 2, vectorised across entries: the law.
#pragma GCC ivdep
  for (size_t c = c0; c < c1; ++c) {
    const uint32_t k = wk[c], b = 3 * k;
    double* s = sc + kS * (c - c0);
    const bool touch = s[10] != 0.0;
    const double U = s[9];
    const double n[3] = {s[3], s[4], s[5]};
    const double dv[3] = {V[b] - s[6], V[b + 1] - s[7], V[b + 2] - s[8]};
    const double w[3] = {W[b], W[b + 1], W[b + 2]};
    const double h0[3] = {s[0], s[1], s[2]};
    const uint32_t bp = 3 * (uint32_t)mat[k];
    double h[3], f[3], tq[3], fn, kt, en[4];
    const bool sl = Law::template wall_lanes<kUpdate, kEnergy>(n, U, R[k], dv, w, h0, wp[bp], wp[bp + 1],
                                                               wp[bp + 2], dt, h, f, tq, fn, kt, en);
    for (int q = 0; q < 3; ++q) {
      wf[3 * c + q] = touch ? f[q] : 0.0;
      wt[3 * c + q] = touch ? tq[q] : 0.0;
      s[11 + q] = touch ? h[q] : 0.0;
    }
    wfn[c] = touch ? fn : 0.0;
    wkn[c] = touch ? kt : 0.0;
    wover[c] = touch ? U : 0.0;
    s[14] = (touch & sl) ? 1.0 : 0.0;
    if constexpr (kEnergy)
      for (int e = 0; e < 4; ++e) energy[4 * c + e] = touch ? en[e] : 0.0;
  }
  for (size_t c = c0; c < c1; ++c) {  // pass 3: histories and flags back
    const double* s = sc + kS * (c - c0);
    A.hist[A.wwl[c]][A.wk[c]] = Vec3(s[11], s[12], s[13]);
    A.wtouch[c] = s[10] != 0.0;
    A.wslide[c] = s[14] != 0.0;
  }
}

template <class Law, bool kUpdate, bool kEnergy = false>
__attribute__((target("avx512f,prefer-vector-width=512"))) void wall_kernel_avx512(const WallKernelArgs& A, size_t c0,
                                                                                     size_t c1, std::vector<double>& s) {
  wall_kernel_body<Law, kUpdate, kEnergy>(A, c0, c1, s);
}
template <class Law, bool kUpdate, bool kEnergy = false>
__attribute__((target("avx2"))) void wall_kernel_avx2(const WallKernelArgs& A, size_t c0, size_t c1,
                                                      std::vector<double>& s) {
  wall_kernel_body<Law, kUpdate, kEnergy>(A, c0, c1, s);
}
template <class Law, bool kUpdate, bool kEnergy = false>
void wall_kernel_base(const WallKernelArgs& A, size_t c0, size_t c1, std::vector<double>& s) {
  wall_kernel_body<Law, kUpdate, kEnergy>(A, c0, c1, s);
}

}  // namespace cp
