// Shared fixtures for the tests: small confined specimens made the same way as the product makes them.
#pragma once
#include "solver/specimen.hpp"

namespace cp::testing {

// A tiny specimen (n grains, Fontainebleau-like grading) compacted isotropically to `pressure` by the servo,
// frictionless during compaction, then held with friction mu for `hold_steps` so shear histories exist.
inline Simulation confined_specimen(size_t n = 300, double pressure = 1e6, uint64_t seed = 7, double mu = 0.35,
                                    uint64_t hold_steps = 2000) {
  Simulation sim;
  SpecimenSpec spec;
  spec.n_grains = n;
  spec.seed = seed;
  generate_specimen(sim, spec);
  sim.materials[0].mu = mu;
  sim.init();
  Stage st = isotropic_stage(pressure, 0.0, 60000);
  st.max_rate = 200;
  st.ufr_tol = 5e-3;
  sim.run_stage(st);
  Stage hold = isotropic_stage(pressure, -1, hold_steps);
  hold.min_steps = hold_steps;
  sim.run_stage(hold);
  return sim;
}

}  // namespace cp::testing
