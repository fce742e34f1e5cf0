// `crushprobe calibrate FILE.toml`: Table 1 of the paper is unknown, so sigma_lim0 is calibrated so that the
// oedometric path reaches point A with the paper's number of crushing events (Table 2: mid, 218 at 31.5 MPa).
// Events decrease monotonically with sigma_lim0; Brent's method (GSL) finds the root of
// f(x) = ln(events(e^x) + 1) - ln(target + 1) in x = ln sigma_lim0, each evaluation one oedometric run from
// the same confined specimen. Porosity and K0 at A, and points B and C, are then independent checks.
#include <fmt/core.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>

#include "app/jobs.hpp"
#include "probes/paths.hpp"
#include "solver/crushing/crushing.hpp"
#include "solver/io/checkpoint.hpp"

namespace cp {

namespace {
struct CalibCtx {
  const Simulation* base;
  JobConfig cfg;
  double target_events;
  std::map<double, Table2Row> evaluated;
  int evals = 0;
};

Table2Row oedometer_to_A(CalibCtx& k, double sigma) {
  int trial = 0;
#pragma omp critical(calib)
  {
    trial = k.evaluated.count(sigma) ? -1 : k.evals++;
  }
  if (trial < 0) return k.evaluated.at(sigma);  // GSL re-evaluates the bracket ends
  Simulation s = *k.base;
  JobConfig c = k.cfg;
  c.crush.sigma_lim0 = sigma;
  c.oedo.points.resize(1);
  c.oedo.names.resize(1);
  CrushModel crush(c.crush);
  s.hook = &crush;
  const auto t0 = std::chrono::steady_clock::now();
  const std::string dir = c.output + fmt::format("/trial_{:02d}", trial);
  std::filesystem::create_directories(dir);
  const auto pts = run_oedometer(s, &crush, c, dir, nullptr);
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
#pragma omp critical(calib)
  {
    fmt::print("calibrate: trial {} sigma_lim0 = {:.4e} Pa -> events {}, n = {:.4f}, sx/sz = {:.3f}  ({:.0f} s)\n", trial,
               sigma, pts[0].row.events, pts[0].row.porosity, 0.5 * (pts[0].row.sx + pts[0].row.sy) / pts[0].row.sz, el);
    std::fflush(stdout);
    k.evaluated[sigma] = pts[0].row;
  }
  return pts[0].row;
}

double f_root(double x, void* p) {
  auto& k = *static_cast<CalibCtx*>(p);
  const Table2Row r = oedometer_to_A(k, std::exp(x));
  return std::log(double(r.events) + 1.0) - std::log(k.target_events + 1.0);
}
}  // namespace

int run_calibrate(const JobConfig& c0, double target_events, double lo, double hi, int max_iter) {
  if (!c0.crushing) throw InputError(c0.source + ": key 'crushing': calibration needs a [crushing] section");
  if (!c0.oedometer) throw InputError(c0.source + ": key 'oedometer': calibration needs an [oedometer] section");
  if (!(lo > 0 && hi > lo)) throw InputError("calibrate: need 0 < --lo < --hi");
  std::filesystem::create_directories(c0.output);
  Simulation base = prepare_specimen(c0, nullptr);
  write_checkpoint(base, c0.output + "/confined.h5", {{"config", c0.raw}});
  CalibCtx k{&base, c0, target_events, {}, 0};
  k.cfg.progress_interval = std::max<uint64_t>(k.cfg.progress_interval, 4000);
  gsl_set_error_handler_off();
  // The two bracket ends run concurrently (one thread each); Brent's steps then use all threads.
  double flo = 0, fhi = 0;
  base.set_threads(1);
#pragma omp parallel sections num_threads(2)
  {
#pragma omp section
    flo = f_root(std::log(lo), &k);
#pragma omp section
    fhi = f_root(std::log(hi), &k);
  }
  base.set_threads(c0.threads);
  if (flo * fhi > 0) {
    fmt::print("calibrate: the bracket [{:.3e}, {:.3e}] does not contain the target ({} events): f = {:.3f}, {:.3f}\n", lo, hi,
               target_events, flo, fhi);
    return 1;
  }
  gsl_function F{&f_root, &k};
  gsl_root_fsolver* s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  gsl_root_fsolver_set(s, &F, std::log(lo), std::log(hi));
  double x = 0;
  for (int it = 0; it < max_iter; ++it) {
    gsl_root_fsolver_iterate(s);
    x = gsl_root_fsolver_root(s);
    const double a = gsl_root_fsolver_x_lower(s), b = gsl_root_fsolver_x_upper(s);
    // Events are integers: stop when within 5 % of the target or when the bracket is narrower than 1 %.
    const Table2Row r = oedometer_to_A(k, std::exp(x));
    if (std::abs(double(r.events) - target_events) <= 0.05 * target_events || b - a < 0.01) break;
  }
  gsl_root_fsolver_free(s);
  const double best = std::exp(x);
  fmt::print("calibrate: sigma_lim0 = {:.4e} Pa after {} oedometric runs\n", best, k.evals);
  // Independent check: the whole path A-B-C with the calibrated value.
  Simulation sim = base;
  JobConfig c = c0;
  c.crush.sigma_lim0 = best;
  CrushModel crush(c.crush);
  sim.hook = &crush;
  ResultsTable path;
  const auto pts = run_oedometer(sim, &crush, c, c.output, &path);
  path.write(c.output + "/oedometer_path");
  fmt::print("{:<8}{}   wall-clock\n", "", Table2Row::header());
  for (const auto& p : pts) fmt::print("{:<8}{}   {:.0f} s\n", specimen_label(c, p.row.n0), p.row.format(), p.wall_clock_s);
  return 0;
}

}  // namespace cp
