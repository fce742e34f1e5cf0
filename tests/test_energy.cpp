// The energy ledger (solver/energy.hpp, issue 17) against closed forms: a head-on elastic collision (no work, no
// dissipation: the kinetic energy comes back), a sphere sliding on a wall until it rolls (dissipation mu F_n x slip
// = m v0^2 / 7), the damping term's work in free fall (D_d = delta x the work of gravity), a deleted grain (the
// ledger's crushing removal = the stored and kinetic energy it takes away), and the closure of small probes with and
// without crushing. It only observes: trajectories are bit-identical with it on or off, and its totals are the
// same for any thread count; a balance kept on disk (probe records) reads back to the same bits.
#include <fmt/core.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "probes/probe.hpp"
#include "probes/probe_store.hpp"
#include "tests/test_util.hpp"

using namespace cp;

namespace {
const double R = 1e-4, G = 3e9, nu = 0.3, rho = 2650;

Simulation free_box(double damping, double mu = 0.35) {
  Simulation s;
  s.materials[0] = Material{"grain", G, nu, mu, rho};
  for (int a = 0; a < 3; ++a) s.wall_pos[2 * a] = -20 * R, s.wall_pos[2 * a + 1] = 20 * R;
  s.prm.damping = damping;
  return s;
}

// Two equal spheres approaching along x, walls far away (as tests/test_collisions.cpp).
Simulation two_spheres(double v, double dt_safety) {
  Simulation s = free_box(0.0);
  s.p.add(0, Vec3(-1.05 * R, 0, 0), R, 0);
  s.p.add(1, Vec3(1.05 * R, 0, 0), R, 0);
  s.p.v[0] = Vec3(v, 0, 0);
  s.p.v[1] = Vec3(-v, 0, 0);
  s.prm.dt_safety = dt_safety;
  s.init();
  return s;
}

// Runs a head-on collision to separation with the ledger on; returns the largest |closure| during it relative to
// the initial kinetic energy, and fills the balance over the whole collision.
double collide(double dt_safety, EnergyBalance& total, double& k0) {
  Simulation s = two_spheres(0.5, dt_safety);
  s.set_energy_ledger(true);
  double worst = 0;
  bool touched = false;
  for (int k = 0; k < 400000; ++k) {
    s.step();
    if (k == 0) k0 = s.energy().kinetic();
    const double f = s.p.f[0].norm();
    worst = std::max(worst, std::abs(s.energy_since_start().closure()));
    if (f > 0) touched = true;
    if (touched && f == 0) break;
  }
  EXPECT_TRUE(touched);
  total = s.energy_since_start();
  return worst / k0;
}
}  // namespace

// No walls move, nothing slides or is damped: the ledger's work and dissipation are zero exactly, and the kinetic
// energy after the contact equals that before it to the leapfrog's restitution error. During the contact the
// ledger's stored + kinetic energy (kinetic energy at the half steps, elastic at the whole ones) differs from the
// start by O(omega dt) (the half-step stagger), which halving dt halves.
TEST(EnergyLedger, HeadOnElasticCollisionConservesEnergy) {
  EnergyBalance a, b;
  double k0a = 0, k0b = 0;
  const double worst_a = collide(0.02, a, k0a), worst_b = collide(0.01, b, k0b);
  for (const EnergyBalance* e : {&a, &b}) {
    EXPECT_EQ(e->work, 0.0);
    EXPECT_EQ(e->friction, 0.0);
    EXPECT_EQ(e->damping, 0.0);
    EXPECT_EQ(e->crushing, 0.0);
  }
  // After separation: no elastic energy left, the kinetic energy back: restitution 1 - O(dt^2) within 1e-6, as
  // tests/test_collisions.cpp measures it, so the kinetic energy (e^2) within 2e-6 (measured 1.7e-6 and 8e-8).
  EXPECT_EQ(a.d_elastic, 0.0);
  EXPECT_LT(std::abs(a.d_kinetic) / k0a, 2e-6);
  EXPECT_LT(std::abs(b.d_kinetic) / k0b, 2e-6);
  std::printf("head-on: closure after %.3g, %.3g of K0; largest during the contact %.3g (dt), %.3g (dt/2)\n",
              a.closure() / k0a, b.closure() / k0b, worst_a, worst_b);
  // The stagger is first order in dt: halving dt halves the largest excursion (within 20 %: the sampling of the
  // peak), and with ~700 steps per contact it is below 1 %.
  EXPECT_LT(worst_a, 0.01);
  EXPECT_NEAR(worst_a / worst_b, 2.0, 0.4);
}

