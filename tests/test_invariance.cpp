// Invariances the solver guarantees by construction: memory order, thread count (bit-identical), and the
// antisymmetry of pair forces (Newton's third law: total contact force of an isolated packing is zero).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "tests/test_util.hpp"

using namespace cp;

namespace {
// 1500 steps with sigma_z servo-ramped from 1 to 1.5 MPa, lateral walls fixed: contacts slide and rotate.
Stage shear_stage() {
  Stage st;
  st.axis[2].mode = AxisControl::Mode::Stress;
  st.axis[2].target = 1.5e6;
  st.ramp_steps = 500;
  st.max_steps = 1500;
  st.min_steps = 1500;
  return st;
}
}  // namespace

TEST(Invariance, PermutingMemoryOrderChangesNothing) {
  Simulation a = cp::testing::confined_specimen(300, 1e6, 11);
  // Same state, particles stored in reverse order.
  Simulation b = a;
  const size_t n = a.p.size();
  std::vector<size_t> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  std::reverse(perm.begin(), perm.end());
  const auto hist = a.export_pair_histories();
  Particles q;
  for (size_t k : perm) {
    const size_t o = q.add(a.p.id[k], a.p.x[k], a.p.r[k], a.p.mat[k]);
    q.v[o] = a.p.v[k];
    q.w[o] = a.p.w[k];
  }
  b.p = q;
  b.import_pair_histories(hist);
  for (auto& ws : b.wall_shear) ws.assign(n, Vec3::Zero());
  for (int wl = 0; wl < 6; ++wl)
    for (size_t k = 0; k < n; ++k) b.wall_shear[wl][n - 1 - k] = a.wall_shear[wl][k];
  b.init();
  a.import_pair_histories(hist);
  a.init();
  for (int s = 0; s < 300; ++s) {
    a.step();
    b.step();
  }
  // Compared by id (the solver's spatial sort may move grains in memory in either run).
  std::vector<size_t> where(n + 1000, SIZE_MAX);
  for (size_t k = 0; k < n; ++k) where.at(b.p.id[k]) = k;
  for (size_t k = 0; k < n; ++k) {
    const size_t kb = where.at(a.p.id[k]);
    ASSERT_EQ(a.p.id[k], b.p.id[kb]);
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(a.p.x[k][c], b.p.x[kb][c]);  // bit-identical: summation order is fixed by ids
      EXPECT_EQ(a.p.w[k][c], b.p.w[kb][c]);
    }
  }
}

// Three threads too: the blocks of grains (and with them the wall entries) split unevenly, and the six wall sums
// are dealt round the threads (each still summed in id order).
TEST(Invariance, OneTwoAndThreeThreadsBitIdentical) {
  Simulation base = cp::testing::confined_specimen(300, 1e6, 12);
  const Stage st = shear_stage();
  Simulation a = base;
  a.set_threads(1);
  a.run_stage(st);
  for (int nt : {2, 3}) {
    Simulation b = base;
    b.set_threads(nt);
    b.run_stage(st);
    for (size_t k = 0; k < a.p.size(); ++k)
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(a.p.x[k][c], b.p.x[k][c]) << nt << " threads";
        ASSERT_EQ(a.p.v[k][c], b.p.v[k][c]) << nt << " threads";
      }
    for (int w = 0; w < 6; ++w) {
      EXPECT_EQ(a.wall_pos[w], b.wall_pos[w]) << nt << " threads";
      EXPECT_EQ(a.wall_force[w], b.wall_force[w]) << nt << " threads";
    }
  }
}

// The threads' blocks follow their measured speeds (solver/forces.cpp); whatever the partition, the bits are
// those of one thread: fixed lopsided shares (a block of a tenth, an empty one), and the measured balance ({}:
// the blocks move every 32 steps with the timings of this machine).
TEST(Invariance, AnyPartitionOfTheGrainsAmongThreadsBitIdentical) {
  Simulation base = cp::testing::confined_specimen(300, 1e6, 12);
  const Stage st = shear_stage();
  Simulation a = base;
  a.set_threads(1);
  a.run_stage(st);
  const std::vector<std::vector<double>> shares = {{0.1, 0.9}, {0.9, 0.1}, {0.5, 0.0, 0.5}, {0.2, 0.3, 0.5}, {}};
  for (const std::vector<double>& sh : shares) {
    Simulation b = base;
    const int nt = sh.empty() ? 2 : (int)sh.size();
    b.set_threads(nt);
    b.set_thread_shares(sh);
    b.run_stage(st);
    ASSERT_EQ(b.thread_blocks().size(), (size_t)nt + 1);
    if (sh.size() == 2) EXPECT_EQ(b.thread_blocks()[1], (size_t)(sh[0] * (double)b.p.size()));  // as given
    std::string what = fmt::format("{} threads, shares", nt);
    for (double f : sh) what += fmt::format(" {}", f);
    for (size_t k = 0; k < a.p.size(); ++k)
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(a.p.x[k][c], b.p.x[k][c]) << what;
        ASSERT_EQ(a.p.w[k][c], b.p.w[k][c]) << what;
      }
    for (int w = 0; w < 6; ++w) EXPECT_EQ(a.wall_force[w], b.wall_force[w]) << what;
  }
}

