// Response envelopes (paper §3.1, Figs 6–7): N stress-probe directions, each run as a parallel probe on the
// reference, non-crushable and elastic models; magnitudes and directions of every strain component
// (eqs 10, 18); truncated-cosine fits of magnitude vs direction (Calvetti et al. 2003) and the plastic flow
// direction of each mechanism with its scatter. In the Rendulic plane (the paper's), or in the deviatoric plane
// at fixed p (issue 17: directions are Lode angles theta, strains projected on the plane, probes/deviatoric.hpp).
#pragma once
#include <array>
#include <string>
#include <vector>

#include "probes/probe.hpp"
#include "solver/io/results_table.hpp"

namespace cp {

struct EnvelopeSpec {
  // "rendulic": directions are alpha in the Rendulic plane (probe.convention); "deviatoric": Lode angles theta of
  // true-triaxial probes at fixed p (each probe's convention becomes "deviatoric").
  std::string plane = "rendulic";
  int directions = 16;
  double first_deg = 0;
  // Further directions probed besides the regular ones, e.g. DC (purely deviatoric compression, 125.26 deg in
  // the Rendulic convention: dsz = -2 dsx), where the paper finds the largest plastic strains (§4.2).
  std::vector<double> extra_deg = {125.26};
  std::vector<double> angles() const;  // regular + extra, ascending in [0, 360)
  ProbeSpec probe;
  bool run_reference = true, run_noncrushable = true, run_elastic = true;
  int threads = 1;  // probes run concurrently, each single-threaded: results do not depend on it
  // A folder (issue 15, `run --resume`): each finished probe is kept there (probes/probe_store.hpp), and a probe
  // found there is read back instead of run again. Empty: none.
  std::string store;
};

// Truncated cosine y(a) = max(0, A cos(a - a0) + B), fitted by GSL nonlinear least squares.
struct CosineFit {
  double A = 0, a0_deg = 0, B = 0;
  double sA = 0, sa0_deg = 0, sB = 0;  // standard errors from the covariance, scaled by the residual variance
  bool ok = false;
};
CosineFit fit_truncated_cosine(const std::vector<double>& alpha_deg, const std::vector<double>& y);

// Mean direction of a set of strain vectors (Rendulic plane), weighted by magnitude, over the probes whose
// magnitude exceeds `threshold` x the largest; scatter is the weighted circular standard deviation.
struct FlowDirection {
  double mean_deg = 0, scatter_deg = 0;
  int used = 0;
};
FlowDirection flow_direction(const std::vector<double>& der, const std::vector<double>& dez, double threshold = 0.1);

// The rows of envelope_summary.csv (and of the campaign summary): for each strain component, the truncated-cosine
// fit of its Rendulic magnitude over the probe directions and its flow direction. `code` is the component's
// value in the `component` column (attribute component_<code> = name).
struct SummaryComponent {
  int code = 0;
  std::string name;
  std::vector<std::array<double, 3>> de;  // one strain increment per direction of alpha_deg
};
// Columns component, fit_A, fit_A_err, fit_alpha0_deg, fit_alpha0_err_deg, fit_B, fit_B_err,
// flow_direction_deg, flow_scatter_deg, flow_probes_used; one row per component, in the given order.
// plane = "deviatoric": magnitudes, fits and flow directions of the projections on the deviatoric plane over the
// Lode angles, and flow_vol_ratio (the volumetric part per unit deviatoric magnitude of the flow's probes).
ResultsTable summary_rows(const std::vector<double>& alpha_deg, const std::vector<SummaryComponent>& components,
                          const std::string& plane = "rendulic");

struct Envelope {
  std::vector<ParallelProbe> probes;
  std::string plane = "rendulic";      // EnvelopeSpec::plane: the table's direction columns and projections
  size_t grains = 0;                   // grains of the probed state (avalanche threshold: 1 % of them)
  ResultsTable table() const;          // one row per direction
  ResultsTable summary() const;        // fits and flow directions
};

using ProbeProgress = std::function<void(int done, int total)>;
Envelope run_envelope(const Simulation& start, const EnvelopeSpec& spec, const CrushModel* crush,
                      const ProbeProgress& progress = {});

}  // namespace cp
