// Drained triaxial compression (paper §4.1, Fig. 5a: how G, nu and the friction were calibrated, dense "Dr 0.7"
// and loose "Dr 0.3" specimens at 100 kPa): sigma_x = sigma_y servo-held at the cell pressure, z compressed at
// a constant axial strain rate; q, volumetric strain and the friction angles are recorded.
// Relative density (issue 10, "for example through the friction used while packing"): the DEM material's own
// density limits at the cell pressure, e_min from a frictionless compaction and e_max from a compaction at
// packing_mu_max, define Dr = (e_max - e) / (e_max - e_min); the packing friction giving the target Dr is found
// by bisection (e grows monotonically with the friction during compaction).
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "solver/io/results_table.hpp"
#include "solver/specimen.hpp"

namespace cp {

struct TriaxialSpec {
  double cell_pressure = 100e3;    // sigma_3 [Pa]
  double rate = 10.0;              // axial strain rate [1/s] (inertial number ~3e-4 at 100 kPa)
  double axial_strain = 0.2;       // end of the test
  double relative_density = 0.7;   // target Dr of the specimen; < 0: use packing_friction as given
  double packing_friction = -1;    // friction during compaction (>= 0 overrides relative_density)
  double packing_mu_max = 1.0;     // the loose limit e_max: compaction at this friction
  double dr_tol = 0.02;            // bisection stops when |Dr - target| <= dr_tol
  int max_bisections = 8;
  uint64_t check_interval = 2000;  // steps between recorded rows
  uint64_t max_steps = 20000000;
  void validate() const;           // throws InputError
};

struct TriaxialResult {
  ResultsTable curve;              // ea, ev, q, p, s1, s3, q_over_p, phi_mob_deg, porosity, events
  double e_min = 0, e_max = 0, e0 = 0, dr = 0, packing_friction = 0;
  double phi_peak_deg = 0, ea_peak = 0;
  double phi_cs_deg = 0;           // mean mobilised angle over the last 20 % of the axial strain
  double max_dilatancy = 0;        // max of -d ev / d ea (dilation positive), over a sliding window
  double psi_max_deg = 0;          // maximum dilatancy angle, sin psi = d / (2 + d) for triaxial compression
};

// Mobilised friction angle of principal stresses s1 >= s3 (compression positive): sin phi = (s1 - s3)/(s1 + s3).
double mobilised_friction_deg(double s1, double s3);

// Generates the specimen of `spec` (grading, seed), packs it to the target Dr at the cell pressure (bisection
// on the packing friction, each trial a compaction from the same loose placement) and holds it at the
// material friction; returns the packed simulation and fills e_min, e_max, e0, dr, packing_friction of `out`.
Simulation prepare_triaxial_specimen(const Simulation& loose, const TriaxialSpec& t, const ConfinementSpec& base,
                                     TriaxialResult& out, const std::function<void(const std::string&)>& log = {});

// Runs the drained compression on a packed specimen (crushing happens if sim.hook is a crushing model).
void run_triaxial(Simulation& sim, const TriaxialSpec& t, TriaxialResult& out,
                  const std::function<void(const Simulation&, const State&)>& progress = {});

}  // namespace cp
