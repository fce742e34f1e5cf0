// The oedometric path (paper §4.2): lateral walls fixed, sigma_z loaded to each point, checkpoint at each
// point, Table-2 bookkeeping (N = N0 + 13 events for the 14-ball split).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <cstdio>

#include "probes/paths.hpp"
#include "app/job_file.hpp"
#include "solver/io/checkpoint.hpp"
#include "tests/test_util.hpp"

using namespace cp;

TEST(Oedometer, PathReachesPointsWithFixedLateralWallsAndCrushes) {
  Simulation sim = cp::testing::confined_specimen(300, 1e6, 41);
  JobConfig c = parse_job_file(std::string("[job]\nkind = \"oedometer\"\n[crushing]\nsigma_lim0 = 6e8\n") + cp::testing::kTestCrushKeys +
                                 "[oedometer]\npoints = [4e6, 2e6]\nrate = 50.0\n", "t.toml");
  CrushModel crush(c.crushing.params);
  sim.hook = &crush;
  const double Lx = sim.length(0), Ly = sim.length(1);
  const auto dir = std::filesystem::temp_directory_path() / "crushprobe_test_paths";
  std::filesystem::create_directories(dir);
  ResultsTable path;
  const auto pts = run_oedometer(sim, &crush, c.oedo, c.crushing.grading, dir.string(), {}, &path);
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(sim.length(0), Lx);  // oedometric: lateral walls never move
  EXPECT_EQ(sim.length(1), Ly);
  EXPECT_NEAR(pts[0].row.sz / 4e6, 1.0, 0.02);  // servo hold within the default stress tolerance (1 %) + margin
  EXPECT_NEAR(pts[1].row.sz / 2e6, 1.0, 0.02);
  EXPECT_GT(pts[0].row.events, 0u);
  EXPECT_EQ(pts[0].row.n, pts[0].row.n0 + 13 * pts[0].row.events);  // 1 -> 14 split
  EXPECT_GT(pts[0].row.sx / pts[0].row.sz, 0.2);                       // K0 of a granular packing
  EXPECT_LT(pts[0].row.sx / pts[0].row.sz, 1.0);
  EXPECT_GT(pts[1].row.sx / pts[1].row.sz, pts[0].row.sx / pts[0].row.sz);  // unloading raises K0 (Table 2: C > A)
  // The checkpoint at A carries the crushing counters.
  const auto saved = read_checkpoint_extra(pts[0].checkpoint, "crushing");
  CrushModel back(c.crushing.params);
  back.restore(saved);
  EXPECT_EQ(back.total_events(), pts[0].row.events);
  EXPECT_FALSE(path.cols.empty());
  // The GSD at each point: 200 rows, passing monotone from the fines to 1 at d_max, above the retained grains'
  // own curve by the lost mass (placed below the smallest fragment).
  std::ifstream gsd((dir / "gsd_A.csv").string());
  ASSERT_TRUE(gsd.good());
  std::string line;
  std::vector<std::array<double, 4>> rows;
  while (std::getline(gsd, line))
    if (!line.empty() && line[0] != '#' && line[0] != 'd') {
      std::array<double, 4> v{};
      std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3]);
      rows.push_back(v);
    }
  ASSERT_EQ(rows.size(), 200u);
  for (size_t k = 1; k < rows.size(); ++k) {
    EXPECT_GE(rows[k][1], rows[k - 1][1]);
    EXPECT_GE(rows[k][1] + 1e-12, rows[k][2]);  // lost mass only adds fines
  }
  EXPECT_NEAR(rows.back()[1], 1.0, 1e-12);
  EXPECT_GT(rows.front()[1], 0.0);  // the lost mass reaches the finest sizes
  std::filesystem::remove_all(dir);
}

// Exact stops (issue 10): a leg stops within one step of its target and the hold neither unloads below it (a
// loading leg) nor reloads above it (an unloading leg). Bound 5e-4 of the target: the servo hold's stress
// tolerance; the old check every few hundred steps overshot by 0.9-3.7 %.
TEST(Oedometer, LegsStopExactlyAndHoldsKeepTheStressReached) {
  Simulation sim = cp::testing::confined_specimen(300, 1e6, 44);
  JobConfig c = parse_job_file("[job]\nkind = \"oedometer\"\n[oedometer]\npoints = [4e6, 2e6]\nrate = 50.0\n", "t.toml");
  const auto dir = std::filesystem::temp_directory_path() / "crushprobe_test_paths_exact";
  std::filesystem::create_directories(dir);
  const auto pts = run_oedometer(sim, nullptr, c.oedo, c.crushing.grading, dir.string(), {}, nullptr);
  ASSERT_EQ(pts.size(), 2u);
  for (const auto& p : pts) {
    EXPECT_LE(p.overshoot, 5e-4) << p.name;
    EXPECT_TRUE(p.hold_converged) << p.name;
    EXPECT_NEAR(p.row.sz / p.target, 1.0, c.oedo.hold_stress_tol) << p.name;
  }
  EXPECT_GE(pts[0].hold_low, 4e6 * (1 - 5e-4));  // loading: never unloaded below A
  EXPECT_LE(pts[1].hold_high, 2e6 * (1 + 5e-4)); // unloading: never reloaded above the point
  std::filesystem::remove_all(dir);
}

