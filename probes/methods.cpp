#include "probes/methods.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

namespace cp {

namespace {
Strain3 minus(const Strain3& a, const Strain3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double norm3(const std::array<double, 3>& d) { return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]); }
}  // namespace

Strain3 LoadUnloadResult::recovered() const { return minus(load.dstrain, residual); }

LoadUnloadResult run_load_unload(const Simulation& start, const ProbeSpec& spec, ModelMode mode, const CrushModel* crush) {
  LoadUnloadResult out;
  Simulation sim = start;
  std::optional<CrushModel> hook;
  if (crush) hook.emplace(*crush);
  sim.hook = hook ? &*hook : nullptr;
  sim.prm.mode = mode;
  const State s0 = sim.measure();
  std::array<double, 3> L0;
  for (int a = 0; a < 3; ++a) L0[a] = sim.length(a);
  ProbeResult& ld = out.load;
  ld.alpha_deg = spec.alpha_deg;
  ld.convention = spec.convention;
  ld.mode = mode;
  ld.dsigma = probe_increment(spec, s0);
  const double dnorm = norm3(ld.dsigma);
  std::array<double, 3> top;
  for (int a = 0; a < 3; ++a) top[a] = s0.stress[a] + ld.dsigma[a];
  auto events = [&] { return hook ? hook->total_events() : 0; };
  auto ids = [&] {
    std::vector<uint64_t> v;
    if (hook)
      for (const CrushEvent& e : hook->events()) v.push_back(e.id);
    return v;
  };
  uint64_t ev = events();
  size_t nid = ids().size();
  drive_stress_path(sim, spec, s0.stress, top, dnorm, ld);
  auto crush_log = [&](ProbeResult& r) {
    r.crush_events = events() - ev;
    const auto v = ids();
    r.crushed_ids.assign(v.begin() + std::min(nid, v.size()), v.end());
    ev = events();
    nid = v.size();
  };
  crush_log(ld);
  // Unload: from the targets reached back to the initial stresses (same ramp length and tolerances).
  ProbeResult& ul = out.unload;
  ul = ProbeResult{};
  ul.alpha_deg = spec.alpha_deg;
  ul.convention = spec.convention;
  ul.mode = mode;
  for (int a = 0; a < 3; ++a) ul.dsigma[a] = -ld.dsigma[a];
  drive_stress_path(sim, spec, top, s0.stress, dnorm, ul);
  crush_log(ul);
  for (int a = 0; a < 3; ++a) out.residual[a] = (L0[a] - sim.length(a)) / L0[a];
  return out;
}

Strain3 LoadUnloadDecomposition::de_pc() const { return minus(ref.residual, ep.residual); }

LoadUnloadDecomposition run_load_unload_decomposition(const Simulation& start, const ProbeSpec& spec, const CrushModel* crush) {
  return {run_load_unload(start, spec, ModelMode::Reference, crush),
          run_load_unload(start, spec, ModelMode::NonCrushable, crush)};
}

Strain3 PureCrushingResult::sum() const {
  return {ep.dstrain[0] + pc.dstrain[0], ep.dstrain[1] + pc.dstrain[1], ep.dstrain[2] + pc.dstrain[2]};
}
double PureCrushingResult::error() const {
  const double n = Rendulic::of(ref.dstrain).norm();
  return n > 0 ? Rendulic::of(minus(ref.dstrain, sum())).norm() / n : 0.0;
}

namespace {
// The ids of ref.crushed_ids present in `state` (grains of the probed state; fragments born during the reference
// probe are not, and are counted in `missing`).
std::vector<uint64_t> present_ids(const Simulation& state, const ProbeResult& ref, size_t& missing) {
  std::vector<uint64_t> present(state.p.id.begin(), state.p.id.end()), broken;
  std::sort(present.begin(), present.end());
  missing = 0;
  for (uint64_t id : ref.crushed_ids) {
    if (std::binary_search(present.begin(), present.end(), id)) broken.push_back(id);
    else ++missing;
  }
  return broken;
}

// In `sim` (non-crushable, so that no grain breaks beyond the ones named): break `broken` at once, then hold
// `held` (§4.3 "stress is kept constant") with the probe's tolerances (stress scale dnorm).
ProbeResult break_and_hold(Simulation& sim, const ProbeSpec& spec, const CrushParams& crush, const std::vector<uint64_t>& broken,
                           const std::array<double, 3>& held, double dnorm, double mass0) {
  CrushModel hook(crush);
  sim.hook = &hook;
  sim.prm.mode = ModelMode::NonCrushable;
  hook.break_grains(sim, broken);
  ProbeResult pc;
  pc.alpha_deg = spec.alpha_deg;
  pc.convention = spec.convention;
  pc.mode = ModelMode::NonCrushable;
  pc.crush_events = broken.size();
  pc.crushed_ids = broken;
  drive_stress_path(sim, spec, held, held, dnorm, pc);
  pc.mass_lost_fraction = mass0 > 0 ? hook.mass_lost() / mass0 : 0;
  sim.hook = nullptr;
  return pc;
}
}  // namespace

ProbeResult run_crushing_at_constant_stress(const Simulation& start, const ProbeSpec& spec, const CrushParams& crush,
                                            const ProbeResult& ref, size_t* not_in_state) {
  size_t missing = 0;
  const std::vector<uint64_t> broken = present_ids(start, ref, missing);
  if (not_in_state) *not_in_state = missing;
  Simulation sim = start;
  const State s0 = sim.measure();
  return break_and_hold(sim, spec, crush, broken, s0.stress, norm3(ref.dsigma), solid_mass(start));
}

ProbeResult run_crushing_after_probe(const Simulation& start, const ProbeSpec& spec, const CrushParams& crush,
                                     const ProbeResult& ref, size_t* not_in_state, ProbeResult* ep_out) {
  size_t missing = 0;
  const std::vector<uint64_t> broken = present_ids(start, ref, missing);
  if (not_in_state) *not_in_state = missing;
  // The non-crushable probe, as run_probe runs it (no hook: nothing breaks in this mode anyway).
  Simulation sim = start;
  sim.hook = nullptr;
  sim.prm.mode = ModelMode::NonCrushable;
  sim.observer = nullptr;
  ProbeResult ep;
  ep.alpha_deg = spec.alpha_deg;
  ep.convention = spec.convention;
  ep.mode = ModelMode::NonCrushable;
  const State s0 = sim.measure();
  ep.dsigma = probe_increment(spec, s0);
  std::array<double, 3> to;
  for (int a = 0; a < 3; ++a) to[a] = s0.stress[a] + ep.dsigma[a];
  drive_stress_path(sim, spec, s0.stress, to, norm3(ep.dsigma), ep);
  if (ep_out) *ep_out = ep;
  // Break at σ + Δσ and hold the probe's targets there (not the stresses measured at its end).
  return break_and_hold(sim, spec, crush, broken, to, norm3(ep.dsigma), solid_mass(start));
}

PureCrushingResult run_pure_crushing(const Simulation& start, const ProbeSpec& spec, const CrushParams& crush) {
  PureCrushingResult out;
  const CrushModel proto(crush);
  out.ref = run_probe(start, spec, ModelMode::Reference, &proto);
  out.ep = run_probe(start, spec, ModelMode::NonCrushable, &proto);
  out.pc = run_crushing_at_constant_stress(start, spec, crush, out.ref, &out.not_in_state);
  out.broken = out.pc.crushed_ids;
  return out;
}

}  // namespace cp
