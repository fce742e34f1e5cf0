// Stress probes in the Rendulic plane from one state (Ciantia et al. 2016 §3.1, eqs 8–10), or true-triaxial ones
// (the deviatoric plane at fixed p, or any direction of principal stress space: issue 17), and the
// three-probe parallel decomposition (eqs 12–16): the same probe on the reference, non-crushable and elastic
// versions of the identical state. A probe is the solver given data: a ModelMode and a two-stage program
// (stress ramp under servo control, then a hold until equilibrium).
#pragma once
#include "solver/io/frames.hpp"
#include <array>
#include <string>
#include <vector>

#include "probes/rendulic.hpp"
#include "solver/crushing/crushing.hpp"
#include "solver/simulation.hpp"

namespace cp {

struct ProbeSpec {
  double alpha_deg = 0;            // direction in the Rendulic plane, or the Lode angle theta ("deviatoric")
  // "rendulic": alpha = atan(dsz / dsr), dsr = sqrt(2) dsx (paper eq 9);
  // "xz": alpha = atan(dsz / dsx) (the captions of Figs 18–21);
  // "deviatoric": ds = |ds| (cos theta e1 + sin theta e2), theta = alpha_deg, at fixed p (probes/deviatoric.hpp:
  //   theta = 0 is axial compression, the Rendulic alpha = 125.26 deg);
  // "vector": ds = |ds| direction / |direction|, any direction (x, y, z) of principal stress space.
  std::string convention = "rendulic";
  std::array<double, 3> direction{};  // "vector" only
  double magnitude = 0.01;         // |ds| (paper eq 8)
  std::string magnitude_of = "sigma1";  // "absolute" [Pa] | "p" (fraction of p, §3.1) | "sigma1" (fraction of s1, Table 4)
  uint64_t ramp_steps = 4000;
  uint64_t max_hold_steps = 60000;
  double stress_tol = 0.02;        // stress error, relative to |ds|
  double ufr_tol = 5e-3;
  double strain_rate_tol = 0.02;   // |d(strain)| over one check interval, relative to the probe's |de|
  uint64_t check_interval = 500;
  // Outputs (issue 16): a progress line every heartbeat_s seconds of wall-clock while the probe runs (0 = none),
  // so that no long probe is silent; frames of the probe (solver/io/frames.hpp) into frames_dir when any.
  double heartbeat_s = 0;
  // The energy ledger of the probe (solver/energy.hpp): boundary work, stored and kinetic energy, dissipation by
  // sliding, damping and crushing, closure. It only observes (bit-identical either way).
  bool energy_ledger = false;
  // > 0: the hold stops (not equilibrated, avalanche) once the probe's crushing events exceed this fraction of the
  // grains at its start: a crushing runaway, flagged in the tables either way (1 % of the grains: the tables'
  // avalanche flag, probes/decomposition.cpp), cut short instead of running to max_hold_steps. 0: off. A probe
  // that stays below it is bit-identical with any value.
  double avalanche_fraction = 0;
  // > 0: the hold stops (not equilibrated, collapse) once the probe's strain |de| exceeds this: a state at failure
  // (the Table-4 state B1, above the critical stress ratio, flowed 4 % in 64000 steps under a 1 % stress probe),
  // cut short. 0: off. A probe that stays below it is bit-identical with any value.
  double max_strain = 0;
  FrameSpec frames;
  std::string frames_dir;
};

struct ProbeResult {
  double alpha_deg = 0;
  std::string convention;
  ModelMode mode = ModelMode::Reference;
  std::array<double, 3> dsigma{};   // applied increment [Pa] (x, y, z)
  std::array<double, 3> dstrain{};  // strain increment (compression positive) (x, y, z)
  double dez() const { return dstrain[2]; }
  double der() const { return Rendulic::of(dstrain).r; }  // eq 8 analogue
  double alpha_strain_rendulic() const;  // eq 10, degrees in [0, 360)
  double alpha_strain_xz() const;        // atan(dez / dex)
  uint64_t steps = 0;
  uint64_t crush_events = 0;
  double mass_lost_fraction = 0;
  uint64_t sliding_contacts_max = 0;
  bool equilibrated = false;
  bool overshoot = false;           // servo lost control: |error| > 50 % of |ds| after the ramp started
  bool avalanche_stopped = false;   // the hold stopped at spec.avalanche_fraction (not equilibrated)
  bool strain_stopped = false;      // the hold stopped at spec.max_strain (not equilibrated)
  double max_stress_error = 0;      // relative to |ds|
  std::vector<std::array<double, 5>> history;  // (time, sx, sy, sz, events so far) for Fig. 13-type plots
  std::vector<uint64_t> crushed_ids;  // mother ids of the grains that broke during the probe, in order
  std::vector<CrushEvent> crush_log;  // the breakage events of the probe, in order (Fig. 12); steps from its start
  bool has_energy = false;            // spec.energy_ledger: the probe's energy balance (both stages)
  EnergyBalance energy;
};

// |ds| of a probe from state s [Pa]: magnitude, times p or sigma_1 by magnitude_of (paper eq 8, Table 4).
double probe_magnitude(const ProbeSpec& p, const State& s);
std::array<double, 3> probe_increment(const ProbeSpec& p, const State& s);

// Drives `sim` in place (its own hook, its own mode) along a straight stress path from `from` to `to`: servo
// ramp over spec.ramp_steps, then hold until equilibrium (the two stages of run_probe). `dnorm` is the stress
// scale of the tolerances (|ds| of the probe). Fills steps, dstrain (from the lengths at entry), equilibrated,
// overshoot, max_stress_error, sliding_contacts_max and history of `r`.
void drive_stress_path(Simulation& sim, const ProbeSpec& spec, const std::array<double, 3>& from,
                       const std::array<double, 3>& to, double dnorm, ProbeResult& r);

// Runs one probe on a copy of `start` in `mode`. `crush`: the crushing model in its state at `start` (copied for
// the probe, so many probes branch from one state; null for an uncrushable material).
ProbeResult run_probe(const Simulation& start, const ProbeSpec& spec, ModelMode mode, const CrushModel* crush = nullptr);

// The parallel decomposition of one direction (eqs 12–16).
struct ParallelProbe {
  ProbeResult ref, ep, el;  // reference, non-crushable, elastic
  std::array<double, 3> de() const { return ref.dstrain; }
  std::array<double, 3> de_e() const { return el.dstrain; }
  std::array<double, 3> de_pu() const;  // eq 16: de_ep - de_e
  std::array<double, 3> de_pc() const;  // eq 16: de - de_ep
};

}  // namespace cp