// On 2+ threads the pair kernels read the other blocks' grains either from the grains' arrays or from per-thread
// frames (copies of the block and of its ghosts, written by the ghosts' own threads); Auto times both in turn and
// switches between them within the run. Every way gives the bits of one thread, whatever the partition.
TEST(Invariance, HaloModesBitIdentical) {
  Simulation base = cp::testing::confined_specimen(300, 1e6, 12);
  const Stage st = shear_stage();
  Simulation a = base;
  a.set_threads(1);
  a.run_stage(st);
  using H = Simulation::Halo;
  for (const H h : {H::Shared, H::Frames, H::Auto})
    for (const std::vector<double>& sh : std::vector<std::vector<double>>{{}, {0.1, 0.9}, {0.2, 0.3, 0.5}}) {
      Simulation b = base;
      const int nt = sh.empty() ? 2 : (int)sh.size();
      b.set_threads(nt);
      b.set_thread_shares(sh);
      b.halo = h;
      b.run_stage(st);
      const std::string what = fmt::format("halo {}, {} threads, {} shares", (int)h, nt, sh.size());
      if (h == H::Auto) {  // both ways were used within the run
        EXPECT_GT(b.steps_with_frames(), 0u) << what;
        EXPECT_LT(b.steps_with_frames(), b.steps_timed_halo()) << what;
      }
      for (size_t k = 0; k < a.p.size(); ++k)
        for (int c = 0; c < 3; ++c) {
          ASSERT_EQ(a.p.x[k][c], b.p.x[k][c]) << what;
          ASSERT_EQ(a.p.v[k][c], b.p.v[k][c]) << what;
          ASSERT_EQ(a.p.w[k][c], b.p.w[k][c]) << what;
        }
      for (int w = 0; w < 6; ++w) EXPECT_EQ(a.wall_force[w], b.wall_force[w]) << what;
    }
}

// Halo::Auto's choice: each cycle times the shared reads, then the frames, and keeps the faster for its rest.
TEST(HaloTuner, KeepsTheFasterWayOfEachCycle) {
  using T = cp::HaloTuner;
  for (const bool frames_faster : {true, false}) {
    T h;
    for (int cycle = 0; cycle < 2; ++cycle) {
      for (uint64_t k = 0; k < T::kCycle; ++k) {
        const bool f = h.use(h.steps);
        if (k < T::kTrial) EXPECT_FALSE(f) << k;
        else if (k < 2 * T::kTrial) EXPECT_TRUE(f) << k;
        else EXPECT_EQ(f, frames_faster) << k;
        // The faster way's first kSkip evaluations are slow (the frames' refresh, say): counted, they would
        // make it look slower.
        const bool faster = f == frames_faster;
        const double sec = faster && k % T::kTrial < T::kSkip ? 1.0 : (faster ? 1e-4 : 2e-4);
        h.record(f, sec);
      }
    }
    EXPECT_EQ(h.steps, 2 * T::kCycle);
    EXPECT_EQ(h.frame_steps, frames_faster ? 2 * (T::kCycle - T::kTrial) : 2 * T::kTrial);
  }
}

// The vectorised pair loop exists once per instruction set and in two forms (one material: parameters
// broadcast; several: gathered per pair), the wall loop once per instruction set: each must give the bits of
// the scalar baseline. In the
// two-material case grains of every other id are softer and rougher.
TEST(Invariance, PairKernelInstructionSetsBitIdentical) {
  const Simulation confined = cp::testing::confined_specimen(300, 1e6, 14);
  int tested = 0;
  for (bool two_materials : {false, true}) {
    Simulation base = confined;
    if (two_materials) {
      Material soft = base.materials[0];
      soft.name = "soft";
      soft.G *= 0.7;
      soft.mu = 0.5;
      base.materials.push_back(soft);
      for (size_t k = 0; k < base.p.size(); ++k) base.p.mat[k] = (int)(base.p.id[k] % 2);
      base.init();
    }
    const Stage st = shear_stage();
    Simulation ref = base;
    ref.set_kernel_isa(KernelIsa::Baseline);
    ref.run_stage(st);
    const State sr = ref.measure();
    ASSERT_GT(sr.sliding, 0u) << "no sliding contact: the Coulomb branch is not exercised";
    for (KernelIsa isa : {KernelIsa::Avx2, KernelIsa::Avx512}) {
      if (!kernel_isa_supported(isa)) continue;
      ++tested;
      Simulation s = base;
      s.set_kernel_isa(isa);
      s.run_stage(st);
      for (size_t k = 0; k < s.p.size(); ++k)
        for (int c = 0; c < 3; ++c) {
          ASSERT_EQ(s.p.x[k][c], ref.p.x[k][c]) << to_string(isa) << " two materials " << two_materials;
          ASSERT_EQ(s.p.w[k][c], ref.p.w[k][c]) << to_string(isa) << " two materials " << two_materials;
        }
      for (int w = 0; w < 6; ++w) EXPECT_EQ(s.wall_pos[w], ref.wall_pos[w]) << to_string(isa);
      EXPECT_EQ(s.measure().sliding, sr.sliding);
    }
  }
  if (tested == 0) GTEST_SKIP() << "CPU has neither AVX2 nor AVX-512: only the baseline kernel exists here";
}

