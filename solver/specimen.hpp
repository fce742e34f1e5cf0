// Specimen generation: a grading (tabulated GSD), random non-overlapping placement in a loose cubic box,
// then isotropic servo compaction to a target confinement (see Simulation stages).
#pragma once
#include <string>
#include <vector>

#include "solver/simulation.hpp"

namespace cp {

// Grain size distribution: diameters [m] ascending, cumulative mass fraction passing in [0, 1].
struct Grading {
  std::vector<double> d;
  std::vector<double> passing;
  void validate() const;  // throws InputError
  // Fontainebleau-like default (paper §4.1: 0.1–0.4 mm; d50 ~ 0.2 mm, narrow: lammps-notes.md, Specimens).
  static Grading fontainebleau();
};

struct SpecimenSpec {
  std::string preset = "small";  // tiny | small | mid | large | custom
  size_t n_grains = 4389;        // Table 2 N0 of the small sample
  Grading grading = Grading::fontainebleau();
  double initial_solid_fraction = 0.35;  // loose placement box
  uint64_t seed = 12345;
};

// Paper Table 2 initial counts: small 4389, mid 10397, large 35083; tiny (tests) 300.
size_t preset_grains(const std::string& preset);  // throws InputError

// Draw n diameters from the grading (number distribution derived from the mass grading; log-uniform within
// each tabulated interval), deterministic in the seed.
std::vector<double> draw_diameters(const Grading& g, size_t n, uint64_t seed);

// Place grains at random without overlap in a cube sized for the initial solid fraction; walls at the cube faces.
void generate_specimen(Simulation& sim, const SpecimenSpec& spec);
// The loose specimen of `spec` with these grain and wall materials and solver parameters, initialised, not confined.
Simulation generated_specimen(const SpecimenSpec& spec, const Material& grains = {}, const WallMaterial& walls = {},
                              const SolverParams& prm = {});

// The isotropic compaction stage used to confine a specimen (servo on all three axes).
Stage isotropic_stage(double pressure, double friction_during, uint64_t max_steps);

// Isotropic confinement of a generated specimen, THE confinement procedure of crushprobe (jobs, campaigns,
// calibrations, tests, verification, benchmarks): servo compaction (at `friction`, 0 = frictionless = dense) to
// approach x pressure, then a hold at the material friction that ramps the servo target to the pressure and
// stays until equilibrium. Approaching from below lets the stress arrive at the target without overshoot
// (issue 10: the compaction servo overshot by 0.26 % in one step when aimed at the target itself).
// The fields without a job-file key describe older procedures that stored references were made with
// (legacy_confinement(), tests/test_util.hpp, the LAMMPS packings).
struct ConfinementSpec {
  double pressure = 1e6;          // isotropic confinement [Pa]
  double friction = 0.0;          // grain friction during compaction (0 gives dense packings, mu gives loose)
  uint64_t max_steps = 400000;    // per stage
  double max_rate = 200;          // servo speed cap during compaction [1/s]; 0: the solver's servo_max_rate
  double compaction_ufr = 2e-2;   // compaction ends here (its final creep is slow and irrelevant)
  double hold_ufr = 5e-3;         // unbalanced-force ratio to finish the hold at the true friction
  double approach = 0.98;         // compaction target, as a fraction of the pressure
  uint64_t ramp_steps = 4000;     // the hold's servo ramp from the compacted stress to the pressure (0: none)
  double stress_tol = 5e-4;       // |s - P| / P on each axis at the end of the hold
  double compaction_stress_tol = 0.01;  // |s - approach P| / (approach P) at the end of the compaction
  uint64_t hold_min_steps = 0;    // the hold lasts at least this many steps ...
  uint64_t hold_max_steps = 0;    // ... and at most this many (0: max_steps)
};
// The confinement of the older test fixture and campaign preparations (before issue 10): compaction aimed at the
// pressure itself (60000 steps, cap 200/s, ufr 5e-3), then a hold of exactly `hold_steps` at the material
// friction. Kept for the states that stored references and tests were made with.
ConfinementSpec legacy_confinement(double pressure, uint64_t hold_steps);
// A compaction alone, aimed at the pressure itself with the solver's servo cap, ending at an unbalanced-force ratio
// and stress tolerance: the quick packings of the verification cases, LAMMPS references and benchmarks (compact()).
ConfinementSpec packing_spec(double pressure, double friction, uint64_t max_steps, double ufr, double stress_tol);
struct ConfinementResult {
  StageResult compaction, hold;
  double overshoot = 0;           // largest wall stress over both stages, (max - P) / P (every step)
};
using StageCallback = std::function<void(const Simulation&, const State&, const std::string& stage)>;
ConfinementResult confine(Simulation& sim, const ConfinementSpec& spec, uint64_t check_interval = 2000,
                          const StageCallback& on_check = {});
// The two halves of confine(): the compaction (alone: a quick packing), and the hold at the material friction
// (which calibrations repeat per trial friction from one compacted state). check_interval: steps between the
// stages' convergence checks.
StageResult compact(Simulation& sim, const ConfinementSpec& spec, uint64_t check_interval = 2000, const StageCallback& on_check = {});
StageResult confinement_hold(Simulation& sim, const ConfinementSpec& spec, uint64_t check_interval = 2000,
                             const StageCallback& on_check = {});

}  // namespace cp
