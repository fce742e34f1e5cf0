// Shared fixtures for the tests: small confined specimens made the same way as the product makes them.
#pragma once
#include <algorithm>
#include <numeric>
#include <vector>

#include "solver/crushing/crushing.hpp"
#include "solver/specimen.hpp"

namespace cp::testing {

// The crushing model the mechanism tests were written with: the untruncated normal strength law (var 0.35) and no
// comminution limit, so that a 300-grain specimen crushes at a few MPa. The calibrated defaults (truncated,
// var 0.275, 0.05 mm limit: verification/calibration/README.md) need tens of MPa and thousands of grains; tests
// of mechanisms (bookkeeping, determinism, decompositions) pin these instead of depending on the calibration.
inline CrushParams test_crush_params(double sigma_lim0) {
  CrushParams p;
  p.sigma_lim0 = sigma_lim0;
  p.var = 0.35;
  p.truncation = 0;
  p.min_diameter = 0;
  return p;
}
// The same as [crushing] keys of a job or campaign file.
inline const char* kTestCrushKeys = "var = 0.35\ntruncation = 0.0\nmin_diameter = 0.0\n";

// A tiny specimen (n grains, Fontainebleau-like grading) confined to `pressure` by the one confinement procedure
// with the older fixture's numbers (legacy_confinement: compaction frictionless at the pressure itself, then a hold
// of `hold_steps` with friction mu, so shear histories exist; checks every 100 steps, as the stages then did).
inline Simulation confined_specimen(size_t n = 300, double pressure = 1e6, uint64_t seed = 7, double mu = 0.35,
                                    uint64_t hold_steps = 2000) {
  SpecimenSpec spec;
  spec.n_grains = n;
  spec.seed = seed;
  Material grains;
  grains.mu = mu;
  Simulation sim = generated_specimen(spec, grains);
  confine(sim, legacy_confinement(pressure, hold_steps), 100);
  return sim;
}

// Per-grain values in id order: checkpoints store grains in id order while memory order follows the spatial
// sort, so states are compared grain by grain through their ids, never by memory position.
template <class F> auto in_id_order(const Simulation& s, F value) {
  std::vector<size_t> o(s.p.size());
  std::iota(o.begin(), o.end(), size_t{0});
  std::sort(o.begin(), o.end(), [&](size_t i, size_t j) { return s.p.id[i] < s.p.id[j]; });
  std::vector<decltype(value(size_t{0}))> out;
  out.reserve(o.size());
  for (const size_t k : o) out.push_back(value(k));
  return out;
}
inline std::vector<double> strengths_by_id(const Simulation& s) {
  return in_id_order(s, [&](size_t k) { return s.p.strength[k]; });
}

}  // namespace cp::testing