// A sphere on the floor under gravity, launched with v0 and no spin: friction slows it and spins it up until it
// rolls at 5/7 v0 (rigid-body theory); the energy lost is m v0^2 / 7 = mu m g x slip (slip = v0^2 / (7 mu g)). The
// ledger's friction must equal mu F_n x the slip it integrates, and the closed form.
TEST(EnergyLedger, SlidingSphereDissipatesMuFnSlip) {
  const double mu = 0.35, g = 9.81, v0 = 0.01;
  Simulation s = free_box(0.0, mu);
  s.wall_material.mu = mu;  // walls are frictionless by default (the paper's box)
  s.prm.gravity = g;
  s.p.add(0, Vec3(0, 0, 0), R, 0);
  s.init();
  // Start at the static overlap (Hertz at a rigid wall, R* = R): F_n = 4/3 E* sqrt(R) U^{3/2} = m g, so the
  // sphere does not bounce.
  const double m = s.mass(0), Es = s.wall_params(0).Estar;
  const double U = std::pow(m * g / (4.0 / 3.0 * Es * std::sqrt(R)), 2.0 / 3.0);
  s.p.x[0] = Vec3(0, 0, s.wall_pos[4] + R - U);
  s.p.v[0] = Vec3(v0, 0, 0);
  s.set_energy_ledger(true);
  double slip_work = 0;  // mu F_n x slip, integrated from the contact's own slip velocity at sliding steps
  int sliding_steps = 0;
  for (int k = 0; k < 200000; ++k) {
    const Vec3 v = s.p.v[0], w = s.p.w[0];
    s.step();
    bool sliding = false;
    double fn = 0;
    s.for_each_wall_contact_detail([&](const Simulation::WallContactDetail& c) {
      sliding = c.sliding;
      fn = c.fn;
    });
    if (k > 0 && sliding) {  // the ledger's first step takes the state only
      // The slip of the step: the contact point's velocity v + w x (-l z) at the half step the law uses (the
      // velocities before the step), l = R - U/2 (hertz_mindlin's branch length; U of this step's evaluation).
      double Uk = 0;
      s.for_each_wall_contact_detail([&](const Simulation::WallContactDetail& c) { Uk = c.overlap; });
      const Vec3 slipv = v + w.cross(Vec3(0, 0, -(R - 0.5 * Uk)));
      slip_work += mu * fn * std::hypot(slipv.x(), slipv.y()) * s.dt;
      ++sliding_steps;
    }
    if (k > 100 && !sliding) break;
  }
  const EnergyBalance e = s.energy_since_start();
  const double closed = m * v0 * v0 / 7.0;
  std::printf("sliding: %d steps; friction %.6e J, mu Fn slip %.6e J, m v0^2/7 %.6e J; closure %.3g of friction\n",
              sliding_steps, e.friction, slip_work, closed, e.closure() / e.friction);
  ASSERT_GT(sliding_steps, 1000);
  // In steady sliding the law's slip (|F_tr| - mu F_n) / k_s is the tangential slip of the step exactly (the trial
  // force and the slip are aligned); they differ only in the first and last sliding steps: 1e-5 (measured < 1e-6).
  EXPECT_NEAR(e.friction / slip_work, 1.0, 1e-5);
  // Closed form (rigid bodies): the contact's compliance (the spring energy, <= (mu F_n)^2 / (2 k_s) ~ 1e-6 of
  // it) and the ends of the slide, resolved to a step of its 13000: 3e-4 (measured 7.6e-5, closure 7.7e-5).
  EXPECT_NEAR(e.friction / closed, 1.0, 3e-4);
  EXPECT_LT(std::abs(e.closure()) / e.friction, 3e-4);
}

