#include "probes/probe.hpp"

#include "probes/deviatoric.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <optional>

namespace cp {

double ProbeResult::alpha_strain_rendulic() const { return Rendulic::of(dstrain).angle_deg(); }
double ProbeResult::alpha_strain_xz() const { return angle_deg(dstrain[2], 0.5 * (dstrain[0] + dstrain[1])); }

double probe_magnitude(const ProbeSpec& p, const State& s) {
  double mag = p.magnitude;
  if (p.magnitude_of == "p") mag *= s.mean_stress();
  else if (p.magnitude_of == "sigma1") mag *= std::max({s.stress[0], s.stress[1], s.stress[2]});
  else if (p.magnitude_of != "absolute") throw InputError("probe.magnitude_of must be absolute, p or sigma1");
  return mag;
}

std::array<double, 3> probe_increment(const ProbeSpec& p, const State& s) {
  const double mag = probe_magnitude(p, s);
  const double a = p.alpha_deg * kPi / 180.0;
  double dsx, dsz;
  if (p.convention == "rendulic") {
    // eq 8-9: |ds| = sqrt(dsr^2 + dsz^2), dsr = sqrt(2) dsx = sqrt(2) dsy
    return Rendulic{mag * std::cos(a), mag * std::sin(a)}.xyz();
  } else if (p.convention == "deviatoric") {
    const std::array<double, 3> u = Deviatoric::unit(p.alpha_deg);  // sums to zero: p stays
    return {mag * u[0], mag * u[1], mag * u[2]};
  } else if (p.convention == "vector") {
    const double n = std::sqrt(p.direction[0] * p.direction[0] + p.direction[1] * p.direction[1] + p.direction[2] * p.direction[2]);
    if (!(n > 0) || !std::isfinite(n)) throw InputError("probe.direction must be a finite nonzero vector");
    return {mag * p.direction[0] / n, mag * p.direction[1] / n, mag * p.direction[2] / n};
  } else if (p.convention == "xz") {
    // alpha = atan(dsz/dsx) with the same norm |ds| = sqrt(2 dsx^2 + dsz^2)
    const double c = std::cos(a), sn = std::sin(a);
    const double k = mag / std::sqrt(2 * c * c + sn * sn);
    dsx = k * c;
    dsz = k * sn;
  } else {
    throw InputError("probe.convention must be rendulic, xz, deviatoric or vector");
  }
  return {dsx, dsx, dsz};
}

void drive_stress_path(Simulation& sim, const ProbeSpec& spec, const std::array<double, 3>& from,
                       const std::array<double, 3>& to, double dnorm, ProbeResult& r) {
  const uint64_t step0 = sim.step_count;
  std::array<double, 3> L0;
  for (int a = 0; a < 3; ++a) L0[a] = sim.length(a);
  // Stage 1: ramp the three wall stresses from `from` to `to` (servo on all axes).
  Stage ramp;
  ramp.name = "ramp";
  for (int a = 0; a < 3; ++a) {
    ramp.axis[a].mode = AxisControl::Mode::Stress;
    ramp.axis[a].start = from[a];
    ramp.axis[a].target = to[a];
  }
  ramp.ramp_steps = spec.ramp_steps;
  ramp.min_steps = ramp.max_steps = spec.ramp_steps;
  ramp.check_interval = std::max<uint64_t>(1, spec.check_interval / 5);
  const uint64_t ev0 = sim.hook ? sim.hook->event_count() : 0;
  const size_t n0 = sim.p.size();
  using clock = std::chrono::steady_clock;
  auto last_beat = clock::now();
  auto track = [&](const Simulation& s, const State& m) {
    if (spec.heartbeat_s > 0 && std::chrono::duration<double>(clock::now() - last_beat).count() >= spec.heartbeat_s) {
      last_beat = clock::now();
      double err = 0;
      for (int a = 0; a < 3; ++a) err = std::max(err, std::abs(m.stress[a] - s.control[a].target) / dnorm);
      fmt::print(stderr, "[probe {:.2f} deg {}] step {} (t = {:.4e} s)  stress error {:.1f} % of |ds|  ufr {:.1e}  events {}\n", spec.alpha_deg,
                 to_string(s.prm.mode), s.step_count - step0, m.time, 100 * err, m.ufr, s.hook ? s.hook->event_count() - ev0 : 0);
    }
    r.history.push_back({m.time, m.stress[0], m.stress[1], m.stress[2], s.hook ? double(s.hook->event_count() - ev0) : 0.0});
    r.sliding_contacts_max = std::max(r.sliding_contacts_max, m.sliding);
    for (int a = 0; a < 3; ++a)
      if (std::abs(m.stress[a] - s.control[a].target) > 0.5 * dnorm) r.overshoot = true;
  };
  sim.run_stage(ramp, track);
  // Stage 2: hold the targets until stress error, unbalanced force and strain rate are all small.
  Stage hold = ramp;
  hold.name = "hold";
  hold.ramp_steps = 0;
  hold.min_steps = 0;
  hold.max_steps = spec.check_interval;
  hold.check_interval = spec.check_interval;
  std::array<double, 3> prev{};
  auto strain_now = [&]() {
    std::array<double, 3> e;
    for (int a = 0; a < 3; ++a) e[a] = (L0[a] - sim.length(a)) / L0[a];
    return e;
  };
  prev = strain_now();
  uint64_t held = 0;
  // The avalanche limit in events (spec.avalanche_fraction of the grains at the probe's start).
  const double max_events = spec.avalanche_fraction > 0 && sim.hook ? spec.avalanche_fraction * (double)n0 : -1;
  while (held < spec.max_hold_steps) {
    sim.run_stage(hold, track);
    held += spec.check_interval;
    if (max_events >= 0 && (double)(sim.hook->event_count() - ev0) > max_events) {
      r.avalanche_stopped = true;
      break;
    }
    if (spec.max_strain > 0) {
      const auto e = strain_now();
      if (std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) > spec.max_strain) {
        r.strain_stopped = true;
        break;
      }
    }
    const State m = sim.measure();
    const auto e = strain_now();
    double err = 0, de = 0, enorm = 0;
    for (int a = 0; a < 3; ++a) {
      err = std::max(err, std::abs(m.stress[a] - hold.axis[a].target) / dnorm);
      de += (e[a] - prev[a]) * (e[a] - prev[a]);
      enorm += e[a] * e[a];
    }
    prev = e;
    if (err < spec.stress_tol && m.ufr < spec.ufr_tol && std::sqrt(de) <= spec.strain_rate_tol * std::sqrt(enorm)) {
      r.equilibrated = true;
      r.max_stress_error = err;
      break;
    }
    r.max_stress_error = err;
  }
  r.steps = sim.step_count - step0;
  r.dstrain = strain_now();
}

