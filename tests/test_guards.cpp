// Run-time guards (issue 15, solver/guards.hpp): each non-physical state stops run_stage with a RunFault that
// names the step, the grain and the quantity; a healthy stage is untouched by them (bit for bit); a signal
// stops a stage after the step in progress; the last good state handed over is the state of a passed check.
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <limits>

#include "solver/guards.hpp"
#include "solver/simulation.hpp"
#include "solver/specimen.hpp"

using namespace cp;

namespace {

// The tiny specimen under a light isotropic stress: every guard passes.
const Simulation& base() {
  static const Simulation s = [] {
    Simulation sim;
    SpecimenSpec spec;
    spec.preset = "tiny";
    spec.n_grains = preset_grains("tiny");
    generate_specimen(sim, spec);
    sim.init();
    Stage st = isotropic_stage(1e5, -1, 6000);
    st.max_rate = 1000;
    sim.run_stage(st);
    return sim;
  }();
  return s;
}

Stage hold(uint64_t steps, uint64_t check = 50) {
  Stage st = isotropic_stage(1e5, -1, steps);
  st.min_steps = steps;
  st.check_interval = check;
  return st;
}

// Runs a short hold on `sim` and returns the fault it raised (fails the test if none).
RunFault fault_of(Simulation sim, uint64_t steps = 200, uint64_t check = 50) {
  try {
    sim.run_stage(hold(steps, check));
  } catch (const RunFault& f) {
    return f;
  }
  ADD_FAILURE() << "no RunFault";
  return RunFault("", 0, 0, "");
}

}  // namespace

TEST(Guards, HealthyStagePassesAndGuardsChangeNothing) {
  Simulation a = base(), b = base();
  b.guard.enabled = false;
  EXPECT_NO_THROW(a.run_stage(hold(500)));
  b.run_stage(hold(500));
  ASSERT_EQ(a.p.size(), b.p.size());
  for (size_t k = 0; k < a.p.size(); ++k) ASSERT_EQ(a.p.x[k], b.p.x[k]) << "grain index " << k;
  EXPECT_EQ(a.wall_pos, b.wall_pos);
}

TEST(Guards, NonFiniteVelocityNamesTheGrain) {
  Simulation s = base();
  s.p.v[7] = Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0);
  const RunFault f = fault_of(s);
  EXPECT_EQ(f.grain, s.p.id[7]);
  EXPECT_NE(std::string(f.what()).find("grain " + std::to_string(s.p.id[7])), std::string::npos) << f.what();
  EXPECT_NE(std::string(f.what()).find("non-finite"), std::string::npos) << f.what();
  EXPECT_GT(f.step, base().step_count);
}

TEST(Guards, GrainOutsideTheBoxIsAnEscape) {
  Simulation s = base();
  // Beyond the high x wall: a wall is a half-space, so it would push the grain back within a few steps;
  // checked after the first step.
  s.p.x[3][0] = s.wall_pos[1] + 5 * s.p.r[3];
  s.mark_topology_changed();
  const RunFault f = fault_of(s, 50, 1);
  EXPECT_EQ(f.quantity, "escape") << f.what();
  EXPECT_EQ(f.grain, s.p.id[3]);
}

TEST(Guards, InterpenetratingGrainsAreACollapse) {
  Simulation s = base();
  s.p.x[5] = s.p.x[6] + Vec3(0.2 * s.p.r[6], 0, 0);  // centres closer than either radius
  s.mark_topology_changed();
  const RunFault f = fault_of(s, 50, 1);  // checked after the first step, before the grains fly apart
  EXPECT_EQ(f.quantity, "overlap") << f.what();
}

TEST(Guards, StressBeyondTheLimitIsACollapse) {
  Simulation s = base();
  s.guard.max_stress = 1e4;  // below the 1e5 Pa the specimen holds: the check itself, not a physical case
  const RunFault f = fault_of(s);
  EXPECT_EQ(f.quantity, "stress") << f.what();
}