// Free fall with local damping: F = m g on every step, so F_d = -delta m g sign(v) and the damping term removes
// delta x the work of gravity; the kinetic energy gains the rest. Exact up to round-off (no contacts).
TEST(EnergyLedger, DampingDissipationIsTheDampingTermsWork) {
  const double delta = 0.6, g = 9.81;
  Simulation s = free_box(delta);
  s.prm.gravity = g;
  s.p.add(0, Vec3(0, 0, 10 * R), R, 0);
  s.p.v[0] = Vec3(0, 0, -0.01);  // falling from the first step on: sign(v) is the same at every step
  s.init();
  s.set_energy_ledger(true);
  for (int k = 0; k < 2000; ++k) s.step();
  const EnergyBalance e = s.energy_since_start();
  ASSERT_GT(e.body_work, 0);
  // Round-off: 2000 steps, each adding a few ulps (1.1e-16) of its term to the sums, and the kinetic energy a
  // difference of the end and start values (K_end / dK ~ 10 here): 1e-11 (measured 2.6e-12).
  EXPECT_NEAR(e.damping / (delta * e.body_work), 1.0, 1e-11);
  EXPECT_NEAR(e.d_kinetic / ((1 - delta) * e.body_work), 1.0, 1e-11);
  EXPECT_LT(std::abs(e.closure()) / e.body_work, 1e-11);
}

namespace {
// A hook that deletes one grain (a "delete" split) at a given step and records, just before, the energy the grain
// takes away, computed independently of the ledger: Hertz 8/15 E* sqrt(R*) U^{5/2} and |F_t|^2 / (2 x 8 G* a) of
// its pair and wall contacts, and 1/2 m v^2 + 1/2 I w^2.
struct DeleteOne : StepHook {
  uint64_t at_step = 0, id = 0, events = 0;
  double removed = 0, ledger_before = 0, ledger_after = 0;
  void after_step(Simulation& s) override {
    if (s.step_count != at_step) return;
    size_t k = 0;
    while (s.p.id[k] != id) ++k;
    const Material& m = s.materials[0];
    const double Es = m.G / (1 - m.nu), Gs = m.G / (2 * (2 - m.nu));  // hertz_mindlin's pair mixing of one material
    double e = 0;
    s.for_each_contact_of(k, [&](const Simulation::ContactView& c) {
      const double Rs = s.p.r[c.i] * s.p.r[c.j] / (s.p.r[c.i] + s.p.r[c.j]);
      e += 8.0 / 15.0 * Es * std::sqrt(Rs) * std::pow(c.overlap, 2.5);
      e += c.history.squaredNorm() / (2 * 8 * Gs * std::sqrt(Rs * c.overlap));
    });
    s.for_each_wall_contact_detail([&](const Simulation::WallContactDetail& c) {
      if (c.i != k) return;
      const WallConstants wc = s.wall_params(0);
      e += 8.0 / 15.0 * wc.Estar * std::sqrt(s.p.r[k]) * std::pow(c.overlap, 2.5);
      e += c.history.squaredNorm() / (2 * 8 * wc.Gstar * std::sqrt(s.p.r[k] * c.overlap));
    });
    e += 0.5 * s.mass(k) * s.p.v[k].squaredNorm() + 0.5 * s.inertia(k) * s.p.w[k].squaredNorm();
    removed = e;
    ledger_before = s.energy().crushing;
    s.replace_particles({id}, Particles{});
    ledger_after = s.energy().crushing;
    ++events;
  }
  uint64_t event_count() const override { return events; }
};
}  // namespace

