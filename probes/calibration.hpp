// Response-surface calibration of model parameters against targets (issue 10: Table 1 of the paper is
// unknown, so mu, sigma_lim0, var, m are calibrated to its Table 2). A trial is one expensive run (an oedometric
// path A-B-C) given as a callback, so the method is designed for few trials:
//   1. an initial design in the normalised box (centre + corners of its inner 20-80 % part; a half fraction
//      beyond three parameters), skipped where earlier trials already lie;
//   2. per target, a polynomial surface of its transformed output (quadratic with cross terms when the trials
//      allow, else with squares only, else linear) fitted by least squares (GSL gsl_multifit_linear);
//   3. the predicted loss minimised in the box by Nelder–Mead (GSL nmsimplex2) from the best trials;
//   4. `parallel` new trials at the minima of the full and of the reduced surface, then refit, until the best
//      trial meets every target, max_trials is reached, or two rounds bring no improvement.
// Loss: the weighted mean of squared normalised residuals r = (f(y) - f(t)) / s, with f = ln(1 + .) and
// s = ln(1 + tol) for relative targets (counts), f = identity and s = tol otherwise: |r| <= 1 is "within
// tolerance". Every trial is logged (a CSV rewritten atomically after each batch); a rerun reuses the logged
// trials, so a killed calibration resumes.
#pragma once
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace cp {

struct CalibParameter {
  std::string key;        // e.g. "crushing.sigma_lim0"
  double lo = 0, hi = 1;  // box
  bool log = false;       // normalised in ln(value)
  // The key's unit and meaning (the job file's schema: app/job_file.cpp), for the trial log's column metadata.
  std::string unit = "-", description;
  double to_value(double u) const;  // u in [0, 1] -> value
  double to_unit(double v) const;
};

struct CalibTarget {
  std::string name;       // output name, e.g. "A.events", "B.K0"
  double value = 0;
  double tol = 0;         // relative (relative = true) or absolute tolerance
  bool relative = false;
  double weight = 1;
  std::string source;     // where the value comes from (documentation)
  double residual(double y) const;  // normalised residual r (see above); NaN y -> large
};

struct CalibTrial {
  int index = 0;
  std::vector<double> params;               // values (not normalised)
  std::map<std::string, double> outputs;    // every output of the run, by name
  double wall_s = 0;
  double loss = 0;                          // filled by the driver
  bool met = false;
};

using CalibRunner = std::function<std::map<std::string, double>(int index, const std::vector<double>& params)>;

struct CalibrationSpec {
  std::vector<CalibParameter> params;
  std::vector<CalibTarget> targets;
  int max_trials = 24;
  int parallel = 2;
  double min_distance = 0.03;  // normalised distance below which a proposal counts as an existing trial
  std::string log_csv;         // trial log (resumable); empty: none
  void validate() const;       // throws InputError
};

struct CalibrationResult {
  std::vector<CalibTrial> trials;
  int best = -1;                       // index into trials
  std::vector<double> predicted_best;  // the surface's minimiser at the end (values)
  double predicted_loss = 0;
  std::string stop_reason;
};

// Loss of one trial's outputs against the targets (weighted mean of r^2) and whether every |r| <= 1.
double calibration_loss(const CalibrationSpec& s, const std::map<std::string, double>& out, bool* all_met = nullptr);

// A fitted polynomial surface of one scalar over the normalised box.
struct ResponseSurface {
  int order = 2;                 // 1 linear, 2 squares only, 3 full quadratic
  std::vector<double> coef;
  double rms = 0;                // residual rms of the fit
  double eval(const std::vector<double>& u) const;
  static int terms(int order, int p);
  static ResponseSurface fit(const std::vector<std::vector<double>>& u, const std::vector<double>& y, int order);
};

CalibrationResult run_calibration(const CalibrationSpec& spec, const CalibRunner& run,
                                  const std::function<void(const std::string&)>& log = {});

// Trial log I/O: a results table (solver/io/results_table.hpp: <stem>.csv, .json, .h5; `path` is the CSV) with the
// columns index, the parameters by key (their units from CalibParameter), loss, met, wall_s, then every output by
// name (docs/outputs.md); the CSV is what a rerun reads back.
void write_calibration_log(const CalibrationSpec& s, const std::vector<CalibTrial>& trials, const std::string& path);
std::vector<CalibTrial> read_calibration_log(const CalibrationSpec& s, const std::string& path);  // missing: empty

}  // namespace cp
