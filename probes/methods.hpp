// Alternative strain decompositions used to check the parallel probes (paper §4.3):
//  - load–unload (§3.2, Fig. 8): the probe, then back to the initial stress; the residual strain is plastic
//    (eq 11), with crushing Δε^p, without Δε^pu, and Δε^pc = Δε^p − Δε^pu (eq 13);
//  - pure crushing (§4.3, Fig. 9): the grains that broke in the reference probe are broken all at once in
//    the initial state, under constant stress; the strain is Δε^pc, to be checked in eq 15 against
//    Δε = Δε^ep + Δε^pc. The paper does not say at which stress; Fig. 9c adds the crushing paths to the tips
//    of the elasto-plastic envelope, so a second variant breaks them at the end of the non-crushable probe,
//    under its final stress σ + Δσ, where the reference grains broke.
#pragma once
#include <array>
#include <vector>

#include "probes/probe.hpp"
#include "solver/crushing/crushing.hpp"

namespace cp {

using Strain3 = std::array<double, 3>;

struct LoadUnloadResult {
  ProbeResult load;          // the probe (dstrain from the initial state)
  ProbeResult unload;        // back to the initial stress (dstrain from the loaded state)
  Strain3 residual{};        // strain left at the initial stress, from the initial lengths: plastic (eq 11)
  Strain3 recovered() const; // load − residual: elastic (eq 11)
  uint64_t unload_crush_events() const { return unload.crush_events; }  // §4.3: crushing on unloading
};
// The probe of run_probe, then a servo ramp + hold back to the stresses of `start`, on one copy, in `mode`.
LoadUnloadResult run_load_unload(const Simulation& start, const ProbeSpec& spec, ModelMode mode,
                                 const CrushModel* crush = nullptr);

// Two load–unload probes, with and without crushing (paper §4.3, Fig. 8).
struct LoadUnloadDecomposition {
  LoadUnloadResult ref, ep;            // reference, non-crushable
  Strain3 de_p() const { return ref.residual; }   // Δε^p
  Strain3 de_pu() const { return ep.residual; }   // Δε^pu
  Strain3 de_pc() const;                          // Δε^pc = Δε^p − Δε^pu (eq 13)
};
LoadUnloadDecomposition run_load_unload_decomposition(const Simulation& start, const ProbeSpec& spec,
                                                      const CrushModel* crush);

// Pure-crushing check of eq 15 (paper §4.3, Fig. 9).
struct PureCrushingResult {
  ProbeResult ref;                // reference probe: Δε and the grains that broke
  ProbeResult ep;                 // non-crushable probe: Δε^ep
  ProbeResult pc;                 // pure-crushing run under constant stress: dstrain = Δε^pc
  std::vector<uint64_t> broken;   // ids broken at once (original grains of the state that broke in ref)
  size_t not_in_state = 0;        // ids of ref that are fragments born during the probe (not re-broken)
  // Fig. 9c: the pure-crushing strain is added to the elasto-plastic probe, and compared with Δε (Fig. 9d).
  Strain3 sum() const;            // Δε^ep + Δε^pc
  double error() const;           // |Δε − (Δε^ep + Δε^pc)| / |Δε| (Rendulic-plane norm)
};
// `spec` as for run_probe; the pure-crushing run holds the initial stresses with the probe's tolerances
// (stress scale |ds|) in ModelMode::NonCrushable, so that no grain breaks beyond the ones named.
PureCrushingResult run_pure_crushing(const Simulation& start, const ProbeSpec& spec, const CrushParams& crush);
// Step 3 alone: breaks, in a copy of `start`, the grains of ref.crushed_ids present there, at once, and
// holds the initial stresses (tolerance scale |ref.dsigma|). `not_in_state`: ids of ref that were not.
ProbeResult run_crushing_at_constant_stress(const Simulation& start, const ProbeSpec& spec, const CrushParams& crush,
                                            const ProbeResult& ref, size_t* not_in_state = nullptr);
// The probed variant: the non-crushable probe of `spec` from `start` (as run_probe), then the same grains broken
// at once in its final state and σ + Δσ held. The result's dstrain is from the end of that probe; `ep_out`, if
// given, receives the non-crushable probe (bit-identical to run_probe's).
ProbeResult run_crushing_after_probe(const Simulation& start, const ProbeSpec& spec, const CrushParams& crush,
                                     const ProbeResult& ref, size_t* not_in_state = nullptr, ProbeResult* ep_out = nullptr);

}  // namespace cp