TEST(EnergyLedger, CrushingRemovalIsTheStoredEnergyItDeletes) {
  Simulation s = cp::testing::confined_specimen(300, 1e6, 7);
  // The grain with the most contacts, so that its stored energy is large.
  size_t best = 0, most = 0;
  for (size_t k = 0; k < s.p.size(); ++k) {
    size_t c = 0;
    s.for_each_contact_of(k, [&](const Simulation::ContactView&) { ++c; });
    if (c > most) most = c, best = k;
  }
  ASSERT_GE(most, 4u);
  DeleteOne hook;
  hook.id = s.p.id[best];
  hook.at_step = s.step_count + 5;
  s.hook = &hook;
  s.set_energy_ledger(true);
  for (int k = 0; k < 10; ++k) s.step();
  ASSERT_EQ(hook.events, 1u);
  std::printf("delete: removed %.6e J (ledger %.6e J)\n", hook.removed, hook.ledger_after - hook.ledger_before);
  ASSERT_GT(hook.removed, 0);
  // The same formulas, evaluated apart: round-off.
  EXPECT_NEAR((hook.ledger_after - hook.ledger_before) / hook.removed, 1.0, 1e-12);
}

namespace {
std::vector<Vec3> positions(const Simulation& s) { return cp::testing::in_id_order(s, [&](size_t k) { return s.p.x[k]; }); }
std::vector<Vec3> velocities(const Simulation& s) { return cp::testing::in_id_order(s, [&](size_t k) { return s.p.v[k]; }); }

ProbeSpec small_probe(double alpha, bool ledger) {
  ProbeSpec p;
  p.alpha_deg = alpha;
  p.magnitude = 0.05;
  p.ramp_steps = 2000;
  p.max_hold_steps = 30000;
  p.energy_ledger = ledger;
  return p;
}
}  // namespace

// The ledger observes only: a probe with crushing is bit-identical with it on or off, and on 1 or 2 threads the
// ledger's totals are equal (serial sums in id order).
TEST(EnergyLedger, ObservesOnlyAndIsThreadInvariant) {
  Simulation s = cp::testing::confined_specimen(300, 1e6, 7);
  CrushModel crush(cp::testing::test_crush_params(5e8));
  ProbeResult off, on1, on2;
  {
    s.set_threads(1);
    off = run_probe(s, small_probe(90, false), ModelMode::Reference, &crush);
    on1 = run_probe(s, small_probe(90, true), ModelMode::Reference, &crush);
    s.set_threads(2);
    on2 = run_probe(s, small_probe(90, true), ModelMode::Reference, &crush);
  }
  EXPECT_EQ(off.steps, on1.steps);
  EXPECT_EQ(off.crush_events, on1.crush_events);
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(off.dstrain[a], on1.dstrain[a]);
    EXPECT_EQ(on1.dstrain[a], on2.dstrain[a]);
  }
  ASSERT_EQ(off.history.size(), on1.history.size());
  for (size_t k = 0; k < off.history.size(); ++k) EXPECT_EQ(off.history[k], on1.history[k]);
  EXPECT_FALSE(off.has_energy);
  ASSERT_TRUE(on1.has_energy && on2.has_energy);
  EXPECT_EQ(on1.energy.work, on2.energy.work);
  EXPECT_EQ(on1.energy.d_elastic, on2.energy.d_elastic);
  EXPECT_EQ(on1.energy.friction, on2.energy.friction);
  EXPECT_EQ(on1.energy.damping, on2.energy.damping);
  EXPECT_EQ(on1.energy.crushing, on2.energy.crushing);
  EXPECT_EQ(on1.energy.tangential_history, on2.energy.tangential_history);
  // Step by step, too, with the positions and velocities of every grain.
  Simulation a = s, b = s;
  a.set_threads(1);
  b.set_threads(1);
  b.set_energy_ledger(true);
  Stage st;
  st.axis[2].mode = AxisControl::Mode::Strain;
  st.axis[2].rate = 0.5;
  st.max_steps = 1500;
  a.run_stage(st);
  b.run_stage(st);
  EXPECT_EQ(positions(a), positions(b));
  EXPECT_EQ(velocities(a), velocities(b));
}

