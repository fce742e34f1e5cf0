// `crushprobe calibrate FILE.toml`: Table 1 of the paper is unknown, so the model parameters (contact friction
// mu, sigma_lim0, var, m, ...) are calibrated against its Table 2 (mid specimen: events, particle counts by
// generation, porosity and K0 at A, B, C). FILE is an oedometer job file plus a [calibration] section:
//   [calibration]
//   targets = "table2_mid_targets.toml"   # [[target]] name, value, tol, relative, weight (relative to FILE)
//   max_trials = 24                       # trials in all (logged ones included)
//   parallel = 2                          # trials at once, one thread each
//   parameters = [ { key = "crushing.sigma_lim0", lo = 6e8, hi = 1e9, log = true }, ... ]
// One trial = the compacted specimen (prepared once, frictionless) held at the trial's friction, then the
// oedometric path of [oedometer] with the trial's crushing parameters. The search is probes/calibration.hpp
// (response surfaces + GSL Nelder–Mead). Outputs in job.output: compacted.h5, trial_NN/ (checkpoints,
// proximity, path), calibration_trials.csv (every trial; a rerun resumes from it), calibration_best.toml.
#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <mutex>

#include "app/jobs.hpp"
#include "app/output_folder.hpp"
#include "probes/calibration.hpp"
#include "probes/paths.hpp"
#include "solver/crushing/crushing.hpp"
#include "solver/io/checkpoint.hpp"
#include "solver/io/io_util.hpp"