TEST(Invariance, ContactForcesSumToWallForces) {
  Simulation s = cp::testing::confined_specimen(300, 1e6, 13);
  s.compute_forces();
  // Newton's third law: the grains' net force is the sum of the wall reactions (pair forces cancel).
  Vec3 net = Vec3::Zero();
  for (size_t k = 0; k < s.p.size(); ++k) net += s.p.f[k];
  Vec3 walls = Vec3::Zero();
  for (int a = 0; a < 3; ++a) walls[a] = s.wall_force[2 * a] - s.wall_force[2 * a + 1];
  const double scale = s.wall_force[4];
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(net[c], walls[c], 1e-9 * scale);  // round-off of ~1e3 terms
}

// The LAMMPS-compatible laws (both tangential variants) with LAMMPS's wall planes (nearer plane, s = r touches)
// and frictional walls keep every invariance: thread count, memory order, instruction set, bit for bit.
TEST(Invariance, LammpsLawsThreadsMemoryOrderAndInstructionSets) {
  const Simulation confined = cp::testing::confined_specimen(300, 1e6, 15);
  for (const char* law : {"lammps_mindlin", "lammps_mindlin_force"}) {
    Simulation base = confined;
    base.prm.contact_law = law;
    base.wall_set.nearer_only = {true, true, true};
    base.wall_set.touch_at_zero.fill(true);
    base.wall_material.mu = 0.35;
    base.import_pair_histories({});  // the paper's shear forces are no displacement history
    for (auto& ws : base.wall_shear) std::fill(ws.begin(), ws.end(), Vec3::Zero());
    base.init();
    const Stage st = shear_stage();
    Simulation ref = base;
    ref.set_threads(1);
    ref.set_kernel_isa(KernelIsa::Baseline);
    ref.run_stage(st);
    ASSERT_GT(ref.measure().sliding, 0u) << law;
    // Reverse memory order (histories are all zero here), two threads, the default instruction set.
    Simulation b = base;
    const size_t n = b.p.size();
    std::vector<uint32_t> rev(n);
    std::iota(rev.begin(), rev.end(), 0u);
    std::reverse(rev.begin(), rev.end());
    b.p.permute(rev);
    b.import_pair_histories({});
    b.init();
    b.set_threads(2);
    b.run_stage(st);
    std::vector<size_t> where(n + 1000, SIZE_MAX);
    for (size_t k = 0; k < n; ++k) where.at(b.p.id[k]) = k;
    for (size_t k = 0; k < n; ++k) {
      const size_t kb = where.at(ref.p.id[k]);
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(ref.p.x[k][c], b.p.x[kb][c]) << law;
        ASSERT_EQ(ref.p.w[k][c], b.p.w[kb][c]) << law;
      }
    }
    for (int w = 0; w < 6; ++w) EXPECT_EQ(ref.wall_pos[w], b.wall_pos[w]) << law;
  }
}

// step() is compute_forces() + advance(), bit for bit (the split lets outputs see the forces at their positions).
TEST(Invariance, StepIsComputeForcesThenAdvance) {
  const Simulation base = cp::testing::confined_specimen(300, 1e6, 16);
  for (const char* law : {"hertz_mindlin", "lammps_mindlin"}) {
    Simulation a = base, b = base;
    a.prm.contact_law = b.prm.contact_law = law;
    a.control[2].mode = b.control[2].mode = AxisControl::Mode::Stress;
    a.control[2].target = b.control[2].target = 1.3e6;
    for (int s = 0; s < 400; ++s) {
      a.step();
      b.compute_forces();
      ASSERT_TRUE(b.forces_current());
      b.advance();
      ASSERT_FALSE(b.forces_current());
    }
    for (size_t k = 0; k < a.p.size(); ++k)
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(a.p.x[k][c], b.p.x[k][c]) << law;
        ASSERT_EQ(a.p.w[k][c], b.p.w[k][c]) << law;
      }
    EXPECT_EQ(a.wall_pos, b.wall_pos);
    EXPECT_EQ(a.step_count, b.step_count);
  }
}
