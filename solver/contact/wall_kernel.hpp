// The grain-wall loop, written once and templated on the contact law (law.hpp), instantiated by the registry
// like the pair kernel, so that the law's wall() is inlined into it. Entries [c0, c1) of the flat wall candidate
// list; per entry it stores the force, torque, normal force, tangent stiffness, overlap, touch and sliding flags,
// and the new history (non-contacts: zeros, history reset).
#pragma once
#include <cstddef>
#include <cstdint>

#include "solver/contact/law.hpp"

namespace cp {

struct WallKernelArgs {
  const uint32_t* wk;       // particle index of each entry
  const unsigned char* wwl; // wall of each entry (2 axis + side)
  const Vec3* x;
  const Vec3* v;
  const Vec3* w;
  const double* r;
  const int32_t* mat;
  const LawParams* wp;      // per material
  const Vec3* wnrm;         // [6] normal into the specimen
  const Vec3* wvel;         // [6] wall velocity
  const double* wall_pos;   // [6]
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
using WallKernel = void (*)(const WallKernelArgs&, size_t c0, size_t c1);

// kEnergy: the energy ledger's copy (solver/energy.hpp), picked by the solver only while the ledger is on.
template <class Law, bool kUpdate, bool kEnergy = false>
void wall_kernel(const WallKernelArgs& A, size_t c0, size_t c1) {
  for (size_t c = c0; c < c1; ++c) {
    const uint32_t k = A.wk[c];
    const int wl = A.wwl[c], a = wl / 2;
    const double gap = A.wnrm[wl][a] * (A.x[k][a] - A.wall_pos[wl]);
    const double U = A.r[k] - gap;
    // LAMMPS fix wall/gran with two planes: only the nearer acts (del1 < del2: the low one, else the high one).
    const bool other_nearer =
        A.nearer_only[a] && ((wl % 2 == 0) != (A.x[k][a] - A.wall_pos[2 * a] < A.wall_pos[2 * a + 1] - A.x[k][a]));
    Vec3& h = A.hist[wl][k];
    if (!(U > 0 || (U == 0 && A.touch_at_zero[wl])) || other_nearer) {
      A.wfn[c] = 0;
      A.wkn[c] = 0;
      A.wover[c] = 0;
      A.wtouch[c] = 0;
      A.wslide[c] = 0;
      A.wf[c].setZero();
      A.wt[c].setZero();
      h.setZero();
      if constexpr (kEnergy)
        for (int e = 0; e < 4; ++e) A.energy[4 * c + e] = 0.0;
      continue;
    }
    const WallIn in{A.wnrm[wl], U, A.r[k], A.v[k] - A.wvel[wl], A.w[k], h};
    WallOut res;
    double en[4] = {0, 0, 0, 0};
    Law::template wall<kUpdate, kEnergy>(in, A.wp[A.mat[k]].v, A.dt, res, en);
    if constexpr (kEnergy)
      for (int e = 0; e < 4; ++e) A.energy[4 * c + e] = en[e];
    h = res.h;
    A.wf[c] = res.force;
    A.wt[c] = res.torque;
    A.wfn[c] = res.fn;
    A.wkn[c] = res.kn_tangent;
    A.wover[c] = U;
    A.wtouch[c] = 1;
    A.wslide[c] = res.sliding;
  }
}

}  // namespace cp
