#include "app/jobs.hpp"
#include "app/output_folder.hpp"
#include "app/run_log.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "solver/io/checkpoint.hpp"
#include "solver/io/frames.hpp"
#include "solver/io/history.hpp"
#include "solver/io/io_util.hpp"
#include "solver/io/lammps_io.hpp"
#include "probes/envelope.hpp"
#include "probes/paths.hpp"
#include "probes/probe_store.hpp"
#include "solver/crushing/crushing.hpp"
#include <cstdlib>

namespace cp {

namespace {
// A run job keeps the last state that passed the guards at most this many steps old (a copy of the state:
// about 0.1 % of the stepping time on the small specimen).
constexpr uint64_t kGuardSnapshotSteps = 5000;
double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

void Progress::begin(const std::string& name, uint64_t max) {
  stage = name;
  max_steps = max;
  t_start = now_s();
  last_print = -1;
  steps0 = UINT64_MAX;
}

void Progress::report(const Simulation&, const State& s, double target) {
  const double t = now_s();
  if (last_print >= 0 && t - last_print < 1.0) return;
  last_print = t;
  if (steps0 == UINT64_MAX) steps0 = s.step;
  double err = 0;
  for (int a = 0; a < 3; ++a) err = std::max(err, target > 0 ? std::abs(s.stress[a] - target) / target : 0.0);
  // ETA: from the stress still to go while loading towards the target, else an upper bound from the step limit.
  const double el = t - t_start, sps = (s.step - steps0) / std::max(el, 1e-9);
  const double f = target > 0 ? std::clamp(s.mean_stress() / target, 0.0, 1.0) : 0.0;
  std::string eta = (f > 0.05 && f < 0.99) ? fmt::format("ETA ~{:.0f}s", el * (1 - f) / f)
                                          : fmt::format("ETA <={:.0f}s", sps > 0 ? (max_steps - (s.step - steps0)) / sps : 0.0);
  fmt::print(stderr,
             "[{}] step {:>8}  t={:.3e}s  s=({:.3f},{:.3f},{:.3f}) MPa  err={:5.2f}%  ufr={:.1e}  n={:.4f}  Z={:.2f}  N={}  "
             "elapsed {:.0f}s {}\n",
             stage, s.step, s.time, s.stress[0] * 1e-6, s.stress[1] * 1e-6, s.stress[2] * 1e-6, 100 * err, s.ufr,
             s.porosity, s.coordination, s.particles, el, eta);
}

std::string specimen_label(const JobConfig& c, uint64_t n0) {
  if (c.checkpoint.empty()) return c.specimen.preset;
  for (const char* p : {"tiny", "small", "mid", "large"})
    if (preset_grains(p) == n0) return p;
  return "custom";
}

Simulation generated_specimen(const JobConfig& c) {
  Simulation sim = c.about("specimen.preset", [&] { return generated_specimen(c.specimen, c.material, c.walls, c.solver); });
  sim.guard.snapshot_steps = kGuardSnapshotSteps;
  return sim;
}

FileSettings file_settings(const JobConfig& c) {
  FileSettings f;
  f.source = c.source;
  f.set = c.set;
  f.checkpoint_key = "job.checkpoint";
  f.solver = c.solver;
  f.material = c.material;
  f.walls = c.walls;
  f.crushing = c.crushing;
  f.threads = c.threads;
  return f;
}

Simulation prepare_specimen(const JobConfig& c, HistoryWriter* hist, std::string* handover) {
  if (!c.checkpoint.empty()) {
    HandedOver h = open_checkpoint(c.checkpoint, file_settings(c));
    std::string rec;
    for (const std::string& a : h.applied) {
      fmt::print(stderr, "[checkpoint] {}\n", a);
      rec += (rec.empty() ? "" : "; ") + a;
    }
    if (handover) *handover = rec;
    return std::move(h.sim);
  }
  Simulation sim = generated_specimen(c);
  Progress pg;
  std::string stage;
  const ConfinementResult r = confine(sim, c.confinement, c.stage_check_interval(),
                                      [&](const Simulation& s, const State& m, const std::string& name) {
                                        if (name != stage) pg.begin(stage = name, c.confinement.max_steps);
                                        pg.report(s, m, c.confinement.pressure);
                                        if (hist) hist->add(name, m);
                                      });
  fmt::print(stderr, "[compaction] {} after {} steps\n", r.compaction.reason, r.compaction.steps);
  fmt::print(stderr, "[hold] {} after {} steps; peak stress {:+.4f} % of the target\n", r.hold.reason, r.hold.steps,
             100 * r.overshoot);
  if (apply_fragment_mass_scaling(sim, c.crushing))
    fmt::print(stderr, "[crushing] fragment mass scaling below r = {:.4e} m (time step kept at {:.3e} s)\n",
               sim.prm.mass_floor_radius, sim.dt);
  return sim;
}

// Draws a figure with one of the paper_figures scripts (Debian's /usr/bin/python3); a failure only warns.
bool plot_figure(const std::string& script, const std::vector<std::string>& args) {
  std::string cmd = "/usr/bin/python3 '" + std::string(CRUSHPROBE_SOURCE_DIR) + "/paper_figures/" + script + "'";
  for (const auto& a : args) cmd += " '" + a + "'";
  cmd += " >/dev/null";
  if (std::system(cmd.c_str()) == 0) return true;
  fmt::print(stderr, "plot skipped: '{}' failed\n", cmd);
  return false;
}

static void write_crush_events(const CrushModel& m, const std::string& stem) {
  ResultsTable t;
  std::vector<double> col[11];
  for (const auto& e : m.events()) {
    const double v[11] = {(double)e.step, e.time, (double)e.id, (double)e.generation, e.x[0], e.x[1], e.x[2],
                          e.radius, e.force, e.limit_force, e.mass_lost};
    for (int k = 0; k < 11; ++k) col[k].push_back(v[k]);
  }
  const char* names[11] = {"step", "time", "id", "generation", "x", "y", "z", "radius", "force", "limit_force", "mass_lost"};
  for (int k = 0; k < 11; ++k) t.add(names[k], col[k]);
  t.write(stem);
}

static std::map<std::string, std::string> provenance(const JobConfig& c, const std::string& handover = "") {
  std::map<std::string, std::string> p{{"job_source", c.source}, {"job_kind", c.kind}, {"config", c.raw}, {"command", c.command}};
  if (!handover.empty()) p["state_handover"] = handover;
  return p;
}

// kind = "triaxial": the drained compression of paper Fig. 5a on a specimen packed to a relative density.
static int run_triaxial_job(const JobConfig& c) {
  const double t0 = now_s();
  const Simulation loose = generated_specimen(c);
  TriaxialResult res;
  Simulation sim = prepare_triaxial_specimen(loose, c.triaxial, c.confinement, res,
                                             [](const std::string& s) { fmt::print(stderr, "{}\n", s); });
  std::unique_ptr<CrushModel> crush;
  if (c.triaxial_crushable) {
    crush = std::make_unique<CrushModel>(c.crushing.params);
    sim.hook = crush.get();
  }
  write_checkpoint(sim, c.output + "/packed.h5", provenance(c));
  Progress pg;
  pg.begin("triaxial", c.triaxial.max_steps);
  run_triaxial(sim, c.triaxial, res, [&](const Simulation& s, const State& m) { pg.report(s, m, 0); });
  res.curve.attrs["e_min"] = fmt::format("{}", res.e_min);
  res.curve.attrs["e_max"] = fmt::format("{}", res.e_max);
  res.curve.attrs["e0"] = fmt::format("{}", res.e0);
  res.curve.attrs["relative_density"] = fmt::format("{}", res.dr);
  res.curve.attrs["packing_friction"] = fmt::format("{}", res.packing_friction);
  res.curve.attrs["mu"] = fmt::format("{}", c.material.mu);
  res.curve.write(c.output + "/triaxial");
  fmt::print("drained triaxial compression at {:.0f} kPa, axial strain rate {} /s, {} grains{}\n", 1e-3 * c.triaxial.cell_pressure,
             c.triaxial.rate, sim.p.size(), crush ? fmt::format(", crushable ({} events)", crush->total_events()) : ", uncrushable");
  fmt::print("specimen: e_min {:.4f}, e_max {:.4f}, e0 {:.4f}, Dr {:.3f} (packing friction {:.3f}; grain friction {})\n", res.e_min,
             res.e_max, res.e0, res.dr, res.packing_friction, c.material.mu);
  fmt::print("peak friction angle {:.2f} deg at axial strain {:.4f}; critical-state (last 20 %) {:.2f} deg\n", res.phi_peak_deg,
             res.ea_peak, res.phi_cs_deg);
  fmt::print("maximum dilatancy rate -dev/dea = {:.3f} (dilatancy angle {:.2f} deg)\n", res.max_dilatancy, res.psi_max_deg);
  if (plot_figure("plot_triaxial.py", {c.output + "/triaxial.csv", c.output + "/triaxial.png"})) fmt::print("wrote {}/triaxial.png\n", c.output);
  fmt::print("wrote {}/triaxial.csv, triaxial.h5, packed.h5; wall-clock {:.1f} s\n", c.output, now_s() - t0);
  return 0;
}

namespace {
// Resume phases (issue 15): <output>/resume/phase names the last phase whose state and outputs are complete:
// "prepared" (resume/prepared.h5 and history.csv: the confined or handed-over specimen) or "initial"
// (the probes' initial state, initial_state_path(), and every output written before the probes), or
// "point_<name>" (an oedometric path after that point: point_<name>.h5, resume/oedometer.txt, resume/events.txt).
// A resumed run continues from there, or from a later periodic checkpoint.h5 inside the path (PathCheckpoint below);
// the runs are deterministic, so it writes the same bytes an uninterrupted run would. The phase file also holds the
// history's row count at that phase: history.csv may already hold later rows.
std::string read_phase(const std::string& dir, size_t* rows = nullptr) {
  std::ifstream in(dir + "/resume/phase");
  std::string p;
  size_t n = SIZE_MAX;
  in >> p >> n;
  if (rows) *rows = n;
  return p;
}
void write_phase(const std::string& dir, const std::string& phase, size_t rows) {
  std::filesystem::create_directories(dir + "/resume");
  io::write_text_atomic(dir + "/resume/phase", fmt::format("{} {}\n", phase, rows), "resume phase");
}
// The checkpoint of the probes' initial state: an envelope probed at a point of its oedometric path starts from
// that point's checkpoint (point_<X>.h5, written by the path: the same state, so no copy); any other envelope from
// initial.h5.
std::string initial_state_path(const JobConfig& c) {
  return c.oedometer ? c.output + "/point_" + c.oedo.probe_at + ".h5" : c.output + "/initial.h5";
}
// The Table-2 row of a checkpoint (crushprobe table2, and the points a resumed path has passed): the state with its
// forces, and its crushing counters when the job that wrote it had a [crushing] section.
namespace {
// A checkpoint's state with its forces, and its crushing model (counters restored) when the job that wrote it had a
// [crushing] section.
struct CheckpointState {
  Simulation sim;
  JobConfig job;
  std::unique_ptr<CrushModel> crush;
};
CheckpointState read_state(const std::string& path) {
  CheckpointState st;
  read_checkpoint(st.sim, path);
  st.sim.init();
  st.sim.compute_forces();
  st.job = job_of_checkpoint(path);
  if (st.job.crushing.enabled) {
    st.crush = std::make_unique<CrushModel>(st.job.crushing.params);
    st.crush->restore(read_checkpoint_extra(path, "crushing"));
  }
  return st;
}
}  // namespace
Table2Row table2_row_of(const std::string& path, const std::string& point) {
  const CheckpointState st = read_state(path);
  return table2_row(st.sim, st.crush.get(), point, st.job.crushing.grading);
}
std::string handover_of(const std::string& checkpoint) {
  const auto prov = read_checkpoint_provenance(checkpoint);
  return prov.count("state_handover") ? prov.at("state_handover") : "";
}

// A periodic checkpoint of a running oedometric path (issue 15: job.checkpoint_interval, run --resume). The state is
// checkpoint.h5 itself; its /extra arrays, written with it (one atomic file), hold everything else the path's
// continuation depends on: "resume_run" (format version, step, the history's row count), the path's record
// (OedometerResume::arrays: point, stage, stage progress, leg result, path table), "crushing" and "resume_events"
// (the crushing model's counters and events so far) and, with [output] frames, "resume_frames" (the series so far).
// Random draws are functions of (seed, stream, id) and fragment ids come from the state's next_id: no stream
// position to keep.
constexpr int kRunCheckpointVersion = 1;
struct PathCheckpoint {
  std::string file;
  uint64_t step = 0;
  size_t history_rows = 0;
  OedometerResume path;
  std::vector<CrushEvent> events;
  FrameWriter::State frames;
  std::vector<CheckpointArray> arrays(const OedometerResume& r, const CrushModel* crush, bool with_frames) const {
    CheckpointArray run;
    run.name = "resume_run";
    run.description = "a periodic checkpoint of a running path: crushprobe run --resume continues from it";
    run.labels = {"format_version", "step", "history_rows"};
    run.units = {"1", "1", "1"};
    run.values = {(double)kRunCheckpointVersion, (double)step, (double)history_rows};
    std::vector<CheckpointArray> a = {run};
    for (CheckpointArray& x : r.arrays()) a.push_back(std::move(x));
    if (crush) {
      a.push_back(CrushModel::saved_array(crush->save()));
      a.push_back(crush_events_array("resume_events", crush->events()));
    }
    if (with_frames) {
      CheckpointArray f;
      f.name = "resume_frames";
      f.description = "the frame series so far (solver/io/frames.hpp FrameWriter::State::values)";
      f.values = frames.values();
      a.push_back(std::move(f));
    }
    return a;
  }
};

// The job's checkpoint.h5 when a resume from `phase` should continue from it: written by this run (same job text
// and command), and inside the leg or hold that follows the phase's point (an older one, before the phase, is
// passed over). Malformed records are refused naming the file (InputError).
bool path_checkpoint_of(const JobConfig& c, const std::string& phase, PathCheckpoint& out) {
  const std::string file = c.output + "/checkpoint.h5";
  if (!std::filesystem::exists(file) || !has_checkpoint_extra(file, "resume_run")) return false;
  const auto prov = read_checkpoint_provenance(file);
  auto same = [&](const char* k, const std::string& v) { return prov.count(k) && prov.at(k) == v; };
  if (!same("config", c.raw) || !same("command", c.command)) {
    fmt::print(stderr, "[resume] {} is of another run (job text or command differ): not resumed from\n", file);
    return false;
  }
  const std::vector<double> run = read_checkpoint_extra(file, "resume_run");
  if (run.size() != 3 || run[0] != kRunCheckpointVersion)
    throw InputError(file + ": cannot resume: extra/resume_run: not format version " + std::to_string(kRunCheckpointVersion));
  PathCheckpoint k;
  k.file = file;
  k.step = (uint64_t)run[1];
  k.history_rows = (size_t)run[2];
  if (!k.path.read_arrays(file) || k.path.in_stage == 0) return false;
  if (k.path.next_point >= c.oedo.points.size())
    throw InputError(fmt::format("{}: cannot resume: extra/resume_path: point {} is not on the path ({} points)", file, k.path.next_point,
                                 c.oedo.points.size()));
  size_t phase_next = 0;
  if (phase != "prepared") {
    OedometerResume at_point;
    at_point.load(c.output + "/resume/oedometer.txt");
    phase_next = at_point.next_point;
  }
  if (k.path.next_point != phase_next) return false;  // a checkpoint before the phase's point
  if (has_checkpoint_extra(file, "resume_events")) k.events = crush_events_of_array(read_checkpoint_extra(file, "resume_events"), file);
  if (has_checkpoint_extra(file, "resume_frames")) k.frames = FrameWriter::State::from_values(read_checkpoint_extra(file, "resume_frames"), file);
  out = std::move(k);
  return true;
}

int run_job_phases(const JobConfig& c, Simulation& sim, HistoryWriter& hist, std::string& handover, const std::string& phase,
                   double t0);
}  // namespace

int report_error(const std::exception& e) {
  if (dynamic_cast<const InputError*>(&e)) {
    fmt::print(stderr, "crushprobe: error: {}\n", e.what());
    return 2;
  }
  if (dynamic_cast<const RunFault*>(&e)) {
    fmt::print(stderr, "crushprobe: run stopped: {}\n", e.what());
    return 3;
  }
  if (const auto* i = dynamic_cast<const Interrupted*>(&e)) {
    fmt::print(stderr, "crushprobe: {}; rerun the same command to resume\n", e.what());
    return 128 + i->signal;
  }
  fmt::print(stderr, "crushprobe: internal error: {}\n", e.what());
  return 1;
}

int run_job(const JobConfig& job, bool resume) {
  const double t0 = now_s();
  JobConfig cfg = job;
  // The command that started the run, recorded in its checkpoints: a resumed run keeps the original one (run.json),
  // so that it writes the bytes of an uninterrupted run.
  cfg.command = resume ? manifest_command(cfg.output) : command_line();
  if (cfg.command.empty()) cfg.command = command_line();
  const JobConfig& c = cfg;
  HistoryWriter hist(c.output + "/history", c.solver.density_scale);
  std::string handover;
  Simulation sim;
  int resumed = 0;
  std::string phase;
  if (resume) {
    const std::string st = manifest_status(c.output);
    manifest_config(c.output, &resumed);
    ++resumed;
    if (st == "complete") {
      fmt::print("{}: the run is complete; nothing to resume\n", c.output);
      return 0;
    }
    phase = read_phase(c.output);
  }
  // A state read from a checkpoint is handed over before anything is written (its errors are bad input).
  if (!c.checkpoint.empty() && phase.empty()) sim = prepare_specimen(c, &hist, &handover);
  {  // the folder is made here so that a refusal names the job file's key and line
    std::error_code ec;
    std::filesystem::create_directories(c.output, ec);
    if (ec) c.fail("job.output", "cannot create directory '" + c.output + "': " + ec.message());
  }
  OutputFolder folder(c.output);  // the lock: a second writer is refused here
  folder.start(c.command, c.source, c.kind, c.raw, resumed);
  if (!resume) std::filesystem::remove_all(c.output + "/resume");
  const RunLog log(c.output);  // everything printed from here on is also in <output>/log.crushprobe
  OutputFolder& out = folder;
  // From here on every error is reported while the log is open (issue 16: the log holds the run's last line too),
  // with the exit codes of main().
  try {
    try {
      log_banner(command_line(), c.source, c.threads);
      if (const int n = folder.remove_stale_temporaries()) fmt::print(stderr, "[output] removed {} temporaries of a killed run\n", n);
      if (resume)
        fmt::print(stderr, "[resume] {} (resume {} of this folder)\n", phase.empty() ? "from the start" : "from phase " + phase, resumed);
      const int rc = c.kind == "triaxial" ? run_triaxial_job(c) : run_job_phases(c, sim, hist, handover, phase, t0);
      if (rc == 0) {
        std::filesystem::remove_all(c.output + "/resume");
        std::filesystem::remove(c.output + "/interrupted.h5");  // a state of an earlier interruption, now passed
      }
      out.finish(rc == 0 ? "complete" : "failed", rc == 0 ? "" : "the run stopped early (see log.crushprobe)");
      return rc;
    } catch (RunFault& f) {
      std::string msg = f.what();
      if (f.last_good) {
        std::vector<CheckpointArray> extra;
        if (!f.last_good_hook.empty()) extra.push_back(CrushModel::saved_array(f.last_good_hook));
        auto prov = provenance(c, handover);
        prov["fault"] = msg;
        write_checkpoint(*f.last_good, c.output + "/last_good.h5", prov, extra);
        msg += fmt::format("; last good state (step {}) in {}/last_good.h5", f.last_good->step_count, c.output);
      }
      out.finish("failed", msg);
      fmt::print(stderr, "crushprobe: run stopped: {}; outputs in {} marked failed (run.json)\n", msg, c.output);
      return 3;
    } catch (const Interrupted& e) {
      const std::string how = "crushprobe run --resume " + c.output;
      const std::string from = read_phase(c.output);
      out.finish("incomplete", e.what(), how);
      fmt::print(stderr, "crushprobe: {}; outputs in {} marked incomplete; resume with: {} (continues from {})\n", e.what(), c.output,
                 how, from.empty() ? "the start" : "phase " + from);
      return 128 + e.signal;
    }
  } catch (const std::exception& e) {
    try {
      out.finish("failed", e.what());
    } catch (const std::exception&) {
      // the manifest cannot be written either: the error to report is the first one
    }
    return report_error(e);
  }
}

namespace {
int run_job_phases(const JobConfig& c, Simulation& sim, HistoryWriter& hist, std::string& handover, const std::string& phase,
                   double t0) {
  namespace fs = std::filesystem;
  EnvelopeSpec es = c.envelope;
  const bool from_initial = phase == "initial" && c.kind == "envelope";
  const bool from_point = phase.rfind("point_", 0) == 0;
  size_t phase_rows = SIZE_MAX;
  read_phase(c.output, &phase_rows);
  const std::string point_file = from_point ? c.output + "/" + phase + ".h5" : "";
  // A periodic checkpoint inside the leg or hold after the phase's point continues the path from there.
  PathCheckpoint ck;
  const bool from_checkpoint = (from_point || phase == "prepared") && path_checkpoint_of(c, phase, ck);
  auto resume_from = [&](const std::string& file, size_t rows) {
    read_checkpoint(sim, file);
    sim.init();
    handover = handover_of(file);
    hist.load_csv();
    if (hist.rows().size() < rows && rows != SIZE_MAX)
      throw InputError(fmt::format("{}: cannot resume: {} rows, the resumed state needs {}", hist.csv_path(), hist.rows().size(), rows));
    hist.keep_first(rows);
  };
  if (from_initial) {
    resume_from(initial_state_path(c), phase_rows);
  } else if (from_checkpoint) {
    resume_from(ck.file, ck.history_rows);
  } else if (from_point) {
    resume_from(point_file, phase_rows);
  } else if (phase == "prepared") {
    resume_from(c.output + "/resume/prepared.h5", phase_rows);
  } else {
    if (c.checkpoint.empty()) sim = prepare_specimen(c, &hist, &handover);
    if (c.kind != "prepare") {
      hist.write();
      fs::create_directories(c.output + "/resume");
      write_checkpoint(sim, c.output + "/resume/prepared.h5", provenance(c, handover));
      write_phase(c.output, "prepared", hist.rows().size());
    }
  }
  // Keep a copy of the last state that passed the guards (written as last_good.h5 on a fault).
  sim.guard.snapshot_steps = kGuardSnapshotSteps;
  std::unique_ptr<CrushModel> crush;
  if (c.crushing.enabled) {
    crush = std::make_unique<CrushModel>(c.crushing.params);
    const std::string from = from_initial ? initial_state_path(c) : from_checkpoint ? ck.file : from_point ? point_file : c.checkpoint;
    if (!from.empty()) {
      try {
        crush->restore(read_checkpoint_extra(from, "crushing"));
      } catch (const InputError&) {
        // a checkpoint of an uncrushed specimen: counters start at zero
      }
    }
    if (from_checkpoint) crush->set_events(ck.events);
    else if (from_point) crush->set_events(load_crush_events(c.output + "/resume/events.txt"));
    sim.hook = crush.get();
  }
  auto summary = [&](const Simulation& s_) {
    const State s = s_.measure();
    fmt::print("specimen: {} grains, cube {:.3f} x {:.3f} x {:.3f} mm, density scaling {}\n", s.particles,
               s.length[0] * 1e3, s.length[1] * 1e3, s.length[2] * 1e3, s_.prm.density_scale);
    fmt::print("stress (MPa): sx {:.4f}  sy {:.4f}  sz {:.4f}\n", s.stress[0] * 1e-6, s.stress[1] * 1e-6, s.stress[2] * 1e-6);
    fmt::print("porosity {:.4f}  coordination {:.3f} (mechanical {:.3f})  ufr {:.2e}  contacts {}\n", s.porosity,
               s.coordination, s.mech_coordination, s.ufr, s.contacts);
    fmt::print("steps {}  simulated time {:.4e} s  dt {:.3e} s  wall-clock {:.1f} s\n", s.step, s.time, s_.dt, now_s() - t0);
  };
  if (c.kind == "prepare") {
    hist.write();
    write_checkpoint(sim, c.output + "/confined.h5", provenance(c, handover));
    write_lammps_data(sim, c.output + "/confined.data");
    write_lammps_dump(sim, c.output + "/confined.dump", false);
    summary(sim);
    fmt::print("wrote {}/confined.h5, confined.data, confined.dump, history.csv, history.h5\n", c.output);
    return 0;
  }
  if (!from_initial && (c.kind == "oedometer" || (c.kind == "envelope" && c.oedometer))) {
    OedometerSpec o = c.oedo;
    if (c.kind == "envelope") {  // the path up to the probed point only
      const size_t k = std::find(o.names.begin(), o.names.end(), o.probe_at) - o.names.begin();
      o.points.resize(k + 1);
      o.names.resize(k + 1);
    }
    Progress pg;
    pg.begin("oedometer", o.max_steps);
    // Resume after a finished point: the path's record, and the rows printed for the points already passed; from a
    // periodic checkpoint, its record of the point in progress on top.
    OedometerResume rs;
    if (from_point) {
      rs.load(c.output + "/resume/oedometer.txt");
      for (OedometerPoint& p : rs.done) {
        p.checkpoint = c.output + "/point_" + p.name + ".h5";
        if (crush) p.proximity = c.output + "/proximity_" + p.name;
        p.row = table2_row_of(p.checkpoint, p.name);
      }
      fmt::print(stderr, "[resume] the path goes on after point {} ({} history rows kept)\n", rs.done.back().name, hist.rows().size());
    }
    if (from_checkpoint) {
      const std::vector<OedometerPoint> done = rs.done;
      rs = ck.path;
      rs.done = done;
      fmt::print(stderr, "[resume] from checkpoint.h5 at step {}: {} {}, step {} of it ({} history rows kept)\n", sim.step_count,
                 rs.in_stage == 1 ? "leg to" : "hold at", o.names[rs.next_point], rs.stage.steps, hist.rows().size());
    }
    // The frame series goes on where the resumed state was (frames written after it by the killed run are dropped).
    std::unique_ptr<FrameWriter> frames;
    if (c.out.frames().any()) {
      fs::create_directories(c.output + "/frames");
      frames = std::make_unique<FrameWriter>(c.output + "/frames", "path", c.out.frames());
      frames->attach(sim);
      const std::string kept = c.output + "/resume/frames.txt";
      if (from_checkpoint) frames->restore(ck.frames);
      else if (from_point && fs::exists(kept)) frames->restore(FrameWriter::State::load(kept));
      else if (from_point) fmt::print(stderr, "[resume] no record of the frame series (resume/frames.txt): the series restart here\n");
      else frames->snapshot(sim);
    }
    ResultsTable path;
    std::vector<OedometerPoint> pts;
    // Periodic checkpoints at the first check past each multiple of the interval: the same steps in a resumed run.
    uint64_t last_checkpoint = (from_point || from_checkpoint) && rs.last_checkpoint ? rs.last_checkpoint : sim.step_count;
    rs.on_point = [&](OedometerResume& r) {  // a resume phase after every point
      if (crush) save_crush_events(c.output + "/resume/events.txt", crush->events());
      if (frames) frames->state().save(c.output + "/resume/frames.txt");
      r.last_checkpoint = last_checkpoint;
      r.save(c.output + "/resume/oedometer.txt");
      hist.write();
      write_phase(c.output, "point_" + r.done.back().name, hist.rows().size());
    };
    rs.on_check = [&](OedometerResume& r) {  // inside a leg or hold: the state and everything its continuation needs
      if (c.checkpoint_interval == 0 || sim.step_count / c.checkpoint_interval <= last_checkpoint / c.checkpoint_interval) return;
      last_checkpoint = r.last_checkpoint = sim.step_count;
      hist.write();  // at least the rows the checkpoint counts (a resumed run keeps that many)
      PathCheckpoint k;
      k.step = sim.step_count;
      k.history_rows = hist.rows().size();
      if (frames) k.frames = frames->state();
      write_checkpoint(sim, c.output + "/checkpoint.h5", provenance(c, handover), k.arrays(r, crush.get(), frames != nullptr));
      fmt::print(stderr, "[checkpoint] step {}: {} {}, step {} of it: {}/checkpoint.h5\n", sim.step_count, r.in_stage == 1 ? "leg to" : "hold at",
                 o.names[r.next_point], r.stage.steps, c.output);
    };
    try {
      pts = run_oedometer(sim, crush.get(), o, c.crushing.grading, c.output, provenance(c, handover), &path,
                          [&](const Simulation& s, const State& m) {
                            pg.report(s, m, 0);
                            hist.add("oedometer", m);
                          },
                          c.kind == "oedometer" || c.kind == "envelope" ? &rs : nullptr);
    } catch (const Interrupted& e) {  // the state at the signal, for inspection or as a job.checkpoint (issue 15)
      std::vector<CheckpointArray> extra;
      if (crush) extra.push_back(CrushModel::saved_array(crush->save()));
      auto prov = provenance(c, handover);
      prov["interrupted"] = e.what();
      write_checkpoint(sim, c.output + "/interrupted.h5", prov, extra);
      fmt::print(stderr, "[interrupt] the state at step {} is in {}/interrupted.h5\n", sim.step_count, c.output);
      throw;
    }
    path.write(c.output + "/oedometer_path");
    hist.write();
    if (crush) write_crush_events(*crush, c.output + "/crushing_events");
    if (frames) {
      frames->snapshot(sim);
      if (crush) frames->write_events(crush->events());
      sim.observer = nullptr;
      fmt::print("wrote {}/frames/: {} particle and {} contact frames of the path (path_*.pvd, path.dump)\n", c.output,
                 frames->particle_frames(), frames->contact_frames());
    }
    fmt::print("{:<8}{}   wall-clock\n", "", Table2Row::header());
    for (const auto& p : pts) fmt::print("{:<8}{}   {:.0f} s\n", specimen_label(c, p.row.n0), p.row.format(), p.wall_clock_s);
    for (const auto& p : pts)
      if (!p.proximity.empty()) {
        fmt::print("point {} proximity to crushing: {}\n", p.name, format_proximity(p.proximity_counts, p.row.n));
        plot_figure("plot_proximity.py", {p.proximity + ".csv", p.proximity + ".png", "--label", "point " + p.name});
      }
    if (!pts.empty() && !pts.back().failed.empty()) {
      fmt::print(stderr, "crushprobe: run stopped before point {}: {} (outputs so far in {})\n", pts.back().name, pts.back().failed,
                 c.output);
      return 3;
    }
    if (c.kind == "oedometer") {
      summary(sim);
      fmt::print("wrote {}/point_*.h5, oedometer_path.csv/.h5, crushing_events.csv, history.csv\n", c.output);
      return 0;
    }
  }
  // envelope
  if (!from_initial) {
    hist.write();
    if (!c.oedometer) {  // else the probed point's checkpoint is the initial state (initial_state_path)
      std::vector<CheckpointArray> extra;
      if (crush) extra.push_back(CrushModel::saved_array(crush->save()));
      write_checkpoint(sim, initial_state_path(c), provenance(c, handover), extra);
    }
    write_phase(c.output, "initial", hist.rows().size());
  }
  sim.prm.threads = 1;
  const double tp = now_s();
  es.probe.heartbeat_s = c.out.heartbeat_s;
  es.store = c.output + "/resume/probes";  // finished probes, read back by run --resume
  fs::create_directories(es.store);
  if (from_initial) {
    size_t kept = 0;
    for (const auto& e : fs::directory_iterator(es.store)) kept += e.path().extension() == ".txt";
    if (kept) fmt::print(stderr, "[resume] {} finished probes kept in resume/probes are read back, not run again\n", kept);
  }
  if (c.out.probe_frames && c.out.frames().any()) {
    fs::create_directories(c.output + "/frames");
    es.probe.frames = c.out.frames();
    es.probe.frames_dir = c.output + "/frames";
  }
  const Envelope env = run_envelope(sim, es, crush.get(), [&](int done, int total) {
    const double el = now_s() - tp;
    fmt::print(stderr, "[envelope] probes {}/{}  elapsed {:.0f}s  ETA {:.0f}s\n", done, total, el, el / done * (total - done));
  });
  // The direction column of every envelope table: alpha in the Rendulic plane, the Lode angle theta in the deviatoric.
  const bool deviatoric = es.plane == "deviatoric";
  const char* dir_col = deviatoric ? "theta_sigma_deg" : "alpha_sigma_deg";
  ResultsTable t = env.table();
  t.attrs["density_scale"] = fmt::format("{}", sim.prm.density_scale);
  t.attrs["mass_floor_radius"] = fmt::format("{}", sim.prm.mass_floor_radius);
  t.attrs["damping"] = fmt::format("{}", sim.prm.damping);
  const CrushParams& cp = c.crushing.params;
  t.attrs["crushing"] = c.crushing.enabled ? fmt::format("sigma_lim0={} m={} var={} split={}", cp.sigma_lim0, cp.m, cp.var, cp.split) : "off";
  if (!handover.empty()) t.attrs["state_handover"] = handover;
  t.write(c.output + "/envelope");
  const ResultsTable sm = env.summary();
  sm.write(c.output + "/envelope_summary");
  {  // stress histories of every probe (paper Fig. 13): model 0 reference, 1 non-crushable, 2 elastic
    std::vector<double> col[7];
    for (const auto& p : env.probes) {
      const ProbeResult* r[3] = {&p.ref, &p.ep, &p.el};
      for (int m = 0; m < 3; ++m)
        for (const auto& h : r[m]->history) {
          col[0].push_back(r[m]->alpha_deg), col[1].push_back(m);
          for (int q = 0; q < 5; ++q) col[2 + q].push_back(h[q]);
        }
    }
    ResultsTable ht;
    const char* hn[7] = {dir_col, "model", "time", "sx", "sy", "sz", "events"};
    for (int q = 0; q < 7; ++q) ht.add(hn[q], col[q]);
    ht.attrs["model"] = "0 reference, 1 non-crushable, 2 elastic";
    ht.attrs["units"] = "time [s], sx sy sz [Pa], events: crushing events since the probe started";
    ht.write(c.output + "/probe_histories");
  }
  {  // every breakage event of the reference probes (paper Fig. 12): order within its probe, where, when, why
    std::vector<double> col[13];
    for (const auto& p : env.probes)
      for (size_t k = 0; k < p.ref.crush_log.size(); ++k) {
        const CrushEvent& e = p.ref.crush_log[k];
        const double v[13] = {p.ref.alpha_deg, (double)(k + 1), (double)e.step, e.time, (double)e.id, (double)e.generation,
                              e.x[0], e.x[1], e.x[2], e.radius, e.force, e.limit_force, e.mass_lost};
        for (int q = 0; q < 13; ++q) col[q].push_back(v[q]);
      }
    ResultsTable et;
    const char* en[13] = {dir_col, "order", "step", "time", "id", "generation", "x", "y", "z", "radius", "force",
                          "limit_force", "mass_lost"};
    for (int q = 0; q < 13; ++q) et.add(en[q], col[q]);
    et.attrs["units"] = "step: from the probe's start; time [s]; x y z radius [m]; force limit_force [N]; mass_lost [kg]";
    et.attrs["box_lo"] = fmt::format("{:.9g} {:.9g} {:.9g}", sim.wall_pos[0], sim.wall_pos[2], sim.wall_pos[4]);
    et.attrs["box_hi"] = fmt::format("{:.9g} {:.9g} {:.9g}", sim.wall_pos[1], sim.wall_pos[3], sim.wall_pos[5]);
    et.attrs["grains"] = fmt::format("{}", sim.p.size());
    et.write(c.output + "/probe_crushing_events");
  }
  const State s = sim.measure();
  fmt::print("initial state: {} grains, s = ({:.3f}, {:.3f}, {:.3f}) MPa, porosity {:.4f}\n", s.particles,
             s.stress[0] * 1e-6, s.stress[1] * 1e-6, s.stress[2] * 1e-6, s.porosity);
  const char* names[4] = {"total", "elastic", "plastic-uncrushable", "plastic-crushing"};
  for (int k = 0; k < 4; ++k) {
    fmt::print("{:>20}: |de{}| truncated-cosine fit A = {:.3e} +- {:.1e}, peak at {} = {:.1f} +- {:.1f} deg", names[k],
               deviatoric ? "_dev" : "", sm.cols[1][k], sm.cols[2][k], deviatoric ? "theta" : "alpha", sm.cols[3][k], sm.cols[4][k]);
    if (k >= 2) fmt::print("; flow direction {:.1f} deg (scatter {:.1f}, {} probes)", sm.cols[7][k], sm.cols[8][k], (int)sm.cols[9][k]);
    if (k >= 2 && deviatoric) fmt::print(", de_vol/|de_dev| {:.3f}", sm.cols[10][k]);
    fmt::print("\n");
  }
  uint64_t ev = 0, flagged = 0;
  auto norm = [](const std::array<double, 3>& e) { return std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]); };
  std::string per;
  for (const auto& p : env.probes) {
    ev += p.ref.crush_events;
    const bool avalanche = p.ref.crush_events > 0.01 * env.grains;
    const bool bad = !p.ref.equilibrated || p.ref.overshoot || p.ref.mass_lost_fraction > 1e-3 || avalanche;
    flagged += bad;
    per += fmt::format(" {:.1f}:{}/{:.1f}{}", p.ref.alpha_deg, p.ref.crush_events, norm(p.ref.dstrain) / norm(p.el.dstrain), bad ? "!" : "");
  }
  fmt::print("per probe ({}: events / |de|/|de_e|, ! = flagged):{}\n", deviatoric ? "theta" : "alpha", per);
  fmt::print("crushing events in reference probes: {}; probes flagged (not equilibrated, overshoot, mass lost > 0.1 %, > 1 % of grains broken): {}\n", ev, flagged);
  // The energy ledger (probe.energy_ledger; solver/energy.hpp): per model, the largest closure error of its probes
  // relative to their boundary work, and the dissipation by mechanism summed over the directions.
  if (!env.probes.empty() && env.probes[0].ref.has_energy) {
    const char* mname[3] = {"reference", "non-crushable", "elastic"};
    for (int m = 0; m < 3; ++m) {
      double worst = 0, fr = 0, dm = 0, cr = 0, w = 0, worst_alpha = 0;
      for (const auto& p : env.probes) {
        const ProbeResult& r = m == 0 ? p.ref : m == 1 ? p.ep : p.el;
        if (!r.has_energy) continue;
        const double cl = std::abs(r.energy.closure_relative());
        if (!(cl <= worst)) worst = cl, worst_alpha = r.alpha_deg;
        fr += r.energy.friction, dm += r.energy.damping, cr += r.energy.crushing, w += std::abs(r.energy.work);
      }
      fmt::print("energy ({}): closure error at most {:.3f} % of the boundary work (alpha {:.1f} deg); over the {} directions "
                 "sum |W| {:.4e} J, dissipated by sliding {:.4e} J, damping {:.4e} J, crushing {:.4e} J\n",
                 mname[m], 100 * worst, worst_alpha, env.probes.size(), w, fr, dm, cr);
    }
  }
  const size_t nprobes = 3 * env.probes.size();
  fmt::print("{} probes in {:.1f} s ({:.2f} s per probe); total wall-clock {:.1f} s\n", nprobes, now_s() - tp,
             (now_s() - tp) / nprobes, now_s() - t0);
  if (plot_figure(deviatoric ? "plot_deviatoric.py" : "plot_envelope.py", {c.output + "/envelope.csv", c.output + "/envelope.png"}))
    fmt::print("wrote {}/envelope.png\n", c.output);
  fmt::print("wrote {}/envelope.csv, envelope.h5, envelope_summary.csv, history.csv; the probes' initial state is {}\n", c.output,
             initial_state_path(c));
  return 0;
}

}  // namespace

