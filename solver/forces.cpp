// The force evaluation and the integration (ARCHITECTURE.md, the step, 2-4): pairs, walls, gather and the
// damped leapfrog in one parallel region; advance() and the LAMMPS-style starts on their own.
#include "solver/simulation.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <cmath>
#include <limits>
#include <numeric>
#include <type_traits>

#include "solver/damping.hpp"
#include "solver/parallel.hpp"

#ifdef __SSE2__
#include <immintrin.h>
#endif

namespace cp {

// Load balance (issue 14). Each thread's block of grains is moved every kBalanceSteps steps so that the
// threads' measured busy times come out equal: the two vCPUs of these machines differ in speed by up to 1.5x
// for minutes at a time (bench/README.md: the thread on the slower one held the other at the barrier for a
// quarter of the step), and the pairs per grain vary along the grain order. Any partition gives the same
// bits: every sum is in a fixed order by grain ids, whichever thread computes it (tests/test_invariance.cpp).
constexpr int kBalanceSteps = 32;

void Simulation::plan_blocks(size_t n, int nt) {
  ThreadBalance& b = balance_;
  if (b.split.size() == (size_t)nt + 1 && b.split.back() == n) return;
  const size_t old_n = b.split.empty() ? 0 : b.split.back();
  double fixed_sum = 0;
  for (double f : b.fixed) fixed_sum += std::max(f, 0.0);
  if (b.fixed.size() == (size_t)nt && fixed_sum > 0) {  // the given shares
    const double sum = fixed_sum;
    b.split.assign(nt + 1, 0);
    double acc = 0;
    for (int t = 0; t < nt; ++t) {
      acc += std::max(b.fixed[t], 0.0);
      b.split[t + 1] = t + 1 == nt ? n : std::min(n, (size_t)((double)n * acc / sum));
    }
  } else if (b.split.size() == (size_t)nt + 1 && old_n > 0) {  // grains added or removed: the same fractions
    for (int t = 1; t < nt; ++t) b.split[t] = (size_t)((double)b.split[t] * (double)n / (double)old_n);
    b.split[nt] = n;
  } else {  // a new team: equal blocks
    b.split.assign(nt + 1, 0);
    for (int t = 0; t <= nt; ++t) b.split[t] = n * (size_t)t / (size_t)nt;
  }
  b.busy.assign(nt, 0.0);
  b.steps = 0;
}

void Simulation::rebalance_blocks(size_t n) {
  ThreadBalance& b = balance_;
  const int nt = (int)b.split.size() - 1;
  if (nt < 2 || !b.fixed.empty() || ++b.steps < kBalanceSteps) return;
  // Thread t's rate, grains per busy second over the window; the new blocks in proportion to the rates,
  // moved half way there (the timings are noisy), each at least an eighth of an equal block.
  std::vector<double> rate(nt);
  double sum = 0;
  for (int t = 0; t < nt; ++t) {
    const double g = (double)(b.split[t + 1] - b.split[t]);
    rate[t] = b.busy[t] > 0 && g > 0 ? g / b.busy[t] : 0;
    sum += rate[t];
  }
  if (sum > 0) {
    for (int t = 0; t < nt; ++t)
      if (!(rate[t] > 0)) rate[t] = sum / nt;  // an empty or unmeasured block: the mean rate
    sum = 0;
    for (double r : rate) sum += r;
    const double floor = (double)n / (8.0 * nt);
    std::vector<size_t> next(nt + 1, 0);
    double acc = 0;
    for (int t = 0; t < nt; ++t) {
      acc += rate[t];
      const double target = (double)n * acc / sum, now = (double)b.split[t + 1];
      next[t + 1] = t + 1 == nt ? n : (size_t)std::llround(now + 0.5 * (target - now));
    }
    const size_t fl = (size_t)floor;  // each block at least an eighth of an equal one (nt * fl <= n / 8)
    for (int t = 1; t < nt; ++t) next[t] = std::clamp(next[t], next[t - 1] + fl, n - (size_t)(nt - t) * fl);
    b.split = next;
  }
  b.busy.assign(nt, 0.0);
  b.steps = 0;
}

// Takes the cache lines of grains [a, b) of x, v and w for writing before the leapfrog writes them: one store
// per line, of the value already there. On 2 threads in this VM's slow phase (bench/README.md) the leapfrog's
// own stores, spread among its arithmetic, wait for these lines about twice as long as a run of bare stores
// does (gather + integrate 75-83 -> 49-57 us/step, the sweep 8-13 us; measured, 17 Dec). Only this thread
// reads or writes these grains' x, v, w between the barrier and the end of the step, and each value is stored
// unchanged: no effect on any result. (prefetchw instead: no gain measured.)
static void claim_for_writing(Vec3* first, size_t count) {
  double* const e = first->data() + 3 * count;  // (a Vec3 is 3 contiguous doubles: static_assert below)
  for (volatile double* d = first->data(); d < e; d += 8) *d = *d;
}

// An outbox entry written with streaming (non-temporal) stores: the line goes to memory without first being
// fetched from the receiving core, which read it in the last step (the round trip that made the pairs beside the
// block boundary 1.5-2x slower per grain on 2 threads; bench/README.md). The receiver reads it after the barrier.
void Simulation::post(Outbox& ob, const InContrib& c, uint32_t slot) {
  if (ob.count == ob.e.size()) ob.e.resize(std::max<size_t>(256, 2 * ob.e.size()));
  OutEntry* const d = &ob.e[ob.count++];
#ifdef __SSE2__
  double v[8];
  std::memcpy(v, c.f, 3 * sizeof(double));
  std::memcpy(v + 3, c.tj, 3 * sizeof(double));
  const uint64_t s[2] = {slot, 0};
  std::memcpy(v + 6, s, sizeof s);
  double* const o = reinterpret_cast<double*>(d);
  for (int k = 0; k < 8; k += 2) _mm_stream_pd(o + k, _mm_loadu_pd(v + k));
#else
  d->c = c;
  d->slot = slot;
#endif
}

void Simulation::stream_wall_sums(WallSum* to, const double* fn, const double* kn, size_t c0, size_t c1) {
  for (size_t c = c0; c < c1; ++c) {
#ifdef __SSE2__
    _mm_stream_pd(&to[c].fn, _mm_set_pd(kn[c], fn[c]));  // (low lane: fn)
#else
    to[c] = WallSum{fn[c], kn[c]};
#endif
  }
}

void Simulation::stream_fence() {
#ifdef __SSE2__
  _mm_sfence();
#endif
}

// Halo::Auto (issue 14). In this VM's fast phase (a cache line crosses between the vCPUs in ~130 ns) the shared
// reads are ~5 % faster than the frames, whose copies cost ~5.5 us/step; in the slow phase (~550 ns) the frames
// are 6-10 % faster on small specimens, and on the crushing path they lose (bench/README.md, 22 Dec). The phase
// changes within minutes, so each cycle times both (HaloTuner, simulation.hpp). The choice changes no result.
bool HaloTuner::use(uint64_t k) const {
  const uint64_t c = k % kCycle;
  if (c < kTrial) return false;
  if (c < 2 * kTrial) return true;
  return frames;
}

void HaloTuner::record(bool used_frames, double seconds) {
  const uint64_t c = steps % kCycle;
  if (c < 2 * kTrial && c % kTrial >= kSkip) t[used_frames] += seconds;
  if (c == 2 * kTrial - 1) {
    frames = t[1] < t[0];
    t[0] = t[1] = 0;
  }
  ++steps;
  frame_steps += used_frames;
}

void Simulation::forces_and_integrate(bool integrate, bool update_history) {
  StepProfile* const prof = profile;
  const double tb0 = prof ? par::wtime() : 0;
  if (need_rebuild_ || pstart_.size() != p.size() + 1) {
    build_neighbours();
    if (prof) prof->builds++;
  }
  if (prof) prof->build += par::wtime() - tb0;
  if (energy_on_ && integrate) energy_before_step();  // after the build: it may have reordered the grains
  const size_t n = p.size();
  const double dt_ = dt;
  if (!law_ || law_->key != prm.contact_law) law_ = &contact_law(prm.contact_law);
  const ContactLawRow& law = *law_;
  // Per-material pair parameters (the law's: paper eqs 3-4 with mean G, nu by default) and wall parameters.
  const size_t nm = materials.size();
  pp_.resize(nm * nm);
  wp_.resize(nm);
  for (size_t a = 0; a < nm; ++a) {
    wp_[a] = law.wall_params(wall_params((int)a));
    for (size_t b = 0; b < nm; ++b)
      pp_[a * nm + b] = law.params(materials[a], effective_mu((int)a), materials[b], effective_mu((int)b));
  }
  const double delta = prm.damping, h = dt, gz = prm.gravity, ds = prm.density_scale;
  constexpr size_t kOwnerChunk = 64;
  const int isa = (int)kernel_isa_;
  // The energy ledger's copies while it is on (they also store per-contact energies; solver/energy.hpp).
  const bool energy = energy_on_ && update_history;
  if (energy) {
    pen_.resize(4 * pi_.size());
    wen_.resize(4 * wk_.size());
  }
  const PairKernel kernel = energy ? law.energy_kernel[isa][nm == 1] : law.kernel[isa][nm == 1][update_history];
  const WallKernel wall_loop = energy ? law.energy_wall_loop[isa] : law.wall_loop[isa][update_history];
  static_assert(sizeof(InContrib) == 6 * sizeof(double));
  static_assert(sizeof(LawParams) == 3 * sizeof(double));  // read as triples
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  const PairKernelArgs ka{pi_.data(), pj_.data(), p.x.data()->data(), p.v.data()->data(), p.w.data()->data(), p.r.data(), p.mat.data(), pp_.data(), nm, dt_,
                          pshear_.data()->data(), energy ? pen_.data() : nullptr};
  const WallSet& ws = wall_set;
  Vec3* const whist[6] = {wall_shear[0].data(), wall_shear[1].data(), wall_shear[2].data(),
                          wall_shear[3].data(), wall_shear[4].data(), wall_shear[5].data()};
  const WallKernelArgs wka{wk_.data(), wwl_.data(), p.x.data()->data(), p.v.data()->data(), p.w.data()->data(), p.r.data(),
                           p.mat.data(), wp_.data(), wall_pos.data(), wall_vel.data(), ws.nearer_only.data(),
                           ws.touch_at_zero.data(), whist, dt_, wf_.data(), wt_.data(), wfn_.data(), wkn_.data(),
                           wover_.data(), wtouch_.data(), wslide_.data(), energy ? wen_.data() : nullptr};
  if (integrate && (hm_stamp_ != mass_stamp_ || hm_dt_ != dt_ || hm_.size() != n)) {
    // The leapfrog's dt / m and dt / I, divided once per change of the masses or of dt, not per step.
    hm_.resize(n);
    hi_.resize(n);
    for (size_t k = 0; k < n; ++k) {
      hm_[k] = dt_ / mass_[k];
      hi_[k] = dt_ / inertia_[k];
    }
    hm_stamp_ = mass_stamp_;
    hm_dt_ = dt_;
  }
  const double* const hmk = hm_.data();
  const double* const hik = hi_.data();
  const bool ext = (bool)external_force;
  const double t_now = time;
#ifdef _OPENMP
  const size_t maxt = (size_t)std::max(1, omp_get_max_threads());
#else
  const size_t maxt = 1;
#endif
  scratch_.resize(maxt);
  wscratch_.resize(maxt);
  if (maxt > 1) {
    outbox_.resize(maxt * maxt);
    wfk_.resize(wk_.size());
  }
  // The region's team (omp_get_max_threads(): what the next region gets, no dynamic adjustment) and its blocks.
  plan_blocks(n, (int)maxt);
  const size_t* const split = balance_.split.data();
  const bool balancing = maxt > 1;
  // The threads' frames (see Frame): used only with the planned team; their lists are made again, by each
  // thread for its block, after a neighbour build or a block move (every thread sees the same decision).
  const bool frames = maxt > 1 && (halo == Halo::Frames || (halo == Halo::Auto && halo_tuner_.use(halo_tuner_.steps)));
  bool refresh = false;
  if (frames) {
    frame_.resize(maxt);
    for (size_t t = 0; t < maxt; ++t) {
      const Frame& f = frame_[t];
      refresh = refresh || f.gen != rebuilds_ || f.g0 != split[t] || f.g1 != split[t + 1] || f.n != n ||
                f.pairs != pi_.size();
    }
    if (refresh) {
      lpi_.resize(pi_.size());
      lpj_.resize(pj_.size());
    }
  }
  struct alignas(64) Busy { double s = 0; };
  std::vector<Busy> busy_of(maxt);
  // Per thread, padded to a cache line each: the largest squared displacement since the build (max is exact in
  // any order).
  struct alignas(64) Padded { double v = 0; };
  std::vector<Padded> maxd2_of(maxt);
  const double tr0 = prof || balancing ? par::wtime() : 0;
  std::array<double, StepProfile::kThreads> tgather{};  // when each thread left its gather loop (profile)
  // One region, one barrier (two with the frames). Thread t works on one block of grains in every phase: its
  // owners' pairs, its grains' wall entries, its grains' gather and integration. Only the partner contributions
  // of pairs that cross the block boundary, and the positions of the grains beside it (read in place, or copied
  // into the readers' frames by their owners), are shared between threads.
  // On 1 thread the region's body runs without a region: an empty GOMP region and its barrier cost ~3 us here,
  // ~1 % of a 4913-grain step and more of a small specimen's (bench/README.md, 22 Dec).
  // (Called inside a caller's region, an envelope's probe thread say, it is that thread's alone: tid 0 of 1, and
  // no barrier, which would bind to the caller's team.)
  auto region = [&](const int tid, const int nt) {
    StepProfile::Thread* const pt = prof && tid < StepProfile::kThreads ? &prof->th[tid] : nullptr;
    double tp = pt ? par::wtime() : 0;
    if (pt) pt->fork += tp - tr0;
    auto lap = [&](double& acc) {
      const double t = par::wtime();
      acc += t - tp;
      tp = t;
    };
    const double tb_start = balancing ? par::wtime() : 0;
    size_t g0 = split[tid], g1 = split[tid + 1];
    if ((size_t)nt != maxt) par::block_of(n, tid, nt, g0, g1);  // a smaller team than planned (never by default)
    const bool fr = frames && (size_t)nt == maxt;  // (a smaller team than planned reads the grains' arrays)
    PairKernelArgs kf = ka;
    if (fr) {
      Frame& F = frame_[tid];
      const size_t nown = g1 - g0;
      if (refresh) {
        F.g0 = g0;
        F.g1 = g1;
        F.n = n;
        F.pairs = pi_.size();
        F.gen = rebuilds_;
        std::vector<uint32_t>& gl = F.ghost;
        gl.clear();
        const size_t q0 = pstart_[g0], q1 = pstart_[g1];
        for (size_t q = q0; q < q1; ++q)
          if (pj_[q] < g0 || pj_[q] >= g1) gl.push_back(pj_[q]);
        std::sort(gl.begin(), gl.end());
        gl.erase(std::unique(gl.begin(), gl.end()), gl.end());
        for (size_t q = q0; q < q1; ++q) {
          const uint32_t j = pj_[q];
          lpi_[q] = pi_[q] - (uint32_t)g0;
          lpj_[q] = j >= g0 && j < g1 ? j - (uint32_t)g0
                                      : (uint32_t)(nown + (std::lower_bound(gl.begin(), gl.end(), j) - gl.begin()));
        }
        const size_t m = nown + gl.size();
        F.x.resize(m);
        F.v.resize(m);
        F.w.resize(m);
        F.r.resize(m);
        F.mat.resize(m);
        // Radii and materials change only with a build (a topology change, or init() after an edit, as the masses).
        std::memcpy(F.r.data(), p.r.data() + g0, nown * sizeof(double));
        std::memcpy(F.mat.data(), p.mat.data() + g0, nown * sizeof(int32_t));
        for (size_t s = 0; s < gl.size(); ++s) {
          F.r[nown + s] = p.r[gl[s]];
          F.mat[nown + s] = p.mat[gl[s]];
        }
      }
      std::memcpy(F.x.data(), p.x.data() + g0, nown * sizeof(Vec3));
      std::memcpy(F.v.data(), p.v.data() + g0, nown * sizeof(Vec3));
      std::memcpy(F.w.data(), p.w.data() + g0, nown * sizeof(Vec3));
      if (refresh) {
#pragma omp barrier  // every frame's ghost list made and sized
      }
      for (int u = 0; u < nt; ++u) {  // this block's grains that are ghosts of thread u, from this thread's lines
        if (u == tid) continue;
        Frame& G = frame_[u];
        const auto a = std::lower_bound(G.ghost.begin(), G.ghost.end(), (uint32_t)g0);
        const auto b = std::lower_bound(a, G.ghost.end(), (uint32_t)g1);
        size_t s = (G.g1 - G.g0) + (size_t)(a - G.ghost.begin());
        for (auto it = a; it != b; ++it, ++s) {
          const uint32_t j = *it;
          G.x[s] = p.x[j];
          G.v[s] = p.v[j];
          G.w[s] = p.w[j];
        }
      }
      if (pt) lap(pt->halo);
#pragma omp barrier  // every ghost written
      if (pt) lap(pt->barrier);
      kf.pi = lpi_.data();
      kf.pj = lpj_.data();
      kf.X = F.x.data()->data();
      kf.V = F.v.data()->data();
      kf.W = F.w.data()->data();
      kf.R = F.r.data();
      kf.mat = F.mat.data();
    }
    const PairKernelArgs& kargs = fr ? kf : ka;
    {  // this thread's pairs: those owned by its block of grains, in chunks of owners, each summed over its
       // own pairs while the chunk's pair outputs are in L1
      std::vector<double>& out = scratch_[tid].v;
      // Raw pointers in locals: the byte stores of the sliding flags may alias anything, and would otherwise
      // make the compiler reload every vector's data pointer for each pair.
      const uint32_t* const pst = pstart_.data();
      const uint32_t* const pjq = pj_.data();
      const uint32_t* const ins = inslot_.data();
      const double* const rr = p.r.data();
      InContrib* const pin = pin_.data();
      double* const pov = pover_.data();
      unsigned char* const psl = pslide_.data();
      Vec3* const pf = p.f.data();
      Vec3* const ptq = p.t.data();
      // The block of the thread that gathers grain j (only asked for a j outside this thread's block).
      auto receiver = [&](uint32_t j) -> int {
        if ((size_t)nt == maxt) return (int)(std::upper_bound(split, split + nt + 1, (size_t)j) - split) - 1;
        for (int r = 0; r + 1 < nt; ++r) {  // a smaller team than planned: par::block_of's blocks
          size_t lo, hi;
          par::block_of(n, r, nt, lo, hi);
          if (j < hi) return r;
        }
        return nt - 1;
      };
      Outbox* const obx = nt > 1 ? outbox_.data() + (size_t)tid * maxt : nullptr;
      if (obx)
        for (int r = 0; r < nt; ++r) obx[r].count = 0;
      // kOut (2+ threads): a pair whose partner another thread gathers leaves its contribution in that thread's
      // outbox instead of in pin_ (a compile-time switch: the 1-thread loop stays as lean as before).
      auto owner_loop = [&](auto out_on) {
        constexpr bool kOut = decltype(out_on)::value;
        for (size_t gb = g0; gb < g1; gb += kOwnerChunk) {
          const size_t ge = std::min(g1, gb + kOwnerChunk);
          out.resize(8 * (size_t)(pst[ge] - pst[gb]));
          kernel(kargs, pst[gb], pst[ge], out.data());
          const double* const o0 = out.data() - 8 * (size_t)pst[gb];
          for (size_t k = gb; k < ge; ++k) {
            const double rk = rr[k];
            double Fo[3] = {0.0, 0.0, 0.0}, To[3] = {0.0, 0.0, 0.0};
            for (uint32_t q = pst[k]; q < pst[k + 1]; ++q) {
              const double* o = o0 + 8 * (size_t)q;  // f[3], n x s[3], U, sliding
              const uint32_t j = pjq[q];
              InContrib* in = &pin[ins[q]];  // the partner's side, stored where its gather reads in order
              InContrib away;
              if constexpr (kOut)
                if (j < g0 || j >= g1) in = &away;  // the partner's gather runs on another thread: to its outbox
              const double U = o[6];
              pov[q] = U;
              psl[q] = o[7] != 0.0;
              // A non-contact (U <= 0) without a branch (a sixth of the listed pairs, unpredictable): its outputs
              // times w = 0 add +-0 to the owner's sums and store +-0 for the partner's F -= f, T += tj; times
              // w = 1 they are the contact's, exactly. Exact no-ops: a sum started at +0 that only adds is never
              // -0 (round to nearest), and x + (+-0) = x for any other x.
              const double w = (double)(U > 0);
              const double li = rk - 0.5 * U;     // k is the owner
              const double lj = rr[j] - 0.5 * U;  // the partner's branch length
              for (int c = 0; c < 3; ++c) {
                const double f = o[c] * w, g = o[3 + c] * w;
                const double ti = li * g;
                const double tj = -lj * g;
                Fo[c] += f;
                To[c] -= ti;
                in->f[c] = f;
                in->tj[c] = tj;
              }
              if constexpr (kOut)
                if (in == &away) post(obx[receiver(j)], away, ins[q]);
            }
            pf[k] = Vec3(Fo[0], Fo[1], Fo[2]);  // own-pair sums, completed by the gather below
            ptq[k] = Vec3(To[0], To[1], To[2]);
          }
        }
      };
      if (obx) {
        owner_loop(std::true_type{});
      } else {
        owner_loop(std::false_type{});
      }
    }
    if (pt) lap(pt->pairs);
    if (g1 > g0) wall_loop(wka, wgstart_[g0], wgstart_[g1], wscratch_[tid].v);  // this block's wall entries
    if (nt > 1) {
      stream_wall_sums(wfk_.data(), wfn_.data(), wkn_.data(), wgstart_[g0], wgstart_[g1]);
      stream_fence();  // this thread's streamed outbox entries and wall sums visible before the barrier
    }
    if (pt) lap(pt->walls);
    const double tb_arrive = balancing ? par::wtime() : 0;
    if (nt > 1) {
#pragma omp barrier  // every pair and wall force is known
    }
    const double tb_leave = balancing ? par::wtime() : 0;
    if (pt) lap(pt->barrier);
    if (nt > 1)  // the other threads' contributions to this block's grains, into their slots (any order)
      for (int src = 0; src < nt; ++src) {
        if (src == tid) continue;
        const Outbox& ob = outbox_[(size_t)src * maxt + tid];
        InContrib* const pin = pin_.data();
        for (size_t i = 0; i < ob.count; ++i) pin[ob.e[i].slot] = ob.e[i].c;
      }
    if (integrate && nt > 1 && !fr)  // (counted with the gather; with the frames no other thread reads these)
      for (Vec3* a : {p.x.data(), p.v.data(), p.w.data()}) claim_for_writing(a + g0, g1 - g0);
    // The wall sums, each in its fixed (id) order, walls dealt round the threads: bit-identical for any count.
    for (int wl = tid; wl < 6; wl += nt) {
      double fsum = 0, ksum = 0;
      if (nt > 1)
        for (size_t e = wofs_[wl]; e < wofs_[wl + 1]; ++e) {
          const WallSum& c = wfk_[wsum_[e]];
          fsum += c.fn;
          ksum += c.kn;
        }
      else
        for (size_t e = wofs_[wl]; e < wofs_[wl + 1]; ++e) {
          const uint32_t c = wsum_[e];
          fsum += wfn_[c];
          ksum += wkn_[c];
        }
      wall_force[wl] = fsum;
      wall_stiff[wl] = ksum;
    }
    double md2 = 0;
    const uint32_t* const ist = instart_.data();
    const InContrib* const pinc = pin_.data();
    const uint32_t* const wgs = wgstart_.data();
    const double* const wfn = wfn_.data();
    const Vec3* const wf = wf_.data();
    const Vec3* const wt = wt_.data();
    const double* const ms = mass_.data();
    const Vec3* const xb = x_build_.data();
    Vec3* const X = p.x.data();
    Vec3* const Vv = p.v.data();
    Vec3* const Wv = p.w.data();
    Vec3* const Fk = p.f.data();
    Vec3* const Tk = p.t.data();
    for (size_t k = g0; k < g1; ++k) {
      // Fixed order (see the header): incoming pairs, own pairs, gravity, walls 0..5.
      Vec3 F = Vec3::Zero(), T = Vec3::Zero();
      for (uint32_t e = ist[k]; e < ist[k + 1]; ++e) {  // in order, written by the owners
        const InContrib& in = pinc[e];
        for (int c = 0; c < 3; ++c) {
          F[c] -= in.f[c];
          T[c] += in.tj[c];
        }
      }
      F += Fk[k];
      T += Tk[k];
      if (gz != 0) F[2] -= ms[k] / ds * gz;
      for (uint32_t c = wgs[k]; c < wgs[k + 1]; ++c) {
        if (wfn[c] <= 0) continue;
        F += wf[c];
        T += wt[c];
      }
      if (ext) F += external_force(p.id[k], t_now);
      Fk[k] = F;
      Tk[k] = T;
      if (!integrate) continue;
      if (delta != 0) cundall_damping(F, T, Vv[k], Wv[k], delta);
      // Through locals: the stores of v and w would otherwise make the compiler load them back for x and md2.
      const Vec3 vk = Vv[k] + hmk[k] * F;  // (h / m) * F
      const Vec3 wk = Wv[k] + hik[k] * T;
      const Vec3 xk = X[k] + h * vk;
      Vv[k] = vk;
      Wv[k] = wk;
      X[k] = xk;
      md2 = std::max(md2, (xk - xb[k]).squaredNorm());
    }
    maxd2_of[tid].v = md2;
    if (balancing) busy_of[tid].s = (tb_arrive - tb_start) + (par::wtime() - tb_leave);
    if (pt) {
      lap(pt->gather);
      tgather[tid] = tp;
    }
  };
  if (maxt > 1) {
#pragma omp parallel
    region(par::thread_id(), par::thread_count());
  } else {
    region(0, 1);
  }
  const double tr1 = prof || balancing ? par::wtime() : 0;
  if (balancing && halo == Halo::Auto) halo_tuner_.record(frames, tr1 - tr0);
  if (prof)
    for (int t = 0; t < prof->threads && t < StepProfile::kThreads; ++t) prof->th[t].join += tr1 - tgather[t];
  if (balancing) {
    for (size_t t = 0; t < maxt; ++t) balance_.busy[t] += busy_of[t].s;
    rebalance_blocks(n);
  }
  double maxd2 = 0;
  for (const Padded& m : maxd2_of) maxd2 = std::max(maxd2, m.v);
  if (integrate && maxd2 > 0.25 * skin_ * skin_) need_rebuild_ = true;
  forces_current_ = !integrate;
  if (prof) prof->tail += par::wtime() - tr1;
}

void Simulation::compute_forces() { forces_and_integrate(false); }

void Simulation::setup_forces() { forces_and_integrate(false, false); }

// The integration loop of forces_and_integrate() on its own, with the forces of the last evaluation: the
// same arithmetic, so compute_forces() + advance() gives the bits of step().
void Simulation::advance() {
  if (energy_on_) energy_before_step();
  const size_t n = p.size();
  const double delta = prm.damping, h = dt;
  double maxd2 = 0;
#pragma omp parallel for schedule(static) reduction(max : maxd2)
  for (size_t k = 0; k < n; ++k) {
    Vec3 F = p.f[k], T = p.t[k];
    if (delta != 0) cundall_damping(F, T, p.v[k], p.w[k], delta);
    p.v[k] += (h / mass_[k]) * F;
    p.w[k] += (h / inertia_[k]) * T;
    p.x[k] += h * p.v[k];
    maxd2 = std::max(maxd2, (p.x[k] - x_build_[k]).squaredNorm());
  }
  if (maxd2 > 0.25 * skin_ * skin_) need_rebuild_ = true;
  forces_current_ = false;
  servo_and_move_walls();
  if (energy_on_) energy_after_step();
  ++step_count;
  time += dt;
  if (hook) hook->after_step(*this);
  if (observer) observer(*this);
}

void Simulation::advance_prescribed() {
  if (need_rebuild_ || pstart_.size() != p.size() + 1) build_neighbours();
  const size_t n = p.size();
  const double h = dt;
  double maxd2 = 0;
#pragma omp parallel for schedule(static) reduction(max : maxd2)
  for (size_t k = 0; k < n; ++k) {
    p.x[k] += h * p.v[k];
    maxd2 = std::max(maxd2, (p.x[k] - x_build_[k]).squaredNorm());
  }
  if (maxd2 > 0.25 * skin_ * skin_) need_rebuild_ = true;
  forces_current_ = false;
  for (int wl = 0; wl < 6; ++wl) {
    wall_pos[wl] += wall_vel[wl] * dt;
    if (std::abs(wall_pos[wl] - wall_build_[wl]) > 0.5 * skin_) need_rebuild_ = true;
  }
  ++step_count;
  time += dt;
}

// LAMMPS velocity Verlet from (x0, v0): F0 at setup, v(1/2) = v0 + dt/2 F0/m, x1 = x0 + dt v(1/2); from then on
// crushprobe's leapfrog with half-step velocities is the same scheme.
void Simulation::start_from_full_step() {
  setup_forces();
  const size_t n = p.size();
  const double hh = 0.5 * dt, delta = prm.damping;
  for (size_t k = 0; k < n; ++k) {
    Vec3 F = p.f[k], T = p.t[k];
    if (delta != 0) cundall_damping(F, T, p.v[k], p.w[k], delta);  // full-step signs (LAMMPS: fix external at setup)
    p.v[k] += (hh / mass_[k]) * F;
    p.w[k] += (hh / inertia_[k]) * T;
  }
  advance_prescribed();
}

}  // namespace cp