ProbeResult run_probe(const Simulation& start, const ProbeSpec& spec, ModelMode mode, const CrushModel* crush) {
  Simulation sim = start;
  std::optional<CrushModel> hook;
  if (crush) hook.emplace(*crush);
  sim.hook = hook ? &*hook : nullptr;
  sim.prm.mode = mode;
  sim.observer = nullptr;  // the start state's outputs are not this probe's
  std::unique_ptr<FrameWriter> frames;
  if (spec.frames.any() && !spec.frames_dir.empty()) {
    frames = std::make_unique<FrameWriter>(spec.frames_dir, fmt::format("probe_{:06.2f}_{}", spec.alpha_deg, to_string(mode)), spec.frames);
    frames->attach(sim);
    frames->snapshot(sim);
  }
  ProbeResult r;
  r.alpha_deg = spec.alpha_deg;
  r.convention = spec.convention;
  r.mode = mode;
  const State s0 = sim.measure();
  r.dsigma = probe_increment(spec, s0);
  const double dnorm = std::sqrt(r.dsigma[0] * r.dsigma[0] + r.dsigma[1] * r.dsigma[1] + r.dsigma[2] * r.dsigma[2]);
  const uint64_t ev0 = hook ? hook->total_events() : 0;
  const size_t ids0 = hook ? hook->events().size() : 0;
  const double ml0 = hook ? hook->mass_lost() : 0;
  const double mass0 = solid_mass(sim);  // true masses (no density scaling), as the crushing bookkeeping
  std::array<double, 3> to;
  for (int a = 0; a < 3; ++a) to[a] = s0.stress[a] + r.dsigma[a];
  if (spec.energy_ledger) sim.set_energy_ledger(true);
  drive_stress_path(sim, spec, s0.stress, to, dnorm, r);
  if (spec.energy_ledger) {
    r.has_energy = true;
    r.energy = sim.energy_since_start();
  }
  if (frames) {
    frames->snapshot(sim);
    if (hook) frames->write_events(std::vector<CrushEvent>(hook->events().begin() + std::min(ids0, hook->events().size()), hook->events().end()));
  }
  if (hook) {
    r.crush_events = hook->total_events() - ev0;
    r.mass_lost_fraction = mass0 > 0 ? (hook->mass_lost() - ml0) / mass0 : 0;
    const auto& ev = hook->events();
    r.crush_log.assign(ev.begin() + std::min(ids0, ev.size()), ev.end());
    for (auto& e : r.crush_log) {
      r.crushed_ids.push_back(e.id);
      e.step -= s0.step;
    }
  }
  return r;
}

std::array<double, 3> ParallelProbe::de_pu() const {
  return {ep.dstrain[0] - el.dstrain[0], ep.dstrain[1] - el.dstrain[1], ep.dstrain[2] - el.dstrain[2]};
}
std::array<double, 3> ParallelProbe::de_pc() const {
  return {ref.dstrain[0] - ep.dstrain[0], ref.dstrain[1] - ep.dstrain[1], ref.dstrain[2] - ep.dstrain[2]};
}

}  // namespace cp