int run_table2(const std::vector<std::string>& checkpoints, const std::string& gsd_dir) {
  std::vector<std::string> rows;  // every checkpoint is read before anything is printed or written
  std::vector<CheckpointState> states;
  for (const auto& path : checkpoints) {
    const auto prov = read_checkpoint_provenance(path);
    const std::string point = prov.count("point") ? prov.at("point") : "-";
    CheckpointState st = read_state(path);
    rows.push_back(fmt::format("{:<24}{}", std::filesystem::path(path).filename().string(),
                               table2_row(st.sim, st.crush.get(), point, st.job.crushing.grading).format()));
    if (!gsd_dir.empty()) states.push_back(std::move(st));
  }
  fmt::print("{:<24}{}\n", "checkpoint", Table2Row::header());
  for (const std::string& r : rows) fmt::print("{}\n", r);
  if (!gsd_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(gsd_dir, ec);
    if (ec) throw InputError("--gsd " + gsd_dir + ": " + ec.message());
    for (size_t i = 0; i < states.size(); ++i) {
      const std::string stem = gsd_dir + "/gsd_" + std::filesystem::path(checkpoints[i]).stem().string();
      const CheckpointState& st = states[i];
      write_gsd(st.sim, st.crush ? st.crush->mass_lost() : 0.0, st.job.crushing.grading, stem);
      fmt::print("wrote {}.csv, {}.h5\n", stem, stem);
    }
  }
  return 0;
}

