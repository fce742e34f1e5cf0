// run_stage(): a Stage (axis controls, ramp, completion criteria) run to completion.
#include "solver/simulation.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>

namespace cp {

StageResult Simulation::run_stage(const Stage& st, const std::function<void(const Simulation&, const State&)>& on_check,
                                  StageProgress* progress) {
  // A continued stage (progress->steps > 0) takes what the stage had built up from the record; the walls, their
  // controls (the tapered rate of an exact stop included) and the counters are the state's own.
  const bool continued = progress && progress->steps > 0;
  StageResult r = continued ? progress->result : StageResult{};
  std::array<double, 3> start{}, L0{};
  uint64_t events_seen = 0;
  if (continued) {
    start = progress->start, L0 = progress->length0, events_seen = progress->events_seen;
  } else {
    for (int a = 0; a < 3; ++a) start[a] = st.axis[a].start >= 0 ? st.axis[a].start : wall_stress(a);
    for (int a = 0; a < 3; ++a) L0[a] = length(a);
    for (int a = 0; a < 3; ++a) r.peak_stress[a] = r.low_stress[a] = wall_stress(a);
    events_seen = hook ? hook->event_count() : 0;
  }
  friction_override = st.friction_override;
  max_rate_override = st.max_rate;
  if (!continued) control = st.axis;
  const uint64_t check = std::max<uint64_t>(1, st.check_interval);
  const bool energy_started0 = energy_started_;
  const EnergyTotals energy0 = energy_;
  auto energy_of_stage = [&] {
    r.has_energy = energy_on_ && energy_started_;
    if (r.has_energy) r.energy = energy_balance(energy_started0 ? energy0 : energy_start_, energy_);
  };
  // Guards (solver/guards.hpp): the state is checked at every completion check; the last state that passed is
  // copied at most every guard.snapshot_steps steps, so that a fault can hand it over.
  std::shared_ptr<Simulation> good;
  std::vector<double> good_hook;
  uint64_t good_step = 0;
  auto guard_check = [&](const State& s) {
    try {
      check_physical(*this, s);
    } catch (RunFault& f) {
      f.last_good = good;
      f.last_good_hook = good_hook;
      throw;
    }
    if (guard.snapshot_steps == 0 || (good && step_count < good_step + guard.snapshot_steps)) return;
    if (!good) good = std::make_shared<Simulation>();
    *good = *this;
    good->hook = nullptr;
    good->observer = nullptr;
    good_hook = hook ? hook->saved_state() : std::vector<double>{};
    good_step = step_count;
  };
  // After a check that does not end the stage: the record, then the caller's after_check (a periodic checkpoint).
  auto record_check = [&](uint64_t done) {
    if (!progress) return;
    progress->steps = done;
    progress->start = start, progress->length0 = L0, progress->events_seen = events_seen;
    progress->result = r;
    if (progress->after_check) progress->after_check(*progress);
  };
  for (uint64_t k = continued ? progress->steps : 0; k < st.max_steps; ++k) {
    if (const int sig = interrupt_requested())
      throw Interrupted(fmt::format("interrupted by signal {} at step {} (stage {}, step {} of it)", sig, step_count, st.name, k), sig);
    const double lam = st.ramp_steps > 0 ? std::min(1.0, double(k + 1) / double(st.ramp_steps)) : 1.0;
    for (int a = 0; a < 3; ++a)
      if (st.axis[a].mode == AxisControl::Mode::Stress) control[a].target = start[a] + lam * (st.axis[a].target - start[a]);
    step();
    ++r.steps;
    for (int a = 0; a < 3; ++a) {
      const double sa = wall_stress(a);
      r.peak_stress[a] = std::max(r.peak_stress[a], sa);
      r.low_stress[a] = std::min(r.low_stress[a], sa);
    }
    if (st.stop_stress > 0) {  // exact stop: tested every step (three wall forces, no measure())
      const double rate = st.axis[st.stop_axis].rate, sv = wall_stress(st.stop_axis);
      const double togo = (rate >= 0 ? st.stop_stress - sv : sv - st.stop_stress) / st.stop_stress;
      if (togo <= 0) {
        r.converged = true;
        r.reason = "stop stress reached";
        r.stop_value = sv;
        const State m = measure();
        guard_check(m);
        if (on_check) on_check(*this, m);
        break;
      }
      if (st.stop_band > 0 && st.axis[st.stop_axis].mode == AxisControl::Mode::Strain)
        control[st.stop_axis].rate = rate * std::clamp(togo / st.stop_band, st.stop_min_rate, 1.0);
    }
    if ((k + 1) % check != 0) continue;
    if (st.max_particles > 0 && p.size() > st.max_particles) {
      r.reason = fmt::format("avalanche: {} particles exceed the stage's limit of {}", p.size(), st.max_particles);
      r.avalanche = true;
      break;
    }
    const State s = measure();
    guard_check(s);
    if (on_check) on_check(*this, s);
    if (hook && hook->event_count() != events_seen) {
      events_seen = hook->event_count();
      r.last_event_step = k + 1;
    }
    if (st.stop_stress > 0 || k + 1 < st.min_steps || lam < 1.0 ||
        (st.quiet_steps > 0 && k + 1 - r.last_event_step < st.quiet_steps)) {
      record_check(k + 1);
      continue;
    }
    bool ok = s.ufr < st.ufr_tol;
    bool strain_done = st.strain_target <= 0;
    for (int a = 0; a < 3; ++a) {
      if (st.axis[a].mode == AxisControl::Mode::Stress) {
        const double t = st.axis[a].target;
        const double scale = std::max(std::abs(t), 1e-3 * std::max(1.0, std::abs(s.mean_stress())));
        ok = ok && std::abs(s.stress[a] - t) / scale < st.stress_tol;
      } else if (st.axis[a].mode == AxisControl::Mode::Strain && st.strain_target > 0) {
        if (std::abs((L0[a] - length(a)) / L0[a]) >= st.strain_target) strain_done = true;
      }
    }
    if (st.strain_target > 0 && strain_done) {
      r.converged = true;
      r.reason = "strain target reached";
      break;
    }
    if (st.strain_target <= 0 && ok) {
      r.converged = true;
      r.reason = st.quiet_steps > 0 ? "stress, unbalanced-force and quiescence criteria met" : "stress and unbalanced-force criteria met";
      break;
    }
    record_check(k + 1);
  }
  if (!r.converged && r.reason.empty()) {
    r.reason = "max_steps reached";
    if (st.must_reach && guard.enabled) {  // a servo or leg that cannot reach its target stops the run (issue 15)
      std::string why;
      if (st.stop_stress > 0)
        why = fmt::format("stage {} did not reach s{} = {:.4g} Pa in its {} steps (s{} = {:.4g} Pa)", st.name, "xyz"[st.stop_axis],
                          st.stop_stress, st.max_steps, "xyz"[st.stop_axis], wall_stress(st.stop_axis));
      for (int a = 0; a < 3 && why.empty(); ++a) {
        if (st.axis[a].mode != AxisControl::Mode::Stress) continue;
        const double t = st.axis[a].target, sa = wall_stress(a);
        const double scale = std::max(std::abs(t), 1e-3 * std::abs(sa));
        const double err = std::abs(sa - t) / std::max(scale, 1e-300);
        if (err > guard.servo_tol)
          why = fmt::format("the servo of s{} cannot hold {:.4g} Pa: {:.4g} Pa after the {} steps of stage {} (error {:.1f} %, limit {:.0f} %)",
                            "xyz"[a], t, sa, st.max_steps, st.name, 100 * err, 100 * guard.servo_tol);
      }
      if (!why.empty()) {
        RunFault f(fmt::format("servo failure at step {} (t = {:.6e} s): {}", step_count, time, why), step_count, UINT64_MAX, "servo");
        f.last_good = good;
        f.last_good_hook = good_hook;
        for (int a = 0; a < 3; ++a) control[a] = AxisControl{};
        wall_vel.fill(0);
        throw f;
      }
    }
  }
  if (progress) progress->steps = 0;  // the stage is over: a record of it no longer continues anything
  friction_override = -1;
  max_rate_override = -1;
  for (int a = 0; a < 3; ++a) control[a] = AxisControl{};  // walls stop between stages
  wall_vel.fill(0);
  energy_of_stage();
  return r;
}

}  // namespace cp