namespace cp {

namespace fs = std::filesystem;

namespace {

void apply_parameter(const std::string& key, double v, Simulation& sim, CrushParams& cp) {
  if (key == "crushing.sigma_lim0") cp.sigma_lim0 = v;
  else if (key == "crushing.var") cp.var = v;
  else if (key == "crushing.m") cp.m = v;
  else if (key == "crushing.truncation") cp.truncation = v;
  else if (key == "material.mu") for (auto& m : sim.materials) m.mu = v;
  else if (key == "material.G") for (auto& m : sim.materials) m.G = v;
}

}  // namespace

// Every output of a Table-2 row, named "<point>.<quantity>".
std::map<std::string, double> table2_outputs(const std::vector<OedometerPoint>& pts) {
  std::map<std::string, double> o;
  for (const auto& p : pts) {
    if (!p.failed.empty()) continue;  // not reached: its targets count as missed
    const Table2Row& r = p.row;
    auto g = [&](size_t k) { return k < r.by_generation.size() ? (double)r.by_generation[k] : 0.0; };
    const std::string x = p.name + ".";
    o[x + "events"] = (double)r.events;
    o[x + "N"] = (double)r.n;
    o[x + "gen1"] = g(0), o[x + "gen2"] = g(1), o[x + "gen3"] = g(2);
    o[x + "sz"] = r.sz, o[x + "sx"] = r.sx, o[x + "sy"] = r.sy;
    o[x + "K0"] = r.sz > 0 ? 0.5 * (r.sx + r.sy) / r.sz : 0;
    o[x + "n"] = r.porosity, o[x + "n_mc"] = r.porosity_mc;
    o[x + "ig"] = r.grading_index, o[x + "mass_lost"] = r.mass_lost_fraction;
    o[x + "overshoot"] = p.overshoot;
  }
  return o;
}

int run_calibrate(const JobConfig& c0) {
  if (!c0.calibration) throw InputError(c0.source + ": key 'calibration': missing section (crushprobe calibrate needs one)");
  CalibrationSpec spec = c0.calib;
  const TargetsFile tf = c0.about("calibration.targets", [&] { return load_targets(c0.calib_targets); });
  spec.targets = tf.targets;
  // Each target names a point of the job's oedometric path (a missing point is missed by every trial).
  for (size_t i = 0; i < spec.targets.size(); ++i) {
    const std::string point = spec.targets[i].name.substr(0, spec.targets[i].name.find('.'));
    if (std::find(c0.oedo.names.begin(), c0.oedo.names.end(), point) == c0.oedo.names.end())
      throw InputError(schema::key_message(tf.source, tf.set, "target[" + std::to_string(i) + "].name",
                                           "point " + point + " is not on the path of " + c0.source + " (oedometer.points: A.." +
                                               c0.oedo.names.back() + ")"));
  }
  c0.about("calibration", [&] { spec.validate(); });
  std::error_code ec;
  fs::create_directories(c0.output, ec);
  if (ec) c0.fail("job.output", "cannot create directory '" + c0.output + "': " + ec.message());
  // The compacted specimen (frictionless compaction only; each trial holds it at its own friction).
  const std::string compacted = c0.output + "/compacted.h5";
  Simulation base;
  if (fs::exists(compacted)) {
    read_checkpoint(base, compacted);
    fmt::print(stderr, "calibrate: reusing {}\n", compacted);
  } else {
    base = generated_specimen(c0);
    const StageResult r = compact(base, c0.confinement, c0.stage_check_interval());
    fmt::print(stderr, "calibrate: compaction {} after {} steps\n", r.reason, r.steps);
    write_checkpoint(base, compacted, {{"config", c0.raw}, {"command", command_line()}, {"prepared", "calibrate " + c0.source + ": compacted specimen"}});
  }
  base.prm.threads = 1;
  std::mutex out_mu;
  const CalibRunner runner = [&](int index, const std::vector<double>& params) {
    Simulation sim = base;
    JobConfig c = c0;
    for (size_t i = 0; i < params.size(); ++i) apply_parameter(spec.params[i].key, params[i], sim, c.crushing.params);
    c.material = sim.materials[0];
    sim.set_threads(1);
    sim.init();
    confinement_hold(sim, c.confinement, c.stage_check_interval());
    apply_fragment_mass_scaling(sim, c.crushing);
    CrushModel crush(c.crushing.params);
    sim.hook = &crush;
    const std::string dir = c0.output + fmt::format("/trial_{:02d}", index);
    fs::create_directories(dir);
    ResultsTable path;
    const auto pts = run_oedometer(sim, &crush, c.oedo, c.crushing.grading, dir,
                                   {{"job_source", c.source}, {"config", c.raw}, {"command", command_line()},
                                    {"prepared", fmt::format("calibrate {}: trial {}", c.source, index)}},
                                   &path);
    path.write(dir + "/oedometer_path");
    std::map<std::string, double> out = table2_outputs(pts);
    {
      std::lock_guard<std::mutex> lk(out_mu);
      fmt::print("{:<10}{}\n", fmt::format("trial {}", index), Table2Row::header());
      for (const auto& p : pts) fmt::print("{:<10}{}\n", specimen_label(c, p.row.n0), p.row.format());
      std::fflush(stdout);
    }
    return out;
  };
  const CalibrationResult res = run_calibration(spec, runner, [](const std::string& s) {
    fmt::print("{}\n", s);
    std::fflush(stdout);
  });
  const CalibTrial& b = res.trials.at(res.best);
  fmt::print("calibrate: {} after {} trials; best trial {} (loss {:.3f}{}):\n", res.stop_reason, res.trials.size(), b.index,
             b.loss, b.met ? ", every target met" : "");
  std::string best = fmt::format("# calibrate {}: best of {} trials (trial {}, loss {:.4f}); {}\n", c0.source, res.trials.size(),
                                 b.index, b.loss, res.stop_reason);
  for (size_t i = 0; i < spec.params.size(); ++i) {
    fmt::print("  {} = {:.6g}\n", spec.params[i].key, b.params[i]);
    best += fmt::format("{} = {:.6g}\n", spec.params[i].key, b.params[i]);
  }
  best += "# target, value, crushprobe, normalised residual (|r| <= 1: within tolerance)\n";
  for (const auto& t : spec.targets) {
    const auto it = b.outputs.find(t.name);
    const double y = it == b.outputs.end() ? NAN : it->second;
    fmt::print("  {:<12} target {:>10.4g}  got {:>10.4g}  r = {:+.2f}\n", t.name, t.value, y, t.residual(y));
    best += fmt::format("# {:<12} {:>10.4g} {:>10.4g} {:+.2f}\n", t.name, t.value, y, t.residual(y));
  }
  io::write_text_atomic(c0.output + "/calibration_best.toml", best, "calibration result");
  fmt::print("wrote {}/calibration_trials.csv, calibration_best.toml, trial_NN/\n", c0.output);
  return 0;
}

}  // namespace cp
