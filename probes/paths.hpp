// Loading paths that take a confined specimen to the initial states of the probes: the oedometric path
// A–B–C of the paper (§4.2, Fig. 5b, Table 2), with a checkpoint at each point.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "probes/results_table.hpp"
#include "solver/config.hpp"
#include "solver/crushing/crushing.hpp"

namespace cp {

// Table 2 of the paper for one state: particle counts by generation, stresses, porosity, events.
struct Table2Row {
  std::string point;
  uint64_t n0 = 0, n = 0;
  std::vector<uint64_t> by_generation;  // particles present per generation (1st = never broken)
  std::vector<uint64_t> events_by_generation;
  double sx = 0, sy = 0, sz = 0, porosity = 0, grading_index = 0, mass_lost_fraction = 0;
  uint64_t events = 0;
  std::string format() const;           // one line, as the paper's table
  static std::string header();
};
Table2Row table2_row(const Simulation& sim, const CrushModel* crush, const std::string& point, const GradingParams& gp);

struct OedometerPoint {
  std::string name;
  std::string checkpoint;
  Table2Row row;
  double wall_clock_s = 0;
};

// Runs the path; writes <out>/point_<name>.h5 checkpoints (with the crushing state as the extra array
// "crushing") and returns one row per point. `path` collects (sz, sx, sy, porosity, events, I_G, N) rows.
std::vector<OedometerPoint> run_oedometer(Simulation& sim, CrushModel* crush, const JobConfig& c, const std::string& out,
                                          ResultsTable* path, const std::function<void(const Simulation&, const State&)>& progress = {});

}  // namespace cp
