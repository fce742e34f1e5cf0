// Crushing in runs: single grain between platens against the closed form, forced breaks, a small oedometric
// test, thread invariance, and the non-crushable / elastic probe models.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include <cmath>
#include <numeric>

#include "solver/crushing/criterion.hpp"
#include "solver/crushing/crushing.hpp"
#include "solver/crushing/grading.hpp"
#include "solver/crushing/split_test.hpp"
#include "test_util.hpp"

using namespace cp;

namespace {

// The tiny confined specimen (300 grains at 1 MPa), built once per process.
const Simulation& confined() {
  static const Simulation s = cp::testing::confined_specimen(300, 1e6, 7, 0.35, 2000);
  return s;
}

// sigma_lim0 = 6e8 Pa: mean strength 1.2 GPa at d = 0.2 mm, so that (model-parameters.md §1,
// p_y ~ 2.4 sigma^3/E^2) crushing starts at a few MPa; in this specimen the first events come near 1.5 MPa.
CrushParams oedometric_params() { return cp::testing::test_crush_params(6e8); }

struct OedResult {
  Simulation sim;
  std::vector<CrushEvent> events;
  uint64_t total = 0;
  double lost = 0, m0 = 0;
  size_t n0 = 0;
};

// Oedometric loading: sigma_z servo-ramped from the confinement to 10 MPa, lateral walls fixed.
OedResult oedometric(ModelMode mode, int threads, uint64_t ramp = 40000, double sigma_lim0 = 6e8, int sort_interval = 20,
                     double skin = -1, bool by_id = false, bool extend = true, Simulation::Halo halo = Simulation::Halo::Auto) {
  OedResult r{confined()};
  r.sim.halo = halo;
  r.sim.transfer_by_id = by_id;
  r.sim.extend_lists = extend;
  r.sim.prm.mode = mode;
  r.sim.prm.sort_interval = sort_interval;
  if (skin >= 0) {  // the Verlet skin (0: the automatic one); init() derives the solver's from it
    r.sim.prm.skin = skin;
    r.sim.init();
  }
  r.sim.set_threads(threads);
  CrushParams prm = oedometric_params();
  prm.sigma_lim0 = sigma_lim0;
  CrushModel cm(prm);
  r.sim.hook = &cm;
  r.m0 = solid_mass(r.sim);
  r.n0 = r.sim.p.size();
  Stage st;
  st.axis[2].mode = AxisControl::Mode::Stress;
  st.axis[2].target = 10e6;
  st.ramp_steps = ramp;
  st.min_steps = ramp;
  st.max_steps = ramp + ramp / 8;
  st.max_rate = 100;
  st.check_interval = 1000;
  r.sim.run_stage(st);
  r.sim.hook = nullptr;
  r.events = cm.events();
  r.total = cm.total_events();
  r.lost = cm.mass_lost();
  EXPECT_EQ(std::accumulate(cm.events_by_generation().begin(), cm.events_by_generation().end(), uint64_t(0)), r.total);
  return r;
}

// Two runs that must be the same run: the same events (id, step, force), then every grain's x, v and w to the bit,
// matched by id (memory order may differ), and the walls.
void expect_same_run(const OedResult& a, const OedResult& b) {
  ASSERT_EQ(a.total, b.total);
  ASSERT_EQ(a.events.size(), b.events.size());
  for (size_t e = 0; e < a.events.size(); ++e) {
    EXPECT_EQ(a.events[e].id, b.events[e].id);
    EXPECT_EQ(a.events[e].step, b.events[e].step);
    EXPECT_EQ(a.events[e].force, b.events[e].force);
  }
  ASSERT_EQ(a.sim.p.size(), b.sim.p.size());
  std::map<uint64_t, size_t> ib;
  for (size_t k = 0; k < b.sim.p.size(); ++k) ib[b.sim.p.id[k]] = k;
  size_t differ = 0;
  for (size_t k = 0; k < a.sim.p.size(); ++k) {
    const size_t j = ib.at(a.sim.p.id[k]);
    differ += a.sim.p.x[k] != b.sim.p.x[j] || a.sim.p.v[k] != b.sim.p.v[j] || a.sim.p.w[k] != b.sim.p.w[j];
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(a.sim.wall_pos, b.sim.wall_pos);
  EXPECT_EQ(a.sim.wall_force, b.sim.wall_force);
}

}  // namespace

// One grain squeezed between the z walls at constant closing speed breaks at the wall contact when the force
// reaches F_lim = pi^3 sigma^3 (3 R/(4 E'))^2, E' = E/(1-nu^2) (rigid wall). Tolerance: the check runs once per
// step, so the recorded force exceeds F_lim by at most one step's increment dF = 1.5 (F/U) v dt (Hertz
// F ~ U^{3/2}), plus round-off.
TEST(CrushRun, SingleGrainBetweenPlatensBreaksAtClosedForm) {
  const double R = 1e-4, sigma = 5e8, v = 0.01;
  Simulation sim;
  sim.p.add(0, Vec3::Zero(), R, 0);
  sim.p.strength[0] = sigma;
  sim.wall_pos = {-2 * R, 2 * R, -2 * R, 2 * R, -R, R};
  sim.init();
  sim.control[2].mode = AxisControl::Mode::Strain;
  sim.control[2].rate = 2 * v / sim.length(2);
  CrushParams prm;
  prm.sigma_lim0 = 1e9;  // unused: the strength is set
  CrushModel cm(prm);
  sim.hook = &cm;
  const Material& m = sim.materials[0];
  const double Ep = m.E() / (1 - m.nu * m.nu);
  const double Flim = CrushCriterion::limit_force(sigma, R, Ep);
  const double Ulim = std::pow(Flim / (4.0 / 3.0 * Ep * std::sqrt(R)), 2.0 / 3.0);
  const double dt = sim.dt;
  for (int k = 0; k < 200000 && cm.total_events() == 0; ++k) sim.step();
  ASSERT_EQ(cm.total_events(), 1u);
  const CrushEvent& e = cm.events()[0];
  const double dF = 1.5 * Flim / Ulim * v * dt;
  EXPECT_GE(e.force, Flim * (1 - 1e-12));
  EXPECT_LE(e.force, Flim + dF * 1.01 + 1e-12 * Flim);
  EXPECT_EQ(e.limit_force, Flim);
  EXPECT_EQ(e.generation, 0);
  // 14 fragments, inside the mother, new ids, generation 1, fresh strengths, mass accounted.
  ASSERT_EQ(sim.p.size(), 14u);
  double vol = 0;
  for (size_t k = 0; k < 14; ++k) {
    EXPECT_GE(sim.p.id[k], 1u);
    EXPECT_EQ(sim.p.gen[k], 1);
    EXPECT_GT(sim.p.strength[k], 0.0);
    EXPECT_LE((sim.p.x[k] - e.x).norm() + sim.p.r[k], R * (1 + 1e-12));
    vol += std::pow(sim.p.r[k], 3);
  }
  EXPECT_EQ(sim.next_id, 15u);
  EXPECT_NEAR(vol / std::pow(R, 3), split_pattern("14").retained_volume(), 1e-13);
  EXPECT_NEAR(solid_mass(sim) + cm.mass_lost(), e.mother_mass, 1e-13 * e.mother_mass);
  EXPECT_LT(sim.dt, dt);  // smaller grains: the time step was updated
  for (int k = 0; k < 100; ++k) sim.step();  // the fragments carry on (no NaN)
  for (size_t k = 0; k < sim.p.size(); ++k) ASSERT_TRUE(sim.p.x[k].allFinite());
}

TEST(CrushRun, WallContactsCanBeExcluded) {
  const double R = 1e-4;
  Simulation sim;
  sim.p.add(0, Vec3::Zero(), R, 0);
  sim.p.strength[0] = 1e6;  // far below the force at the first contact
  sim.wall_pos = {-2 * R, 2 * R, -2 * R, 2 * R, -0.99 * R, 0.99 * R};
  sim.init();
  CrushParams prm;
  prm.sigma_lim0 = 1e9;
  prm.walls_crush = false;
  CrushModel cm(prm);
  sim.hook = &cm;
  for (int k = 0; k < 10; ++k) sim.step();
  EXPECT_EQ(cm.total_events(), 0u);
  prm.walls_crush = true;
  CrushModel cm2(prm);
  sim.hook = &cm2;
  sim.step();
  EXPECT_EQ(cm2.total_events(), 1u);
}

TEST(CrushRun, ForcedBreaksKeepCountsAndMass) {
  for (const char* split : {"14", "57", "delete"}) {
    Simulation sim = confined();
    CrushParams prm = oedometric_params();
    prm.split = split;
    CrushModel cm(prm);
    cm.assign_strengths(sim);
    const size_t n0 = sim.p.size();
    const double m0 = solid_mass(sim);
    const uint64_t id0 = sim.next_id;
    const std::vector<uint64_t> ids{5, 77, 123, 250, 77, 99999};  // a duplicate and an unknown id
    EXPECT_EQ(cm.break_grains(sim, ids), 4u);
    const size_t nf = cm.pattern().frags.size();
    EXPECT_EQ(sim.p.size(), n0 - 4 + 4 * nf) << split;
    EXPECT_EQ(sim.next_id, id0 + 4 * nf);
    EXPECT_NEAR(solid_mass(sim) + cm.mass_lost(), m0, 1e-13 * m0) << split;
    ASSERT_EQ(cm.events().size(), 4u);
    for (size_t k = 1; k < 4; ++k) EXPECT_LT(cm.events()[k - 1].id, cm.events()[k].id);  // ascending ids
    EXPECT_TRUE(std::isnan(cm.events()[0].force));
    for (size_t k = 0; k < sim.p.size(); ++k) {
      EXPECT_GT(sim.p.strength[k], 0.0);
      if (sim.p.id[k] >= id0) EXPECT_EQ(sim.p.gen[k], 1);
    }
    // The solver continues: rebuilt lists, consistent masses, finite state.
    sim.prm.mode = ModelMode::NonCrushable;
    for (int k = 0; k < 200; ++k) sim.step();
    const State s = sim.measure();
    EXPECT_EQ(s.particles, sim.p.size());
    for (size_t k = 0; k < sim.p.size(); ++k) ASSERT_TRUE(sim.p.x[k].allFinite());
  }
}

TEST(CrushRun, OedometricLoadingCrushesAndKeepsAccounts) {
  const OedResult r = oedometric(ModelMode::Reference, 1);
  ASSERT_GT(r.total, 3u);
  EXPECT_EQ(r.events.size(), r.total);
  EXPECT_EQ(r.sim.p.size(), r.n0 + 13 * r.total);  // paper Table 2: N = N0 + 13 x events
  EXPECT_NEAR(solid_mass(r.sim) + r.lost, r.m0, 1e-13 * r.m0);
  double lost = 0;
  for (const CrushEvent& e : r.events) {
    lost += e.mass_lost;
    EXPECT_GE(e.force, e.limit_force);
  }
  EXPECT_NEAR(lost, r.lost, 1e-15 * r.m0);
  EXPECT_GT(r.sim.wall_stress(2), 2e6);
  // The grading changed: finer grains appear and the grading index grows.
  const double ig0 = grading_index(confined(), 0.0), ig = grading_index(r.sim, r.lost);
  EXPECT_GT(ig, ig0);
  const GradingCurve c0 = current_grading(confined(), 0.0), c = current_grading(r.sim, r.lost);
  EXPECT_LT(c.d_split, c0.d_split);
  const std::vector<uint64_t> g = particles_by_generation(r.sim.p);
  ASSERT_GE(g.size(), 2u);
  EXPECT_EQ(g[0], r.n0 - r.events.size() + std::count_if(r.events.begin(), r.events.end(), [](const CrushEvent& e) {
                    return e.generation > 0;
                  }));
}

TEST(CrushRun, SameEventsWithOneAndTwoThreads) {
  // Weaker grains so that events come within a short run (two threads on a loaded machine are slow).
  const OedResult a = oedometric(ModelMode::Reference, 1, 3000, 4.5e8), b = oedometric(ModelMode::Reference, 2, 3000, 4.5e8);
  ASSERT_GT(a.total, 2u);
  expect_same_run(a, b);
  for (size_t k = 0; k < a.sim.p.size(); ++k) ASSERT_EQ(a.sim.p.x[k], b.sim.p.x[k]);  // and the same memory order
}

TEST(CrushRun, NonCrushableAndElasticModelsNeverCrush) {
  for (ModelMode mode : {ModelMode::NonCrushable, ModelMode::Elastic}) {
    const OedResult r = oedometric(mode, 1, 20000);
    EXPECT_EQ(r.total, 0u) << to_string(mode);
    EXPECT_EQ(r.sim.p.size(), r.n0);
  }
}

TEST(CrushRun, CheckIntervalAndBreakCap) {
  // sigma_lim0 = 2e8: dozens of grains are over their limit at 1 MPa.
  Simulation sim = confined();
  CrushParams prm = cp::testing::test_crush_params(2e8);
  prm.check_interval = 4;
  prm.max_breaks_per_step = 3;
  CrushModel cm(prm);
  sim.hook = &cm;
  while (sim.step_count % 4 != 3) sim.step();
  EXPECT_EQ(cm.total_events(), 0u);  // no check off the interval
  // The three most overloaded grains of the check step, processed in ascending id order.
  Simulation probe = sim;
  probe.hook = nullptr;
  probe.step();
  CrushModel all(cp::testing::test_crush_params(2e8));
  all.after_step(probe);
  ASSERT_GT(all.total_events(), 3u);
  std::vector<CrushEvent> ev = all.events();
  std::sort(ev.begin(), ev.end(), [](const CrushEvent& a, const CrushEvent& b) {
    return a.force / a.limit_force > b.force / b.limit_force;
  });
  std::vector<uint64_t> top{ev[0].id, ev[1].id, ev[2].id};
  std::sort(top.begin(), top.end());
  sim.step();
  ASSERT_EQ(cm.total_events(), 3u);
  for (size_t k = 0; k < 3; ++k) EXPECT_EQ(cm.events()[k].id, top[k]);
}

// The spatial sort (every neighbour build here, never in the other run) moves grains in memory while grains
// are added by crushing; every sum is in id order, so the two runs must be bit-identical grain by grain.
TEST(CrushRun, SpatialSortChangesNothing) {
  const OedResult a = oedometric(ModelMode::Reference, 2, 20000, 6e8, 0);
  const OedResult b = oedometric(ModelMode::Reference, 2, 20000, 6e8, 1);
  ASSERT_GT(a.total, 0u);
  ASSERT_EQ(a.total, b.total);
  for (size_t e = 0; e < a.events.size(); ++e) EXPECT_EQ(a.events[e].id, b.events[e].id);
  ASSERT_EQ(a.sim.p.size(), b.sim.p.size());
  std::map<uint64_t, size_t> ib;
  for (size_t k = 0; k < b.sim.p.size(); ++k) ib[b.sim.p.id[k]] = k;
  size_t moved = 0, differ = 0;
  for (size_t k = 0; k < a.sim.p.size(); ++k) {
    const size_t j = ib.at(a.sim.p.id[k]);
    moved += j != k;
    differ += a.sim.p.x[k] != b.sim.p.x[j] || a.sim.p.w[k] != b.sim.p.w[j];
  }
  EXPECT_GT(moved, 0u) << "the sort did not reorder anything: the test tests nothing";
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(a.sim.wall_pos, b.sim.wall_pos);
  EXPECT_EQ(a.sim.wall_force, b.sim.wall_force);
}

// After grains are replaced the next neighbour build carries the histories over through the grains' places at the
// last build (by index) instead of exporting and looking them up by id: the two must give the same bits, with
// the spatial sort moving grains at every fifth build in between.
// The threads' frames (copies of their blocks and ghosts) are made again after every build, so after every
// topology change: on 2 threads with the frames throughout, the events and bits of 1 thread.
TEST(CrushRun, SameEventsWithThreadFrames) {
  const OedResult a = oedometric(ModelMode::Reference, 1, 3000, 4.5e8);
  const OedResult b = oedometric(ModelMode::Reference, 2, 3000, 4.5e8, 20, -1, false, true, Simulation::Halo::Frames);
  ASSERT_GT(a.total, 2u);
  expect_same_run(a, b);
}

TEST(CrushRun, HistoriesCarriedByIndexAreThoseCarriedById) {
  // (Both with full searches: an extended build keeps the survivors' build positions, so the builds, and the
  // sorts, come at other steps; ExtendedBuildsGiveTheBitsOfFullSearches below.)
  const OedResult a = oedometric(ModelMode::Reference, 2, 20000, 6e8, 5, -1, false, false);
  const OedResult b = oedometric(ModelMode::Reference, 2, 20000, 6e8, 5, -1, true, false);
  ASSERT_GT(a.total, 0u);
  const uint64_t before = confined().rebuilds_by_index();  // (the counts include the specimen's preparation)
  EXPECT_GT(a.sim.rebuilds_by_index() - before, a.total) << "the index map was not used after the topology changes";
  EXPECT_EQ(b.sim.rebuilds_by_index(), before);
  expect_same_run(a, b);
  for (size_t k = 0; k < a.sim.p.size(); ++k) ASSERT_EQ(a.sim.p.id[k], b.sim.p.id[k]) << "memory order differs";
}

// A build right after grains were replaced extends the last build's lists: the survivors keep theirs and their
// build positions, and only the pairs of the added grains are searched, against the last full search's cells, the
// grains added since it and each other. The lists then hold other non-contacts than a full search's, but every
// contact (the Verlet bound holds for each grain from its own build position): the same bits, on 2 threads, with
// sorts (full searches) every fifth build in one run and every 20th in the other. The skin is 6x the automatic
// one, so that most topology changes come while every grain is within half of it of its build position.
TEST(CrushRun, ExtendedBuildsGiveTheBitsOfFullSearches) {
  const double skin = 6 * oedometric(ModelMode::NonCrushable, 1, 10).sim.skin();
  for (const int sort_interval : {5, 20}) {
    const OedResult a = oedometric(ModelMode::Reference, 2, 20000, 4e8, sort_interval, skin);
    const OedResult b = oedometric(ModelMode::Reference, 2, 20000, 4e8, sort_interval, skin, false, false);
    ASSERT_GT(a.total, 0u);
    const uint64_t before = confined().extended_builds();
    EXPECT_GE(a.sim.extended_builds() - before, 3u) << "few builds were extended: the test tests little";
    EXPECT_EQ(b.sim.extended_builds(), before);
    expect_same_run(a, b);
    std::printf("sort every %d builds: %llu events, %llu of %llu builds extended\n", sort_interval, (unsigned long long)a.total,
                (unsigned long long)(a.sim.extended_builds() - before), (unsigned long long)(a.sim.rebuilds() - confined().rebuilds()));
  }
}

// Between a replacement and the next build (a checkpoint written then), the histories exported from the kept
// lists are those the by-id path would have imported: every listed history but the removed grains'.
TEST(CrushRun, HistoriesExportedBeforeTheNextBuildLeaveOutTheRemovedGrains) {
  Simulation a = confined(), b = confined();
  b.transfer_by_id = true;
  for (Simulation* s : {&a, &b}) s->step();
  const std::vector<Simulation::PairHistory> before = a.export_pair_histories();
  ASSERT_GT(before.size(), 10u);
  const std::vector<uint64_t> dead{before[3].id_lo, before[7].id_hi};  // two grains with histories
  Particles none;
  a.replace_particles(dead, none);
  b.replace_particles(dead, none);
  const std::vector<Simulation::PairHistory> ha = a.export_pair_histories(), hb = b.export_pair_histories();
  ASSERT_EQ(ha.size(), hb.size());
  size_t kept = 0;
  for (const Simulation::PairHistory& h : before)
    kept += std::find(dead.begin(), dead.end(), h.id_lo) == dead.end() && std::find(dead.begin(), dead.end(), h.id_hi) == dead.end();
  EXPECT_EQ(ha.size(), kept);
  EXPECT_LT(ha.size(), before.size());
  for (size_t k = 0; k < ha.size(); ++k) {
    EXPECT_EQ(ha[k].id_lo, hb[k].id_lo);
    EXPECT_EQ(ha[k].id_hi, hb[k].id_hi);
    EXPECT_EQ(ha[k].shear, hb[k].shear);
  }
}

// The Verlet skin decides only which non-contacts the neighbour list also holds and when it is rebuilt: a pair in
// contact is in the list whatever the skin, a listed non-contact adds exact zeros, and every sum is in id order.
// So a skin 6x the automatic one (fewer rebuilds, more listed pairs) must give the same bits while grains break.
TEST(CrushRun, VerletSkinChangesNothing) {
  const OedResult a = oedometric(ModelMode::Reference, 1, 20000, 6e8, 20, 0);
  const double auto_skin = a.sim.skin();
  const OedResult b = oedometric(ModelMode::Reference, 1, 20000, 6e8, 20, 6 * auto_skin);
  ASSERT_GT(a.total, 0u);
  EXPECT_EQ(b.sim.skin(), 6 * auto_skin);
  EXPECT_LT(b.sim.rebuilds(), a.sim.rebuilds()) << "the larger skin did not save a rebuild: the test tests nothing";
  EXPECT_GT(b.sim.neighbour_pairs(), a.sim.neighbour_pairs());
  expect_same_run(a, b);
  std::printf("skin %.3e m: %llu rebuilds, %zu listed pairs; skin %.3e m: %llu rebuilds, %zu listed pairs; %llu events\n", auto_skin,
              (unsigned long long)a.sim.rebuilds(), a.sim.neighbour_pairs(), b.sim.skin(), (unsigned long long)b.sim.rebuilds(),
              b.sim.neighbour_pairs(), (unsigned long long)a.total);
}

// The 57-ball avalanches (issue 11): a fragment tangent to the mother at a contact inherits that contact's
// overlap delta with a smaller r'. The neighbour's criterion ratio F/F_lim goes as delta^1.5 r'^-1.5 (Hertz
// F = 4/3 E* sqrt(r') delta^1.5, eq 3; F_lim ~ r'^2, eqs 1 + 5), so with the 14-ball split's axis sphere
// (r1 = sqrt2 - 1, tangent at the contact point for the global orientation) it grows by
// (r'_before / r'_after)^1.5 = ((1 + r1) / (2 r1))^1.5 = 2.2304, to round-off. Deleting the grain only removes
// forces: no other grain's ratio can grow.
TEST(SplitBranching, InheritedOverlapRaisesTheNeighboursRatioAsTheClosedForm) {
  const double R = 1e-4, delta = 1e-7;
  Simulation sim;
  sim.p.add(0, Vec3::Zero(), R, 0);
  sim.p.add(1, Vec3(2 * R - delta, 0, 0), R, 0);
  sim.p.strength[0] = 5e8;
  sim.p.strength[1] = 1e9;  // the neighbour: stronger, so that it is not the one of largest ratio
  sim.wall_pos = {-10 * R, 12 * R, -10 * R, 10 * R, -10 * R, 10 * R};
  sim.init();
  sim.compute_forces();
  CrushParams prm;
  prm.orientation = SplitOrientation::Global;
  const double r1 = std::sqrt(2.0) - 1, gain = std::pow((1 + r1) / (2 * r1), 1.5);
  const std::vector<CrushModel::Worst> w0 = CrushModel(prm).worst_contacts(sim, false);
  ASSERT_GT(w0[0].ratio, w0[1].ratio);
  for (const char* split : {"14", "57", "delete"}) {
    prm.split = split;
    const std::vector<SplitBranching> b = split_branching(sim, CrushModel(prm), 1);
    ASSERT_EQ(b.size(), 1u);
    EXPECT_EQ(b[0].id, 0u);
    EXPECT_EQ(b[0].ratio_before, w0[0].ratio);
    if (std::string(split) == "delete") {
      EXPECT_EQ(b[0].max_ratio_others, 0.0);
    } else {
      EXPECT_NEAR(b[0].max_ratio_others / w0[1].ratio, gain, 1e-9 * gain) << split;  // round-off
    }
  }
  // An inset larger than the overlap leaves the fragments clear of the neighbour: its only contact is gone.
  prm.split = "14";
  prm.fragment_inset = 2 * delta / R;
  EXPECT_EQ(split_branching(sim, CrushModel(prm), 1).at(0).max_ratio_others, 0.0);
  EXPECT_EQ(sim.p.size(), 2u);  // the state is not changed
}

// fragment_inset: fragments scaled by 1 - inset about the mother's centre, mass lost 1 - retained (1 - inset)^3.
TEST(CrushRun, FragmentInsetKeepsAGapAndAccountsTheMass) {
  for (const char* split : {"14", "57"}) {
    Simulation sim = confined();
    CrushParams prm = oedometric_params();
    prm.split = split;
    prm.fragment_inset = 0.1;
    CrushModel cm(prm);
    cm.assign_strengths(sim);
    const size_t k = 42;
    const Vec3 xm = sim.p.x[k];
    const double R = sim.p.r[k], m0 = solid_mass(sim), mk = sim.true_mass(k);
    const uint64_t id0 = sim.next_id;
    ASSERT_EQ(cm.break_grains(sim, {sim.p.id[k]}), 1u);
    double far = 0, vol = 0;
    for (size_t q = 0; q < sim.p.size(); ++q)
      if (sim.p.id[q] >= id0) far = std::max(far, (sim.p.x[q] - xm).norm() + sim.p.r[q]), vol += std::pow(sim.p.r[q], 3);
    const double keep = split_pattern(split).retained_volume() * std::pow(0.9, 3);
    EXPECT_NEAR(far, 0.9 * R, 1e-12 * R) << split;  // the outermost fragments: tangent to the shrunk sphere
    EXPECT_NEAR(vol / std::pow(R, 3), keep, 1e-12) << split;
    EXPECT_NEAR(cm.mass_lost(), mk * (1 - keep), 1e-12 * mk) << split;
    EXPECT_NEAR(solid_mass(sim) + cm.mass_lost(), m0, 1e-13 * m0) << split;
  }
  CrushParams bad;
  bad.fragment_inset = 0.5;
  EXPECT_THROW(bad.validate(), InputError);
}

// On a packing: deleting a grain never makes another fail (forces only go away); the 14- and 57-ball splits
// keep the neighbours' overlaps (counts reported by `crushprobe proximity --split-test`, not asserted here).
TEST(SplitBranching, DeletionNeverOverloadsAndTheHoldOnlyAddsFailures) {
  Simulation sim = confined();
  CrushParams prm = oedometric_params();
  CrushModel cm(prm);
  cm.assign_strengths(sim);
  sim.compute_forces();
  prm.split = "delete";
  for (const SplitBranching& b : split_branching(sim, CrushModel(prm), 20)) {
    EXPECT_EQ(b.others_failing, 0u);
    EXPECT_EQ(b.fragments_failing, 0u);
  }
  prm.split = "14";
  const std::vector<SplitBranching> st = split_branching(sim, CrushModel(prm), 5);
  const std::vector<SplitBranching> dy = split_branching(sim, CrushModel(prm), 5, 50);
  ASSERT_EQ(st.size(), 5u);
  ASSERT_EQ(dy.size(), 5u);
  for (size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(st[k].id, dy[k].id);
    EXPECT_EQ(st[k].others_failing, dy[k].others_failing);  // the static part is the same
    EXPECT_GE(dy[k].others_failing_window, dy[k].others_failing);  // the hold's first scan is the static one
  }
}

// The step hook's one-pass test (failing_contacts: each pair's normal force once, split among threads) finds
// exactly the grains, contacts and values of worst_contacts(sim, true), on 1 and 2 threads, with and without the
// wall contacts; weak grains so that many contacts fail at 1 MPa. Exact equality: the same expressions.
TEST(CrushModel, FailingContactsAreTheWorstContactsThatFail) {
  for (bool walls : {true, false})
    for (int threads : {1, 2}) {
      Simulation sim = confined();
      sim.set_threads(threads);
      sim.compute_forces();
      CrushParams prm = oedometric_params();
      prm.sigma_lim0 = 2e8;
      prm.walls_crush = walls;
      const CrushModel cm(prm);
      cm.assign_strengths(sim);
      const std::vector<CrushModel::Worst> dense = cm.worst_contacts(sim, true);
      const auto sparse = cm.failing_contacts(sim);
      std::vector<std::pair<size_t, CrushModel::Worst>> want;
      for (size_t k = 0; k < dense.size(); ++k)
        if (dense[k].ratio > 0) want.push_back({k, dense[k]});
      ASSERT_GT(want.size(), 10u) << "too few failing grains for the test to mean anything";
      ASSERT_EQ(sparse.size(), want.size()) << "walls " << walls << ", threads " << threads;
      for (size_t e = 0; e < want.size(); ++e) {
        EXPECT_EQ(sparse[e].first, want[e].first);
        EXPECT_EQ(sparse[e].second.ratio, want[e].second.ratio);
        EXPECT_EQ(sparse[e].second.force, want[e].second.force);
        EXPECT_EQ(sparse[e].second.limit, want[e].second.limit);
      }
    }
}