// Closure over small probes (300 grains, |ds| = 5 % of sigma_1): loading with crushing, unloading, and the
// non-crushable model; the goal of issue 17 is 1 % of the boundary work.
TEST(EnergyLedger, ProbeClosureWithinOnePercent) {
  static const Simulation s = cp::testing::confined_specimen(300, 1e6, 7);
  CrushModel crush(cp::testing::test_crush_params(5e8));
  for (const double alpha : {90.0, 270.0, 125.26}) {
    for (const ModelMode mode : {ModelMode::Reference, ModelMode::NonCrushable}) {
      const ProbeResult r = run_probe(s, small_probe(alpha, true), mode, mode == ModelMode::Reference ? &crush : nullptr);
      const EnergyBalance& e = r.energy;
      std::printf("probe %.2f %s: %llu steps, %llu events; W %.4e dE %.4e dK %.3e fric %.4e damp %.4e crush %.3e S_t %.3e: closure %.3g\n",
                  alpha, to_string(mode), (unsigned long long)r.steps, (unsigned long long)r.crush_events, e.work, e.d_elastic,
                  e.d_kinetic, e.friction, e.damping, e.crushing, e.tangential_history, e.closure_relative());
      EXPECT_LT(std::abs(e.closure_relative()), 0.01) << alpha << " " << to_string(mode);
      EXPECT_GE(e.friction, 0);
      EXPECT_GE(e.damping, 0);
    }
  }
}

namespace {
// The ledger's stored energies of the last evaluation, summed apart from the law's closed forms (pairs and walls
// separately): Hertz 2/5 F_n U, and the tangential spring of the history h, |h|^2 / (2 k_t) for a force history
// (hertz_mindlin, lammps_mindlin_force), k_t |h|^2 / 2 for a displacement history (lammps_mindlin).
struct Stored { double pair_n = 0, pair_t = 0, wall_n = 0, wall_t = 0; };
Stored stored_energies(const Simulation& s) {
  const ContactLawRow& law = contact_law(s.prm.contact_law);
  const double kf = s.prm.contact_law == "hertz_mindlin" ? 8.0 : 1.0;  // k_t = kf prm[1] a
  const bool force_history = s.prm.contact_law != "lammps_mindlin";
  auto spring = [&](const Vec3& h, double kt) { return force_history ? h.squaredNorm() / (2 * kt) : 0.5 * kt * h.squaredNorm(); };
  Stored e;
  s.for_each_contact([&](const Simulation::ContactView& c) {
    const int mi = s.p.mat[c.i], mj = s.p.mat[c.j];
    const LawParams pp = law.params(s.materials[mi], s.effective_mu(mi), s.materials[mj], s.effective_mu(mj));
    const double Rs = s.p.r[c.i] * s.p.r[c.j] / (s.p.r[c.i] + s.p.r[c.j]);
    e.pair_n += 0.4 * law.normal_force(c.overlap, Rs, pp.v) * c.overlap;
    e.pair_t += spring(c.history, kf * pp.v[1] * std::sqrt(Rs * c.overlap));
  });
  s.for_each_wall_contact_detail([&](const Simulation::WallContactDetail& c) {
    const LawParams wp = law.wall_params(s.wall_params(s.p.mat[c.i]));
    e.wall_n += 0.4 * c.fn * c.overlap;
    e.wall_t += spring(c.history, kf * wp.v[1] * std::sqrt(s.p.r[c.i] * c.overlap));
  });
  return e;
}
}  // namespace

