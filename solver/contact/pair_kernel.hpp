// The pair loop, written once and templated on the contact law (law.hpp): flat over pairs [k0, k1) so that it
// vectorises across contacts (gathers of the two grains' arrays). Per pair it stores the law's new history,
// and into the chunk's scratch the force on the owner, n x F_t, the overlap and the sliding flag; non-contacts
// store zeros. Cloned per instruction set: lane arithmetic is IEEE and contraction is off, so every clone
// gives the same bits. Instantiated by the registry (registry.cpp), one set per law.
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "solver/contact/law.hpp"

namespace cp {

struct PairKernelArgs {
  const uint32_t* pi;
  const uint32_t* pj;
  const double* X;  // positions, velocities, spins: 3 per grain (Particles' Vec3 arrays)
  const double* V;
  const double* W;
  const double* R;  // radii
  const int32_t* mat;
  const LawParams* pp;  // per material pair (a * nm + b)
  size_t nm;
  double dt;
  double* hist;  // 3 per pair
  double* energy = nullptr;  // the energy ledger's kernel only: 4 per pair (the law's en[4]; non-contacts zeros)
};
using PairKernel = void (*)(const PairKernelArgs&, size_t k0, size_t k1, double* out);

// kOneMaterial: the pair parameters are the same for every contact (no gathers of materials and parameters).
// kEnergy: the energy ledger's copy (solver/energy.hpp), which also stores the law's per-contact energies; the
// solver picks it outside the loop only while the ledger is on, so the default copy is the loop as it was.
template <class Law, bool kOneMaterial, bool kUpdate, bool kEnergy = false>
[[gnu::always_inline]] inline void pair_kernel_body(const PairKernelArgs& A, size_t k0, size_t k1,
                                                    double* __restrict out) {
  const uint32_t* __restrict pi = A.pi;
  const uint32_t* __restrict pj = A.pj;
  const double* __restrict X = A.X;
  const double* __restrict V = A.V;
  const double* __restrict W = A.W;
  const double* __restrict R = A.R;
  const int32_t* __restrict mat = A.mat;
  const double* __restrict pp = A.pp->v;
  double* __restrict hist = A.hist;
  double* __restrict energy = A.energy;  // (restrict: without it the ledger's copy does not vectorise)
  const uint32_t nm = (uint32_t)A.nm;
  const double dt = A.dt;
#pragma GCC ivdep
  for (size_t k = k0; k < k1; ++k) {
    // 32-bit element offsets: the form the vectoriser turns into gathers (pointer arithmetic it does not).
    // On 1 thread the grains' own arrays (a per-step packed copy was slower); on 2+ threads, the grains' arrays or
    // the threads' frames (Simulation::Halo), each index then into its thread's frame.
    const uint32_t ii = pi[k], jj = pj[k], bi = ii * 3, bj = jj * 3;
    const double d[3] = {X[bi] - X[bj], X[bi + 1] - X[bj + 1], X[bi + 2] - X[bj + 2]};
    const double ri = R[ii], rj = R[jj];
    const double rs = ri + rj;
    const double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    const bool in = d2 < rs * rs;
    const double dist = std::sqrt(d2);
    const double inv = 1.0 / dist;
    const double n[3] = {d[0] * inv, d[1] * inv, d[2] * inv};
    const double U = in ? rs - dist : 0.0;  // 0 keeps the (discarded) lanes of non-contacts finite
    const double Rstar = ri * rj / rs;
    const double dv[3] = {V[bi] - V[bj], V[bi + 1] - V[bj + 1], V[bi + 2] - V[bj + 2]};
    const double wi[3] = {W[bi], W[bi + 1], W[bi + 2]}, wj[3] = {W[bj], W[bj + 1], W[bj + 2]};
    const uint32_t bp = kOneMaterial ? 0 : 3 * ((uint32_t)mat[pi[k]] * nm + (uint32_t)mat[pj[k]]);
    const double h0[3] = {hist[3 * k], hist[3 * k + 1], hist[3 * k + 2]};
    double h[3], s[3], fn, kn, en[4];
    const bool sl = Law::template pair<kUpdate, kEnergy>(n, U, ri, rj, Rstar, dv, wi, wj, h0, pp[bp], pp[bp + 1],
                                                         pp[bp + 2], dt, h, s, fn, kn, en);
    const double nxs[3] = {n[1] * s[2] - n[2] * s[1], n[2] * s[0] - n[0] * s[2], n[0] * s[1] - n[1] * s[0]};
    double* o = out + 8 * (k - k0);  // 8 per pair of this chunk: f[3], n x s[3], U, sliding
    for (int a = 0; a < 3; ++a) {
      hist[3 * k + a] = in ? h[a] : 0.0;
      o[a] = in ? fn * n[a] + s[a] : 0.0;
      o[3 + a] = in ? nxs[a] : 0.0;
    }
    o[6] = U;
    o[7] = (in & sl) ? 1.0 : 0.0;  // sliding (a byte store here would set the vector width by bytes)
    if constexpr (kEnergy)
      for (int a = 0; a < 4; ++a) energy[4 * k + a] = in ? en[a] : 0.0;
  }
}

// One compiled copy per instruction set; the same source, so the same bits (tests/test_invariance.cpp).
template <class Law, bool kOne, bool kUpdate, bool kEnergy = false>
__attribute__((target("avx512f,prefer-vector-width=512"))) void pair_kernel_avx512(const PairKernelArgs& A, size_t k0,
                                                                                      size_t k1, double* out) {
  pair_kernel_body<Law, kOne, kUpdate, kEnergy>(A, k0, k1, out);
}
template <class Law, bool kOne, bool kUpdate, bool kEnergy = false>
__attribute__((target("avx2"))) void pair_kernel_avx2(const PairKernelArgs& A, size_t k0, size_t k1, double* out) {
  pair_kernel_body<Law, kOne, kUpdate, kEnergy>(A, k0, k1, out);
}
template <class Law, bool kOne, bool kUpdate, bool kEnergy = false>
void pair_kernel_base(const PairKernelArgs& A, size_t k0, size_t k1, double* out) {
  pair_kernel_body<Law, kOne, kUpdate, kEnergy>(A, k0, k1, out);
}

}  // namespace cp