// The one confinement procedure approaches the pressure from below: no step's wall stress exceeds it by more
// than 5e-4 (it overshot by 0.26 % when the compaction servo aimed at the pressure itself).
TEST(Confinement, ArrivesWithoutOvershoot) {
  Simulation sim;
  SpecimenSpec spec;
  spec.n_grains = 300;
  spec.seed = 45;
  generate_specimen(sim, spec);
  sim.init();
  ConfinementSpec cs;
  const ConfinementResult r = confine(sim, cs);
  EXPECT_TRUE(r.hold.converged) << r.hold.reason;
  EXPECT_LE(r.overshoot, 5e-4);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(sim.wall_stress(a) / cs.pressure, 1.0, cs.stress_tol);
}

// A crushing runaway stops the path with a diagnosis instead of running on (a mid trial once grew to 2 million
// grains): here weak grains and a low avalanche factor make the first leg exceed 1.2 N0.
TEST(Oedometer, AvalancheStopsThePathWithADiagnosis) {
  Simulation sim = cp::testing::confined_specimen(300, 1e6, 46);
  JobConfig c = parse_job_file("[job]\nkind = \"oedometer\"\n[crushing]\nsigma_lim0 = 3e8\nmin_diameter = 0.0\n[oedometer]\npoints = [20e6, 30e6]\n"
                             "rate = 50.0\navalanche_factor = 1.2\n", "t.toml");
  CrushModel crush(c.crushing.params);
  sim.hook = &crush;
  const auto dir = std::filesystem::temp_directory_path() / "crushprobe_test_paths_avalanche";
  std::filesystem::create_directories(dir);
  const auto pts = run_oedometer(sim, &crush, c.oedo, c.crushing.grading, dir.string(), {}, nullptr);
  ASSERT_EQ(pts.size(), 1u);  // stopped on the way to the first point
  EXPECT_NE(pts[0].failed.find("avalanche"), std::string::npos) << pts[0].failed;
  EXPECT_LE(sim.p.size(), 360u + 14 * 300u);  // stopped at the first check past 1.2 N0 (one check's breaks on top)
  std::filesystem::remove_all(dir);
}

// A progress interval beyond the path's length must not switch off the stop-stress and hold checks
// (it did: the leg ran on to 900 MPa).
TEST(Oedometer, HugeProgressIntervalStillStopsAtThePoint) {
  Simulation sim = cp::testing::confined_specimen(300, 1e6, 42);
  JobConfig c = parse_job_file("[job]\nkind = \"oedometer\"\nprogress_interval = 1000000000\n[oedometer]\npoints = [3e6]\nrate = 50.0\n",
                             "t.toml");
  ASSERT_EQ(c.stage_check_interval(), JobConfig::kMaxStageCheck);
  const auto dir = std::filesystem::temp_directory_path() / "crushprobe_test_paths_huge";
  std::filesystem::create_directories(dir);
  const auto pts = run_oedometer(sim, nullptr, c.oedo, c.crushing.grading, dir.string(), {}, nullptr);
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_NEAR(pts[0].row.sz / 3e6, 1.0, 0.02);  // servo hold within the default stress tolerance (1 %) + margin
  std::filesystem::remove_all(dir);
}

// Paper §5 (Fig. 16a): a radial path holds eta = q/p and ends at p_stop (servo tolerance 1 % per axis).
TEST(RadialPath, HoldsEtaAndStopsAtMeanStress) {
  Simulation sim = cp::testing::confined_specimen(300, 1e6, 42);
  RadialPathSpec rp;
  rp.eta = 0.75;
  rp.p_stop = 1.6e6;
  rp.dp_fraction = 0.1;
  const RadialPathResult r = run_radial_path(sim, nullptr, rp);
  EXPECT_TRUE(r.reached) << r.reason;
  EXPECT_EQ(r.reason, "p reached");
  EXPECT_NEAR(r.p, 1.6e6, 0.01 * 1.6e6);
  EXPECT_NEAR(r.q / r.p, 0.75, 0.02);  // 1 % on each axis stress -> at most ~0.02 on q/p at eta 0.75
  const State s = sim.measure();
  EXPECT_NEAR(s.stress[0], s.stress[1], 0.02 * s.stress[0]);  // lateral walls equal (axisymmetric)
  EXPECT_GE(r.increments, 5u);  // ln(1.6) / ln(1.1) = 4.9 increments
  EXPECT_LE(r.overshoot, 5e-4);  // servo ramps arrive from below (exact stops, issue 10)
}

