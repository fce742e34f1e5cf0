// Grain size distribution with the lost mass accounted for (paper §2.4; Ciantia et al. 2015) and the grading
// state index I_G (Muir Wood 2007).
//  - Retained grains contribute their own masses at their diameters.
//  - The mass lost on splitting is spread below the smallest retained diameter d_s along the limiting fractal
//    grading: passing fraction of the lost mass (d/d_s)^{3-D}, d <= d_s.
//  - Limiting grading: P_lim(d) = (d/d_max)^{3-D}.
//  - I_G = area under the current P(d) / area under P_lim(d), over [d_min, d_max], on a linear or log d axis.
// Default: linear axis, d_min = 0, d_max = 0.4 mm (top size of Grading::fontainebleau()). Reason: Table 4 of the paper gives
// I_G ~ 0.75 near the onset of crushing; for the 0.1–0.4 mm Fontainebleau-like grading the linear-axis ratio is
// (4-D)(1 - mass-mean d / d_max) = 0.73 with D = 2.5, while a log axis down to fine sizes gives ~ 0.3.
// Grains coarser than d_max count as passing nothing below d_max (their step lies outside the interval).
#pragma once
#include <vector>

#include "solver/simulation.hpp"

namespace cp {

struct GradingParams {
  enum class Axis { Linear, Log };
  double fractal_D = 2.5;    // fractal dimension of the limiting grading (model-parameters.md §5)
  Axis axis = Axis::Linear;  // integration variable of the I_G areas
  double d_min = 0;          // lower bound of the I_G areas [m] (> 0 required on the log axis)
  double d_max = 0.4e-3;     // upper bound and d_max of the limiting grading [m]; <= 0: largest grain present
  int fine_points = 20;      // points of the returned curve below d_s (log spaced down to d_s/100)
};

struct GradingCurve {
  std::vector<double> d;        // diameters [m], ascending
  std::vector<double> passing;  // cumulative mass fraction passing, including the lost mass
  double retained_mass = 0, lost_mass = 0;
  double d_split = 0;           // d_s: smallest retained diameter
  double d_max = 0;
};

// The current GSD of the specimen, given the mass lost so far (CrushModel::mass_lost()) [kg].
GradingCurve current_grading(const Simulation& sim, double lost_mass, const GradingParams& gp = {});

// Passing fraction of the current grading at diameter d.
double passing_at(const Simulation& sim, double lost_mass, double d, const GradingParams& gp = {});

// Muir Wood (2007) grading state index (closed-form areas, no quadrature).
double grading_index(const Simulation& sim, double lost_mass, const GradingParams& gp = {});

}  // namespace cp