int run_proximity(const std::string& checkpoint, const std::string& stem_in, const std::vector<std::string>& split_test,
                  size_t grains, uint64_t hold_steps) {
  std::vector<SplitVariant> variants;
  for (const std::string& s : split_test) {  // refused before any work, naming the option
    SplitVariant v{s.substr(0, s.find(':'))};
    try {
      split_pattern(v.split);
      if (s.find(':') != std::string::npos) {
        size_t used = 0;
        const std::string num = s.substr(s.find(':') + 1);
        try {
          v.inset = std::stod(num, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (num.empty() || used != num.size() || !(v.inset >= 0 && v.inset < 0.5))
          throw InputError("fragment_inset after ':' must be a number in [0, 0.5) (got '" + num + "')");
      }
    } catch (const InputError& e) {
      throw InputError(std::string("--split-test: ") + e.what());
    }
    variants.push_back(v);
  }
  Simulation sim;
  read_checkpoint(sim, checkpoint);
  sim.init();
  sim.compute_forces();
  const JobConfig c = job_of_checkpoint(checkpoint);
  if (!c.crushing.enabled) throw InputError(checkpoint + ": key 'crushing': the state's job had no [crushing] section (no strengths)");
  const CrushModel crush(c.crushing.params);
  std::string stem = stem_in;
  if (stem.empty()) {
    const std::filesystem::path p(checkpoint);
    stem = (p.parent_path() / ("proximity_" + p.stem().string())).string();
  }
  const auto counts = write_proximity(sim, crush, stem);
  fmt::print("{}: {}\n", checkpoint, format_proximity(counts, sim.p.size()));
  plot_figure("plot_proximity.py", {stem + ".csv", stem + ".png", "--label", std::filesystem::path(checkpoint).stem().string()});
  fmt::print("wrote {}.csv, {}.h5, {}.png\n", stem, stem, stem);
  if (!split_test.empty()) {
    const std::vector<BranchingMeans> m = write_split_branching(sim, c.crushing.params, variants, grains, hold_steps, stem + "_split_test");
    for (size_t k = 0; k < m.size(); ++k) {
      fmt::print("split {}: one of the {} grains closest to failing, broken alone, makes {:.3f} other grains fail at once", split_test[k], grains, m[k].at_once);
      if (hold_steps) fmt::print(", {:.3f} within a {}-step hold, {:.3f} at its end", m[k].within_hold, hold_steps, m[k].at_hold_end);
      fmt::print(" (means)\n");
    }
    fmt::print("wrote {}_split_test.csv, {}_split_test.h5\n", stem, stem);
  }
  return 0;
}

// Microseconds per step of each phase (StepProfile), per thread; the step's rest is run_stage's own work.
static void print_profile(const StepProfile& pr) {
  const double us = pr.steps ? 1e6 / double(pr.steps) : 0;
  fmt::print("  profile ({} steps, {} builds), us/step: step {:.1f} = neighbour builds {:.1f} + parallel region + serial tail {:.1f} + servo {:.1f} + hook {:.1f} + observer {:.1f}\n",
             pr.steps, pr.builds, pr.total * us, pr.build * us, pr.tail * us, pr.servo * us, pr.hook * us, pr.observer * us);
  for (int t = 0; t < pr.threads && t < StepProfile::kThreads; ++t) {
    const StepProfile::Thread& h = pr.th[t];
    fmt::print("    thread {}: fork {:.1f}, frames {:.1f}, pairs {:.1f}, walls {:.1f}, barrier wait {:.1f}, gather+integrate {:.1f}, join wait {:.1f}\n", t,
               h.fork * us, h.halo * us, h.pairs * us, h.walls * us, h.barrier * us, h.gather * us, h.join * us);
  }
}

int run_bench(const std::string& preset, double pressure, uint64_t steps, const std::string& threads,
              const std::string& checkpoint, bool profile, bool oedometer, double skin, const std::string& halo) {
  Simulation base;
  if (!checkpoint.empty()) {  // the state as it is
    try {
      read_checkpoint(base, checkpoint);
    } catch (const InputError& e) {
      throw InputError(std::string("--checkpoint: ") + e.what());  // name the option, as every command-line refusal
    }
    base.prm.threads = 1;
    if (skin >= 0) base.prm.skin = skin;
    base.init();
  } else {  // the default job's specimen of that preset, confined
    JobConfig c = parse_job_file(default_config_text(), "<embedded default>");
    c.specimen.n_grains = preset_grains(preset);
    c.specimen.preset = preset;
    c.confinement.pressure = pressure;
    c.threads = c.solver.threads = 1;
    base = prepare_specimen(c, nullptr);
  }
  // --oedometer: the paper's path instead of a hold: z strain-controlled at the path's rate, lateral walls
  // fixed, grains crushing (the checkpoint's strengths and [crushing] law), from the checkpoint's state.
  std::unique_ptr<CrushModel> crush;
  double oedo_rate = 0;
  if (oedometer) {
    if (checkpoint.empty()) throw InputError("--oedometer: needs --checkpoint (a state with strengths, e.g. point_A.h5)");
    const JobConfig c = job_of_checkpoint(checkpoint);
    if (!c.crushing.enabled) throw InputError("--oedometer: the checkpoint's job has no [crushing] section (no strengths)");
    crush = std::make_unique<CrushModel>(c.crushing.params);
    pressure = base.wall_stress(2);
    oedo_rate = c.oedo.rate;
  }
  std::stringstream ss(threads);
  std::string tok;
  if (oedometer)
    fmt::print("bench: oedometric path with crushing from {:.2f} MPa, {} grains, dt {:.3e} s, skin {:.3e} m, {} steps at {} /s\n",
               pressure * 1e-6, base.p.size(), base.dt, base.skin(), steps, oedo_rate);
  else
  fmt::print("bench: {} grains at {:.2f} MPa, dt {:.3e} s, skin {:.3e} m, {} steps, servo holding all walls\n",
             base.p.size(), pressure * 1e-6, base.dt, base.skin(), steps);
  {
    const KernelCalibration& cal = kernel_calibration();
    std::string times;
    for (KernelIsa isa : {KernelIsa::Baseline, KernelIsa::Avx2, KernelIsa::Avx512})
      if (cal.seconds[(int)isa] > 0) times += fmt::format(" {} {:.0f} us", to_string(isa), 1e6 * cal.seconds[(int)isa]);
    fmt::print("pair kernel: {} ({}{}{})\n", to_string(cal.chosen), cal.source, times.empty() ? "" : ":", times);
  }
  double first = 0;
  while (std::getline(ss, tok, ',')) {
    const int nt = std::stoi(tok);
    Simulation s = base;
    s.set_threads(nt);
    s.halo = halo == "frames" ? Simulation::Halo::Frames : halo == "shared" ? Simulation::Halo::Shared : Simulation::Halo::Auto;
    Stage hold = isotropic_stage(pressure, -1, steps);
    hold.min_steps = steps;
    hold.check_interval = steps;
    std::unique_ptr<CrushModel> cm;
    if (crush) {  // each thread count from the same state, with a fresh copy of the model
      cm = std::make_unique<CrushModel>(*crush);
      s.hook = cm.get();
      hold = Stage{};
      hold.name = "oedometer_bench";
      hold.axis[2].mode = AxisControl::Mode::Strain;
      hold.axis[2].rate = oedo_rate;
      hold.max_steps = hold.min_steps = steps;
      hold.check_interval = 100;
    }
    s.run_stage(Stage{hold});  // warm-up: caches, neighbour lists
    const uint64_t rb0 = s.rebuilds(), eb0 = s.extended_builds(), hs0 = s.steps_timed_halo(), hf0 = s.steps_with_frames();
    const double t = now_s();
    s.run_stage(hold);
    const double el = now_s() - t;
    const State m = s.measure();
    const double ps = double(s.p.size()) * steps / el;
    if (first == 0) first = ps;
    fmt::print("threads {}: {:.3e} particle-steps/s, {:.3e} contact-steps/s, {:.1f} us/step, {} rebuilds ({} extended), {} listed pairs for {} "
               "contacts, speed-up {:.2f}, {} kernel{}\n",
               nt, ps, double(m.contacts) * steps / el, 1e6 * el / steps, s.rebuilds() - rb0, s.extended_builds() - eb0, s.neighbour_pairs(), m.contacts, ps / first,
               to_string(s.kernel_isa()),
               cm ? fmt::format(", {} breakages, sz {:.2f} MPa", cm->total_events(), 1e-6 * s.wall_stress(2)) : "");
    if (nt > 1 && s.halo == Simulation::Halo::Auto)  // (each force evaluation counts: about one per step)
      fmt::print("  halo auto: the threads' frames in {} of {} force evaluations\n", s.steps_with_frames() - hf0, s.steps_timed_halo() - hs0);
    if (profile) {  // the same steps again, timed by phase
      StepProfile pr;
      s.profile = &pr;
      s.run_stage(hold);
      s.profile = nullptr;
      print_profile(pr);
    }
    if (nt > 1) {  // where the load balance put the threads' blocks (solver/forces.cpp)
      std::string b;
      for (size_t t = 0; t + 1 < s.thread_blocks().size(); ++t)
        b += fmt::format("{}thread {}: {} grains", t ? ", " : "", t, s.thread_blocks()[t + 1] - s.thread_blocks()[t]);
      fmt::print("  blocks by measured speed: {}\n", b);
    }
  }
  return 0;
}

}  // namespace cp