// With crushing, the path stops at the first increment whose grading index reaches ig_stop (Table 4 levels).
TEST(RadialPath, StopsAtGradingIndexWithCrushing) {
  Simulation sim = cp::testing::confined_specimen(300, 1e6, 43);
  const double ig0 = grading_index(sim, 0.0);
  CrushParams cpm = cp::testing::test_crush_params(5e8);  // first breaks near 1.3-1.5 MPa in this specimen
  CrushModel crush(cpm);
  sim.hook = &crush;
  RadialPathSpec rp;
  rp.eta = 0.0;
  rp.ig_stop = ig0 + 2e-3;
  rp.p_stop = 20e6;  // cap: must not be the reason
  rp.dp_fraction = 0.1;
  const RadialPathResult r = run_radial_path(sim, &crush, rp);
  EXPECT_EQ(r.reason, "I_G reached");
  EXPECT_GE(r.grading_index, rp.ig_stop);
  EXPECT_GT(crush.total_events(), 0u);
  EXPECT_LT(r.p, rp.p_stop);
  EXPECT_NEAR(r.q / r.p, 0.0, 0.02);
  RadialPathSpec bad = rp;
  bad.ig_stop = 0;
  bad.p_stop = 0;
  EXPECT_THROW(run_radial_path(sim, &crush, bad), InputError);
}

// A path killed after the increment that met its stop, and gone on with from that increment's end (a campaign's
// partial checkpoint), ends as the run that was not killed: no further increment, only the final hold at that
// increment's targets, bit for bit. (Before resume_target_p a resumed path ran one increment more: the stored
// Table-4 state C0 of 16 Dec, I_G 0.851 instead of 0.829.) A path resumed before its stop goes on to the same end.
TEST(RadialPath, ResumedAfterAnyIncrementEndsAsTheUninterruptedPath) {
  const Simulation start = cp::testing::confined_specimen(300, 1e6, 43);
  const CrushParams cpm = cp::testing::test_crush_params(1e9);  // stronger: a few increments before the stop
  RadialPathSpec rp;
  rp.eta = 0.0;
  rp.ig_stop = grading_index(start, 0.0) + 1e-2;
  rp.p_stop = 20e6;
  rp.dp_fraction = 0.05;
  rp.quiet_steps = 2000;
  rp.max_hold_steps = 8000;
  // The uninterrupted path; after every increment the state is kept, as a partial checkpoint keeps it.
  Simulation a = start;
  CrushModel ca(cpm);
  a.hook = &ca;
  struct Snap {
    Simulation sim;
    CrushModel crush;
    double target_p;
  };
  std::vector<Snap> snaps;
  const RadialPathResult ra = run_radial_path(a, &ca, rp, {}, [&](const RadialPathResult& r) { snaps.push_back({a, ca, r.target_p}); });
  ASSERT_EQ(ra.reason, "I_G reached");
  ASSERT_GE(snaps.size(), 2u) << "p " << ra.p << ", I_G " << ra.grading_index << " for " << rp.ig_stop << ", " << ca.total_events() << " events";
  ASSERT_GT(ca.total_events(), 0u);
  for (size_t k : {snaps.size() - 1, snaps.size() - 2}) {  // after the stop's increment, and after the one before
    Snap s = snaps[k];
    s.sim.hook = &s.crush;
    RadialPathSpec rs = rp;
    rs.resume_target_p = s.target_p;
    const RadialPathResult rb = run_radial_path(s.sim, &s.crush, rs);
    EXPECT_EQ(rb.reason, "I_G reached");
    EXPECT_EQ(rb.increments, snaps.size() - 1 - k) << "resumed after increment " << k + 1;
    EXPECT_EQ(rb.target_p, ra.target_p);
    EXPECT_EQ(rb.grading_index, ra.grading_index);
    ASSERT_EQ(s.sim.p.size(), a.p.size());
    for (size_t g = 0; g < a.p.size(); ++g)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(s.sim.p.x[g][c], a.p.x[g][c]) << "resumed after increment " << k + 1 << ", grain " << g;
    for (int w = 0; w < 6; ++w) EXPECT_EQ(s.sim.wall_pos[w], a.wall_pos[w]);
  }
}
