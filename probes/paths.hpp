// Loading paths that take a confined specimen to the initial states of the probes: the oedometric path
// A–B–C of the paper (§4.2, Fig. 5b, Table 2), with a checkpoint at each point, and the radial stress paths
// at constant eta = q/p of §5 (Fig. 16, Table 4), stopped at a grading index I_G or at a mean stress p.
#pragma once
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "solver/io/results_table.hpp"
#include "solver/crushing/crushing.hpp"

namespace cp {

// Table 2 of the paper for one state: particle counts by generation, stresses, porosity, events.
struct Table2Row {
  std::string point;
  uint64_t n0 = 0, n = 0;
  std::vector<uint64_t> by_generation;  // particles present per generation (1st = never broken)
  std::vector<uint64_t> events_by_generation;
  double sx = 0, sy = 0, sz = 0, porosity = 0, grading_index = 0, mass_lost_fraction = 0;
  // Porosity with the mass lost in splits counted as solid (paper §2.4: it is assigned to fines finer than the
  // smallest fragment, which sit in the voids); `porosity` counts only the spheres retained in the model.
  double porosity_mc = 0;
  uint64_t events = 0;
  std::string format() const;           // one line, as the paper's table
  static std::string header();
};
Table2Row table2_row(const Simulation& sim, const CrushModel* crush, const std::string& point, const GradingParams& gp);
// Porosity with lost mass counted as solid (true density of material 0) [-].
double porosity_mass_conserving(const Simulation& sim, double porosity, double mass_lost);

// Proximity spectrum of a state (solver/crushing/proximity.hpp) written as <stem>.csv/.h5 (one row per grain,
// nearest to crushing first: id, d, ratio, radius, generation, x, y, z); returns the cumulative counts at
// kProximityLevels (grains a proportional force increase of 0.1, 0.5, 1, 2, 5, 10 % would break).
inline const std::vector<double> kProximityLevels = {1e-3, 5e-3, 1e-2, 2e-2, 5e-2, 1e-1};
std::vector<uint64_t> write_proximity(const Simulation& sim, const CrushModel& crush, const std::string& stem);
// Static branching of each split pattern (solver/crushing/split_test.hpp) for the n grains closest to failing:
// <stem>.csv/.h5, one row per (pattern, grain). Returns, per pattern, the means over the grains of the other
// grains a split makes fail: at once, within the hold, at the hold's end.
// Each variant: a split pattern and a fragment_inset (crushing.hpp).
struct BranchingMeans { double at_once = 0, within_hold = 0, at_hold_end = 0; };
struct SplitVariant { std::string split; double inset = 0; };
std::vector<BranchingMeans> write_split_branching(const Simulation& sim, const CrushParams& prm,
                                          const std::vector<SplitVariant>& patterns, size_t n, uint64_t steps,
                                          const std::string& stem);
std::string format_proximity(const std::vector<uint64_t>& counts, size_t grains);

// The grain size distribution of a state (paper §2.4, Figs 2, 5d, 15a) as <stem>.csv/.h5 at 200 log-spaced
// diameters: passing by mass with the lost mass on the fractal complement (grading.hpp), of the retained grains
// alone, and the limiting fractal grading (d/d_max)^(3-D).
void write_gsd(const Simulation& sim, double lost_mass, const GradingParams& gp, const std::string& stem);

struct OedometerPoint {
  std::string name;
  std::string checkpoint;
  Table2Row row;
  double target = 0;            // sigma_z of the point [Pa]
  double overshoot = 0;         // largest excursion of sigma_z past the target over leg + hold, / target
  uint64_t hold_steps = 0;
  bool hold_converged = false;
  double hold_low = 0, hold_high = 0;   // extremes of sigma_z during the hold (every step) [Pa]
  std::string failed;                   // non-empty: the path stopped before reaching this point (why)
  std::string proximity;                // stem of the proximity table written at the point (with crushing)
  std::vector<uint64_t> proximity_counts;
  double wall_clock_s = 0;
};

// The oedometric path of the paper (§4.2, Fig. 5b): lateral walls fixed, sigma_z loaded to A, on to B,
// unloaded to C; a checkpoint at each point.
struct OedometerSpec {
  std::vector<double> points = {31.5e6, 50e6, 31.5e6};   // sigma_z targets [Pa] (A, B, C)
  std::vector<std::string> names = {"A", "B", "C"};
  double rate = 20.0;           // axial strain rate while loading/unloading [1/s] (inertial number << 1e-3)
  double hold_ufr = 5e-3;       // equilibrium at each point
  double hold_stress_tol = 5e-4; // |sz - target| / target at the end of each hold (the exact-stop bound)
  uint64_t quiet_steps = 20000; // with crushing: each hold lasts until no grain has broken for this many steps
  double avalanche_factor = 6;  // the path stops (a crushing runaway) when N exceeds this x its initial count
  uint64_t max_steps = 3000000; // per leg
  std::string probe_at = "A";   // an envelope after the path: the point probed
  uint64_t check_interval = 2000;  // steps between a leg's checks and path rows (a quarter of it while loading)
  static std::vector<std::string> point_names(size_t n);  // "A", "B", ...
};

// A path resumed after its last finished point (issue 15, `run --resume`): besides the point's checkpoint, what
// run_oedometer needs to go on as if it had never stopped. It calls on_point after each point is written, with
// this record brought up to date; save()/load() keep it as text (%.17g: every double round-trips).
// Within a point (a periodic checkpoint, job.checkpoint_interval), the record also holds the running leg or hold:
// run_oedometer calls on_check after every check of a leg or hold that does not end it, and a record saved there
// with the state (arrays(): the checkpoint's /extra arrays, one atomic file) continues that stage bit for bit.
struct OedometerResume {
  size_t next_point = 0;              // the first point still to run (0: the whole path)
  uint64_t start_particles = 0;       // grains at the path's start (the avalanche limit is a multiple of it)
  std::vector<double> cols[9];        // the path table's columns so far
  std::vector<OedometerPoint> done;   // the finished points (rows as printed; checkpoints already written)
  uint64_t last_checkpoint = 0;       // the caller's: step of its last periodic checkpoint (kept with the point)
  // Point next_point in progress: 0 its leg has not started, 1 its leg is running, 2 its hold is running.
  int in_stage = 0;
  double leg_from = 0;                // sigma_z when the leg started [Pa]
  StageResult leg;                    // the finished leg (in_stage 2)
  StageProgress stage;                // the running leg or hold (in_stage 1, 2)
  std::function<void(OedometerResume&)> on_point;
  std::function<void(OedometerResume&)> on_check;
  void save(const std::string& file) const;   // at a point: next_point, start_particles, cols, done, last_checkpoint
  void load(const std::string& file);  // throws InputError naming the file
  // Within a point: everything but `done` (the point records' wall-clock times: not part of a deterministic file) as
  // the arrays "resume_path" (labelled scalars, with a format version) and "resume_path_table" (cols, by column).
  std::vector<CheckpointArray> arrays() const;
  // The record of a checkpoint written with arrays(); false when it has none (a checkpoint between stages or of
  // another job); throws InputError naming the file when they are malformed.
  bool read_arrays(const std::string& checkpoint);
};

// Runs the path; writes <out>/point_<name>.h5 checkpoints (with the crushing state as the extra array
// "crushing", and `provenance` plus the point's name) and returns one row per point. `path` collects
// (sz, sx, sy, porosity, events, I_G, N) rows. With `resume`, the path starts at resume->next_point from the state
// in `sim` (that point's predecessor, read back) and resume->cols.
std::vector<OedometerPoint> run_oedometer(Simulation& sim, CrushModel* crush, const OedometerSpec& o, const GradingParams& gp,
                                          const std::string& out, const std::map<std::string, std::string>& provenance,
                                          ResultsTable* path, const std::function<void(const Simulation&, const State&)>& progress = {},
                                          OedometerResume* resume = nullptr);

// Radial path in the triaxial plane (paper §5, Fig. 16a): sigma_z = p (1 + 2 eta/3), sigma_x = sigma_y =
// p (1 - eta/3), raised in servo-controlled increments of dp = dp_fraction p, each ramped and then held to
// equilibrium; after each increment I_G (paper eq 11, grading.hpp) is evaluated. Stops at the first increment
// with I_G >= ig_stop (if > 0) or when p reaches p_stop (if > 0; the last increment ends exactly there).
struct RadialPathSpec {
  double eta = 0;
  double p_stop = 0;
  double ig_stop = 0;
  double dp_fraction = 0.05;
  uint64_t ramp_steps = 3000;
  uint64_t max_hold_steps = 40000;
  double ufr_tol = 5e-3;
  double stress_tol = 0.01;
  size_t max_increments = 400;
  uint64_t quiet_steps = 20000;  // with crushing: a final hold at the last targets until no grain broke for this long
  // A path going on from an increment's end (a killed preparation's partial checkpoint): that increment's target p
  // (RadialPathResult::target_p). If that increment had met a stop, no increment follows: only the final hold, at
  // its targets, as in the run that was not killed. 0: a path from its start (at least one increment).
  double resume_target_p = 0;
  void validate() const;  // throws InputError: eta in [0, 3), some stop > 0, dp_fraction in (0, 1]
};
struct RadialPathResult {
  double p = 0, q = 0, grading_index = 0;
  size_t increments = 0;
  double overshoot = 0;   // largest wall stress past its increment's target over all increments, / target (every step)
  bool reached = false;   // a stop criterion was met (else max_increments)
  bool quiescent = false; // the final quiet hold converged (crushing with quiet_steps > 0)
  double target_p = 0;    // the target p of the last increment (what a path resumed after it needs: resume_target_p)
  std::string reason;
};
RadialPathResult run_radial_path(Simulation& sim, const CrushModel* crush, const RadialPathSpec& spec, const GradingParams& gp = {},
                                 const std::function<void(const RadialPathResult&)>& progress = {});

}  // namespace cp