// The ledger's wall loop is the vectorised one (wall_kernel.hpp, kEnergy): for every law, with frictional walls,
// a run is bit-identical with the ledger on or off, the ledger's totals are the same for every instruction set and
// thread count, and its stored energies are the pairs' plus the walls' (both nonzero), summed apart.
TEST(EnergyLedger, WallLoopEveryLawAndInstructionSet) {
  const Simulation confined = cp::testing::confined_specimen(300, 1e6, 15);
  Stage st;
  st.axis[2].mode = AxisControl::Mode::Strain;
  st.axis[2].rate = 0.5;
  st.max_steps = 1500;
  for (const char* key : {"hertz_mindlin", "lammps_mindlin", "lammps_mindlin_force"}) {
    Simulation base = confined;
    base.prm.contact_law = key;
    base.wall_material.mu = 0.35;
    if (std::string(key) != "hertz_mindlin") {  // the paper's shear forces are no displacement history
      base.import_pair_histories({});
      for (auto& ws : base.wall_shear) std::fill(ws.begin(), ws.end(), Vec3::Zero());
      base.init();
    }
    Simulation off = base;
    off.set_threads(1);
    off.set_kernel_isa(KernelIsa::Baseline);
    off.run_stage(st);
    std::vector<Simulation> on;
    for (KernelIsa isa : {KernelIsa::Baseline, KernelIsa::Avx2, KernelIsa::Avx512})
      if (kernel_isa_supported(isa)) {
        on.push_back(base);
        on.back().set_threads(isa == KernelIsa::Avx2 ? 2 : 1);
        on.back().set_kernel_isa(isa);
      }
    for (Simulation& s : on) {
      s.set_energy_ledger(true);
      s.run_stage(st);
      EXPECT_EQ(positions(s), positions(off)) << key;
      EXPECT_EQ(velocities(s), velocities(off)) << key;
      const EnergyTotals &a = on.front().energy(), &b = s.energy();
      EXPECT_EQ(a.boundary_work, b.boundary_work) << key;
      EXPECT_EQ(a.friction, b.friction) << key;
      EXPECT_EQ(a.tangential_history, b.tangential_history) << key;
      EXPECT_EQ(a.elastic_normal, b.elastic_normal) << key;
      EXPECT_EQ(a.elastic_tangential, b.elastic_tangential) << key;
    }
    const Simulation& s = on.front();
    const Stored e = stored_energies(s);
    std::printf("%s: pairs %.6e + %.6e J, walls %.6e + %.6e J; ledger %.6e + %.6e J, friction %.4e J\n", key,
                e.pair_n, e.pair_t, e.wall_n, e.wall_t, s.energy().elastic_normal, s.energy().elastic_tangential,
                s.energy().friction);
    EXPECT_GT(e.wall_n, 0) << key;
    EXPECT_GT(e.wall_t, 0) << key;
    // The same formulas, summed in another order: round-off (a few hundred terms).
    EXPECT_NEAR(s.energy().elastic_normal / (e.pair_n + e.wall_n), 1.0, 1e-12) << key;
    EXPECT_NEAR(s.energy().elastic_tangential / (e.pair_t + e.wall_t), 1.0, 1e-12) << key;
  }
}

// A balance kept on disk (probe records of run --resume; campaign task files write the same fields, kEnergyFields):
// every field in the record's fixed order and back to the same bits.
TEST(EnergyLedger, ProbeRecordKeepsEveryFieldInItsOrder) {
  ProbeResult r;
  r.has_energy = true;
  double v = 0.1;
  for (const EnergyField& f : kEnergyFields) r.energy.*f.value = (v += 1.0) / 3.0;
  r.energy.steps = 4321;
  const std::string path = (std::filesystem::temp_directory_path() / ("crushprobe_energy_record_" + std::to_string(::getpid()))).string();
  save_probe(path, r);
  std::stringstream text;
  text << std::ifstream(path).rdbuf();
  std::string want = "\nenergy";
  for (const EnergyField& f : kEnergyFields) want += fmt::format(" {:.17g}", r.energy.*f.value);
  EXPECT_NE(text.str().find(want + " 4321\n"), std::string::npos) << text.str();
  std::vector<std::string> order;  // the order of the records written before the list
  for (const EnergyField& f : kEnergyFields) order.emplace_back(f.name);
  EXPECT_EQ(order, (std::vector<std::string>{"work", "body_work", "tangential_history", "d_elastic", "d_kinetic", "friction",
                                              "damping", "crushing"}));
  ProbeResult back;
  ASSERT_TRUE(load_probe(path, back));
  EXPECT_TRUE(back.has_energy);
  for (const EnergyField& f : kEnergyFields) EXPECT_EQ(back.energy.*f.value, r.energy.*f.value) << f.name;
  EXPECT_EQ(back.energy.steps, 4321u);
  std::filesystem::remove(path);
}