TEST(Guards, LastGoodStateIsAPassedCheck) {
  Simulation s = base();
  s.guard.snapshot_steps = 100;
  Stage st = hold(1000);
  // A NaN injected by an observer half-way: the snapshots before it are healthy.
  const uint64_t bad_at = s.step_count + 600;
  s.observer = [&](const Simulation& cs) {
    if (cs.step_count == bad_at) const_cast<Simulation&>(cs).p.w[2] = Vec3(INFINITY, 0, 0);
  };
  try {
    s.run_stage(st);
    FAIL() << "no RunFault";
  } catch (const RunFault& f) {
    ASSERT_TRUE(f.last_good);
    EXPECT_LT(f.last_good->step_count, bad_at);
    EXPECT_GE(f.last_good->step_count + 100 + 50, bad_at);  // at most snapshot_steps + one check interval old
    for (size_t k = 0; k < f.last_good->p.size(); ++k) EXPECT_TRUE(std::isfinite(f.last_good->p.w[k][0]));
    EXPECT_EQ(f.last_good->hook, nullptr);
  }
}

TEST(Guards, InterruptStopsAfterTheStepInProgress) {
  Simulation s = base();
  const uint64_t at = s.step_count + 37;
  s.observer = [&](const Simulation& cs) {
    if (cs.step_count == at) request_interrupt(SIGTERM);
  };
  try {
    s.run_stage(hold(1000));
    FAIL() << "not interrupted";
  } catch (const Interrupted& e) {
    EXPECT_EQ(e.signal, SIGTERM);
    EXPECT_EQ(s.step_count, at);  // the step that saw the signal completed, no further one began
  }
  clear_interrupt();
  EXPECT_NO_THROW(s.run_stage(hold(100)));
}

// A servo that cannot reach its target within the stage's steps (issue 15): a must_reach stage stops the run with
// the axis, the target and the stress reached; the same stage without must_reach hands the state on as before, and
// one that ends near its target is not a fault.
TEST(Guards, ServoThatCannotReachItsTargetIsAFault) {
  Stage far = isotropic_stage(1e7, -1, 300);  // 100 x the held stress in 300 steps: out of the servo's reach
  far.check_interval = 50;
  far.must_reach = true;
  Simulation s = base();
  try {
    s.run_stage(far);
    FAIL() << "no RunFault";
  } catch (const RunFault& f) {
    EXPECT_EQ(f.quantity, "servo") << f.what();
    EXPECT_NE(std::string(f.what()).find("cannot hold 1e+07 Pa"), std::string::npos) << f.what();
    EXPECT_EQ(f.step, base().step_count + 300);
  }
  Simulation quiet = base();
  far.must_reach = false;
  EXPECT_FALSE(quiet.run_stage(far).converged);
  // Held at the stress base() was brought to: within servo_tol of the target, so no fault even if the unbalanced-force
  // criterion is not met in its steps (that outcome stays the caller's to judge, as before).
  Simulation near = base();
  Stage ok = isotropic_stage(1e5, -1, 2000);
  ok.max_rate = 1000;
  ok.must_reach = true;
  EXPECT_NO_THROW(near.run_stage(ok));
}

// A strain-controlled leg that does not reach its stop stress in its steps is the same fault.
TEST(Guards, LegShortOfItsStopStressIsAFault) {
  Simulation s = base();
  Stage leg;
  leg.name = "leg";
  leg.axis[2].mode = AxisControl::Mode::Strain;
  leg.axis[2].rate = 1.0;
  leg.stop_stress = 1e9;
  leg.max_steps = 200;
  leg.check_interval = 50;
  leg.must_reach = true;
  try {
    s.run_stage(leg);
    FAIL() << "no RunFault";
  } catch (const RunFault& f) {
    EXPECT_EQ(f.quantity, "servo") << f.what();
    EXPECT_NE(std::string(f.what()).find("stage leg did not reach sz = 1e+09 Pa in its 200 steps"), std::string::npos) << f.what();
  }
}
