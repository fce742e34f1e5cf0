// The grain-wall loop, written once and templated on the contact law (law.hpp), instantiated by the registry
// like the pair kernel, so that the law's wall_lanes() is inlined into it. Entries [c0, c1) of the flat wall
// candidate list (stored by grain, so a thread's block of grains owns a contiguous block of entries); per entry
// it stores the force, torque, normal force, tangent stiffness, overlap, touch and sliding flags, and the new
// history (non-contacts: zeros, history reset). Three passes: the histories gathered from the per-wall arrays,
// the law vectorised across entries (walls mixed: the normal is built from the wall index, branch-free), the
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
};
using WallKernel = void (*)(const WallKernelArgs&, size_t c0, size_t c1, std::vector<double>& scratch);

template <class Law, bool kUpdate>
[[gnu::always_inline]] inline void wall_kernel_body(const WallKernelArgs& A, size_t c0, size_t c1,
                                                    std::vector<double>& scratch) {
  const size_t m = c1 - c0;
  scratch.resize(8 * m);  // per entry: h0[3], h[3], touch, sliding
  double* __restrict sc = scratch.data();
  for (size_t c = c0; c < c1; ++c) {  // gather the histories (a pointer per wall: not a vector gather)
    const Vec3& h = A.hist[A.wwl[c]][A.wk[c]];
    for (int a = 0; a < 3; ++a) sc[8 * (c - c0) + a] = h[a];
  }
  const uint32_t* __restrict wk = A.wk;
  const unsigned char* __restrict wwl = A.wwl;
  const double* __restrict X = A.X;
  const double* __restrict V = A.V;
  const double* __restrict W = A.W;
  const double* __restrict R = A.R;
  const int32_t* __restrict mat = A.mat;
  const double* __restrict wp = A.wp->v;
  const double* __restrict wpos = A.wall_pos;
  const double* __restrict wvel = A.wall_vel;
  double* __restrict wf = A.wf->data();
  double* __restrict wt = A.wt->data();
  double* __restrict wfn = A.wfn;
  double* __restrict wkn = A.wkn;
  double* __restrict wover = A.wover;
  double nearer[3], tz[6];  // as doubles: the loop selects on them without byte loads
  for (int a = 0; a < 3; ++a) nearer[a] = A.nearer_only[a] ? 1.0 : 0.0;
  for (int w = 0; w < 6; ++w) tz[w] = A.touch_at_zero[w] ? 1.0 : 0.0;
  const double dt = A.dt;
#pragma GCC ivdep
  for (size_t c = c0; c < c1; ++c) {
    const uint32_t k = wk[c], wl = wwl[c], a = wl >> 1, lo = wl & ~1u, b = 3 * k;
    const bool low = (wl & 1u) == 0;
    const double sg = low ? 1.0 : -1.0;  // the wall's normal into the specimen is sg e_a
    const double xa = X[b + a];
    const double gap = sg * (xa - wpos[wl]);
    const double U = R[k] - gap;
    // LAMMPS fix wall/gran with two planes: only the nearer acts (del1 < del2: the low one, else the high one).
    const bool other_nearer = (nearer[a] != 0.0) & (low != (xa - wpos[lo] < wpos[lo + 1] - xa));
    const bool touch = ((U > 0.0) | ((U == 0.0) & (tz[wl] != 0.0))) & !other_nearer;
    const double Ue = touch ? U : 0.0;  // non-contacts: finite lanes, discarded
    const double n[3] = {a == 0 ? sg : 0.0, a == 1 ? sg : 0.0, a == 2 ? sg : 0.0};
    const double dv[3] = {V[b] - (a == 0 ? wvel[wl] : 0.0), V[b + 1] - (a == 1 ? wvel[wl] : 0.0),
                          V[b + 2] - (a == 2 ? wvel[wl] : 0.0)};
    const double w[3] = {W[b], W[b + 1], W[b + 2]};
    double* s = sc + 8 * (c - c0);
    const double h0[3] = {s[0], s[1], s[2]};
    const uint32_t bp = 3 * (uint32_t)mat[k];
    double h[3], f[3], tq[3], fn, kt;
    const bool sl = Law::template wall_lanes<kUpdate>(n, Ue, R[k], dv, w, h0, wp[bp], wp[bp + 1], wp[bp + 2], dt, h,
                                                      f, tq, fn, kt);
    for (int q = 0; q < 3; ++q) {
      wf[3 * c + q] = touch ? f[q] : 0.0;
      wt[3 * c + q] = touch ? tq[q] : 0.0;
      s[3 + q] = touch ? h[q] : 0.0;
    }
    wfn[c] = touch ? fn : 0.0;
    wkn[c] = touch ? kt : 0.0;
    wover[c] = touch ? U : 0.0;
    s[6] = touch ? 1.0 : 0.0;
    s[7] = (touch & sl) ? 1.0 : 0.0;
  }
  for (size_t c = c0; c < c1; ++c) {  // histories and flags back
    const double* s = sc + 8 * (c - c0);
    A.hist[A.wwl[c]][A.wk[c]] = Vec3(s[3], s[4], s[5]);
    A.wtouch[c] = s[6] != 0.0;
    A.wslide[c] = s[7] != 0.0;
  }
}

template <class Law, bool kUpdate>
__attribute__((target("avx512f,prefer-vector-width=512"))) void wall_kernel_avx512(const WallKernelArgs& A, size_t c0,
                                                                                     size_t c1, std::vector<double>& s) {
  wall_kernel_body<Law, kUpdate>(A, c0, c1, s);
}
template <class Law, bool kUpdate>
__attribute__((target("avx2"))) void wall_kernel_avx2(const WallKernelArgs& A, size_t c0, size_t c1,
                                                      std::vector<double>& s) {
  wall_kernel_body<Law, kUpdate>(A, c0, c1, s);
}
template <class Law, bool kUpdate>
void wall_kernel_base(const WallKernelArgs& A, size_t c0, size_t c1, std::vector<double>& s) {
  wall_kernel_body<Law, kUpdate>(A, c0, c1, s);
}

}  // namespace cp
