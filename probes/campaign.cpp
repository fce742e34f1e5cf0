#include "probes/campaign.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

#include "probes/decomposition.hpp"
#include "probes/envelope.hpp"
#include "solver/io/checkpoint.hpp"
#include "solver/guards.hpp"
#include "solver/io/columns.hpp"
#include "solver/io/io_util.hpp"
#include "solver/specimen.hpp"

namespace cp {

namespace fs = std::filesystem;

const char* to_string(TaskModel m) {
  switch (m) {
    case TaskModel::Reference: return "reference";
    case TaskModel::NonCrushable: return "noncrushable";
    case TaskModel::Elastic: return "elastic";
    case TaskModel::LoadUnloadReference: return "load_unload_reference";
    case TaskModel::LoadUnloadNonCrushable: return "load_unload_noncrushable";
    case TaskModel::PureCrushing: return "pure_crushing";
    case TaskModel::PureCrushingProbed: return "pure_crushing_probed";
  }
  return "?";
}
const char* short_tag(TaskModel m) {
  switch (m) {
    case TaskModel::Reference: return "ref";
    case TaskModel::NonCrushable: return "ep";
    case TaskModel::Elastic: return "e";
    case TaskModel::LoadUnloadReference: return "lu_ref";
    case TaskModel::LoadUnloadNonCrushable: return "lu_ep";
    case TaskModel::PureCrushing: return "pure";
    case TaskModel::PureCrushingProbed: return "pure_probed";
  }
  return "?";
}

std::string CampaignTask::file_stem() const {
  std::string s;
  for (char ch : key) s += ch == '/' ? std::string("__") : std::string(1, ch);
  return s;
}

std::vector<CampaignTask> Campaign::tasks() const {
  std::vector<CampaignTask> out;
  for (size_t s = 0; s < states.size(); ++s)
    for (size_t u = 0; u < studies.size(); ++u)
      for (int d = 0; d < directions; ++d)
        for (TaskModel m : models) {
          CampaignTask t;
          t.state = s, t.study = u, t.direction = d, t.model = m;
          t.alpha_deg = std::fmod(first_deg + 360.0 * d / directions, 360.0);  // in [0, 360), as envelope angles()
          // 't' for Lode angles: a folder of Rendulic results is never read back as a deviatoric campaign's
          t.key = fmt::format("{}/{}/{}{:02d}/{}", states[s].name, studies[u].name, plane == "deviatoric" ? 't' : 'a', d, short_tag(m));
          out.push_back(t);
        }
  return out;
}

std::string Campaign::result_path(const CampaignTask& t) const { return output + "/results/" + t.file_stem() + ".csv"; }

// --------------------------------------------------------------------------------------------- results
bool TaskResult::faulted() const {
  const double* f = find("faulted");
  return f && *f != 0;
}
double TaskResult::get(const std::string& name) const {
  if (const double* v = find(name)) return *v;
  if (faulted()) return NAN;
  throw InputError("task " + key + ": no value '" + name + "'");
}
const double* TaskResult::find(const std::string& name) const {
  for (const auto& [k, v] : values)
    if (k == name) return &v;
  return nullptr;
}

void write_task_result(const std::string& path, const TaskResult& r) {
  std::string s = "crushprobe-task,1\nkey," + r.key + "\n";
  for (const auto& [k, v] : r.values) s += k + "," + fmt::format("{:.17g}", v) + "\n";
  if (r.faulted()) {  // one line: the message without line breaks
    std::string d = r.diagnosis;
    std::replace(d.begin(), d.end(), '\n', ' ');
    std::replace(d.begin(), d.end(), '\r', ' ');
    s += "diagnosis," + d + "\n";
  }
  s += fmt::format("end,{}\n", r.values.size());
  io::write_text_atomic(path, s, "task result");
}

std::optional<TaskResult> read_task_result(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::string line;
  if (!std::getline(in, line) || line != "crushprobe-task,1") return std::nullopt;
  if (!std::getline(in, line) || line != "key," + key) return std::nullopt;
  TaskResult r;
  r.key = key;
  while (std::getline(in, line)) {
    const size_t c = line.find(',');
    if (c == std::string::npos) return std::nullopt;
    const std::string name = line.substr(0, c), val = line.substr(c + 1);
    if (name == "diagnosis") {
      r.diagnosis = val;
      continue;
    }
    char* end = nullptr;
    const double v = std::strtod(val.c_str(), &end);
    if (val.empty() || *end) return std::nullopt;
    if (name == "end") {
      if (v != (double)r.values.size() || std::getline(in, line)) return std::nullopt;
      if (r.faulted() && r.diagnosis.empty()) return std::nullopt;  // written together
      return r;
    }
    r.values.emplace_back(name, v);
  }
  return std::nullopt;  // no end line: truncated
}

namespace {
void put_probe(TaskResult& r, const std::string& pre, const ProbeResult& p) {
  auto& v = r.values;
  for (int a = 0; a < 3; ++a) v.emplace_back(pre + "de_" + "xyz"[a], p.dstrain[a]);
  v.emplace_back(pre + "events", (double)p.crush_events);
  v.emplace_back(pre + "mass_lost", p.mass_lost_fraction);
  v.emplace_back(pre + "equilibrated", p.equilibrated ? 1.0 : 0.0);
  v.emplace_back(pre + "overshoot", p.overshoot ? 1.0 : 0.0);
  v.emplace_back(pre + "steps", (double)p.steps);
  v.emplace_back(pre + "sliding_max", (double)p.sliding_contacts_max);
  if (p.avalanche_stopped) v.emplace_back(pre + "avalanche_stopped", 1.0);  // probe.avalanche_fraction (else absent)
  if (p.strain_stopped) v.emplace_back(pre + "strain_stopped", 1.0);        // probe.max_strain (else absent)
  if (p.has_energy) {  // probe.energy_ledger; without it a task file is as before
    for (const EnergyField& f : kEnergyFields) v.emplace_back(pre + "energy_" + f.name, p.energy.*f.value);
    v.emplace_back(pre + "energy_steps", (double)p.energy.steps);
  }
}
// What the tables show of a task's probe (put_probe's values).
ProbeColumns columns_of(const TaskResult& r) {
  ProbeColumns p{{r.get("de_x"), r.get("de_y"), r.get("de_z")}, r.get("events"), r.get("mass_lost"), r.get("equilibrated"),
                 r.get("overshoot"), r.get("steps")};
  p.faulted = r.faulted();
  if (p.faulted) {  // integer columns: -1 = not measured (the probe stopped at its fault); never equilibrated
    for (double* v : {&p.events, &p.steps, &p.overshoot})
      if (std::isnan(*v)) *v = -1;
    p.equilibrated = 0;
  }
  if (p.faulted && !r.find("energy_work")) {  // the ledger's columns of the table show NaN for it
    for (const EnergyField& f : kEnergyFields) p.energy.*f.value = NAN;
  } else if (r.find("energy_work")) {
    p.has_energy = true;
    for (const EnergyField& f : kEnergyFields) p.energy.*f.value = r.get(std::string("energy_") + f.name);
    p.energy.steps = (uint64_t)r.get("energy_steps");
  }
  return p;
}
}  // namespace

TaskResult run_task(const Campaign& c, const CampaignTask& t, const Simulation& state) {
  const CampaignStudy& u = c.studies[t.study];
  Simulation start = state;
  if (u.damping >= 0) start.prm.damping = u.damping;
  start.set_threads(1);
  CrushParams cp = c.crushing.params;
  if (!u.split.empty()) cp.split = u.split;
  std::optional<CrushModel> proto;  // an uncrushable material has no hook (CrushParams would not validate)
  if (c.crushing.enabled) proto.emplace(cp);
  const CrushModel* hook = proto ? &*proto : nullptr;
  ProbeSpec ps = c.probe;
  ps.alpha_deg = t.alpha_deg;
  if (c.plane == "deviatoric") ps.convention = "deviatoric";  // alpha_deg is the Lode angle theta
  TaskResult r;
  r.key = t.key;
  r.values.emplace_back("alpha_deg", t.alpha_deg);
  // The deviatoric tables are the envelope's, whose quality columns need the grains (Rendulic task files unchanged).
  if (c.plane == "deviatoric") r.values.emplace_back("grains", (double)state.p.size());
  const std::array<double, 3> ds = probe_increment(ps, start.measure());
  for (int a = 0; a < 3; ++a) r.values.emplace_back(std::string("dsigma_") + "xyz"[a], ds[a]);
  try {
  switch (t.model) {
    case TaskModel::Reference: put_probe(r, "", run_probe(start, ps, ModelMode::Reference, hook)); break;
    case TaskModel::NonCrushable: put_probe(r, "", run_probe(start, ps, ModelMode::NonCrushable, hook)); break;
    case TaskModel::Elastic: put_probe(r, "", run_probe(start, ps, ModelMode::Elastic, hook)); break;
    case TaskModel::LoadUnloadReference:
    case TaskModel::LoadUnloadNonCrushable: {
      const ModelMode m = t.model == TaskModel::LoadUnloadReference ? ModelMode::Reference : ModelMode::NonCrushable;
      const LoadUnloadResult lu = run_load_unload(start, ps, m, hook);
      put_probe(r, "", lu.load);
      put_probe(r, "unload_", lu.unload);
      for (int a = 0; a < 3; ++a) r.values.emplace_back(std::string("residual_") + "xyz"[a], lu.residual[a]);
      break;
    }
    case TaskModel::PureCrushing:
    case TaskModel::PureCrushingProbed: {
      // The reference probe is rerun here (bit-identical to the "reference" task) for the ids that broke; they are
      // broken in the initial state, or at the end of the non-crushable probe under sigma + ds (probes/methods.hpp).
      const ProbeResult ref = run_probe(start, ps, ModelMode::Reference, hook);
      size_t not_in_state = 0;
      const ProbeResult pc = t.model == TaskModel::PureCrushing ? run_crushing_at_constant_stress(start, ps, cp, ref, &not_in_state)
                                                                : run_crushing_after_probe(start, ps, cp, ref, &not_in_state);
      put_probe(r, "", pc);
      r.values.emplace_back("ref_events", (double)ref.crush_events);
      r.values.emplace_back("fragments_not_rebroken", (double)not_in_state);
      break;
    }
  }
  } catch (const RunFault& e) {
    // A diagnosed fault of this probe is its result (a collapse or blow-up at this state and direction): recorded,
    // the campaign goes on. What the probe measured before stays in the file; what it did not reads as NaN.
    r.values.emplace_back("faulted", 1.0);
    r.values.emplace_back("fault_step", (double)e.step);
    r.values.emplace_back("fault_grain", e.grain == UINT64_MAX ? -1.0 : (double)e.grain);
    r.diagnosis = e.what();
  }
  return r;
}

// ----------------------------------------------------------------------------------------------- runner
namespace {
// The radial path's table (<output>/paths/<state>.csv, Fig. 16): one row per increment, and the confined state and
// the final hold; stored in the state's checkpoint too (extra "radial_path"), so that a state continuing the path
// (prepare.from) starts its table with its predecessor's rows.
const std::vector<std::string> kRadialCols = {"increment", "step", "p", "q", "q_over_p", "sx", "sy", "sz", "ev",
                                              "porosity", "porosity_mc", "grading_index", "particles", "events", "stage_code"};
const char* kStageNames[3] = {"confined", "radial", "hold"};
struct RadialRows {
  std::vector<std::vector<double>> rows;
  void add(const Simulation& sim, const CrushModel* crush, const GradingParams& gp, double increment, int stage) {
    const State m = sim.measure();
    const double lost = crush ? crush->mass_lost() : 0.0, p = m.mean_stress();
    const double q = m.stress[2] - 0.5 * (m.stress[0] + m.stress[1]);
    // q = sz - (sx + sy)/2 (paper §5: the axisymmetric q = s1 - s3, lateral walls averaged); ev = 1 - V/V0 with
    // e_i = 1 - L_i/L0_i (compression positive, as triaxial.csv)
    const double ev = 1 - (1 - m.strain[0]) * (1 - m.strain[1]) * (1 - m.strain[2]);
    rows.push_back({increment, (double)m.step, p, q, p > 0 ? q / p : 0.0, m.stress[0], m.stress[1], m.stress[2], ev, m.porosity,
                    porosity_mass_conserving(sim, m.porosity, lost), grading_index(sim, lost, gp), (double)m.particles,
                    crush ? (double)crush->total_events() : 0.0, (double)stage});
  }
  CheckpointArray saved() const {
    CheckpointArray a{"radial_path", {}, {}, {}, "the radial path of this state from its confinement, row by row (paths/<state>.csv)"};
    for (size_t r = 0; r < rows.size(); ++r)
      for (size_t k = 0; k < kRadialCols.size(); ++k) {
        a.values.push_back(rows[r][k]);
        a.labels.push_back(kRadialCols[k] + "[" + std::to_string(r) + "]");
        a.units.push_back(kRadialCols[k] == "stage_code" ? "1" : find_column(kRadialCols[k])->unit);
      }
    return a;
  }
  void restore(const std::vector<double>& v, const std::string& from) {
    if (v.size() % kRadialCols.size()) throw InputError(from + ": extra 'radial_path' is not a table of " + std::to_string(kRadialCols.size()) + " columns");
    for (size_t i = 0; i < v.size(); i += kRadialCols.size()) rows.emplace_back(v.begin() + (long)i, v.begin() + (long)(i + kRadialCols.size()));
  }
  void write(const std::string& stem, const std::map<std::string, std::string>& attrs) const {
    ResultsTable t;
    t.attrs = attrs;
    std::vector<std::string> stage;
    for (const auto& r : rows) stage.push_back(kStageNames[std::clamp((int)r.back(), 0, 2)]);
    t.add_text("stage", stage);
    for (size_t k = 0; k + 1 < kRadialCols.size(); ++k) {
      std::vector<double> col;
      for (const auto& r : rows) col.push_back(r[k]);
      t.add(kRadialCols[k], col);
    }
    t.write(stem);
  }
};

// The states a rank prepares: those of every chain (a state and the states continuing its path) whose index among
// the chains is rank mod ranks.
std::vector<bool> states_of_rank(const Campaign& c, int rank, int ranks) {
  std::vector<long> chain(c.states.size(), -1);
  long chains = 0;
  for (size_t i = 0; i < c.states.size(); ++i) {
    const long f = c.states[i].preparation.from_index;
    chain[i] = f >= 0 ? chain[(size_t)f] : chains++;
  }
  std::vector<bool> mine(c.states.size());
  for (size_t i = 0; i < c.states.size(); ++i) mine[i] = chain[i] % std::max(ranks, 1) == rank;
  return mine;
}
}  // namespace

void prepare_states(const Campaign& c, int rank, int ranks) {
  const std::vector<bool> mine = states_of_rank(c, rank, ranks);
  for (size_t i = 0; i < c.states.size(); ++i) {
    const CampaignState& s = c.states[i];
    if (!mine[i] || fs::exists(s.checkpoint) || !s.prepare) continue;
    const StatePreparation& q = s.preparation;
    const auto t0 = std::chrono::steady_clock::now();
    std::optional<CrushModel> crush;
    if (q.radial && c.crushing.enabled) crush.emplace(c.crushing.params);
    RadialRows rows;
    double resume_target = 0;  // RadialPathSpec::resume_target_p of a path going on from its partial checkpoint
    Simulation sim;
    const std::string partial = s.checkpoint + ".partial.h5";
    if (q.radial && fs::exists(partial)) {  // a killed preparation: its path goes on from the last increment written
      read_checkpoint(sim, partial);
      sim.init();
      sim.set_threads(c.threads);
      if (crush) crush->restore(read_checkpoint_extra(partial, "crushing"));
      rows.restore(read_checkpoint_extra(partial, "radial_path"), partial);
      // The target of the increment it ended with: if that increment met the stop, only the final hold follows.
      // (A partial of an older binary has none: its path went on with one more increment; stored C0, 16 Dec.)
      if (has_checkpoint_extra(partial, "radial_target")) resume_target = read_checkpoint_extra(partial, "radial_target").at(0);
      fmt::print(stderr, "[campaign] state {}: goes on from {} (increment {})\n", s.name, partial, rows.rows.back()[0]);
    } else if (q.from_index >= 0) {  // the path goes on from the earlier state (prepared before it: the same chain)
      const std::string& from = c.states[(size_t)q.from_index].checkpoint;
      if (!fs::exists(from)) throw InputError(c.source + ": state '" + s.name + "': the state it continues has no checkpoint " + from);
      read_checkpoint(sim, from);
      sim.init();
      sim.set_threads(c.threads);
      if (crush) crush->restore(read_checkpoint_extra(from, "crushing"));
      rows.restore(read_checkpoint_extra(from, "radial_path"), from);
      fmt::print(stderr, "[campaign] state {}: continues the radial path of state {} ({} rows)\n", s.name, q.from, rows.rows.size());
    } else {
      SpecimenSpec spec;
      spec.preset = "custom";
      spec.n_grains = q.grains;
      spec.seed = q.seed;
      SolverParams prm = c.solver;
      prm.threads = c.threads;
      sim = generated_specimen(spec, c.material, c.walls, prm);
      // a line every 10 s or so: a large specimen takes minutes to pack
      auto last = std::chrono::steady_clock::now();
      const ConfinementResult cr = confine(sim, c.confinement, 2000, [&](const Simulation&, const State& m, const std::string& stage) {
        const auto now = std::chrono::steady_clock::now();
        if (std::chrono::duration<double>(now - last).count() < 10) return;
        last = now;
        fmt::print(stderr, "[campaign] state {}: {} step {}, stresses ({:.3g}, {:.3g}, {:.3g}) Pa, porosity {:.4f}, {:.0f} s\n", s.name,
                   stage, m.step, m.stress[0], m.stress[1], m.stress[2], m.porosity,
                   std::chrono::duration<double>(now - t0).count());
      });
      fmt::print(stderr, "[campaign] state {}: confined to {:.4g} Pa ({} / {})\n", s.name, c.confinement.pressure, cr.compaction.reason,
                 cr.hold.reason);
      apply_fragment_mass_scaling(sim, c.crushing);
      sim.reset_reference_lengths();  // the path's strains (ev) from the confined state
      rows.add(sim, nullptr, c.crushing.grading, 0, 0);
    }
    std::vector<CheckpointArray> extra;
    if (q.radial) {
      if (crush) sim.hook = &*crush;
      const double inc0 = rows.rows.empty() ? 0 : rows.rows.back()[0];
      auto last_partial = std::chrono::steady_clock::now();
      RadialPathSpec path = q.path;
      path.resume_target_p = resume_target;
      const RadialPathResult rr = run_radial_path(sim, crush ? &*crush : nullptr, path, c.crushing.grading, [&](const RadialPathResult& r) {
        rows.add(sim, crush ? &*crush : nullptr, c.crushing.grading, inc0 + (double)r.increments, 1);
        // An increment's end is a point the path can go on from: the next increment starts from the state alone.
        const auto now = std::chrono::steady_clock::now();
        if (std::chrono::duration<double>(now - last_partial).count() >= c.prepare_checkpoint_s) {
          std::vector<CheckpointArray> part;
          if (crush) part.push_back(CrushModel::saved_array(crush->save()));
          part.push_back(rows.saved());
          part.push_back(CheckpointArray{"radial_target", {r.target_p}, {"target_p"}, {"Pa"},
                                         "the target mean stress of the increment this partial checkpoint ends with"});
          std::error_code e2;
          fs::create_directories(fs::path(partial).parent_path(), e2);
          const std::string what = "campaign " + c.source + ": state " + s.name + " in preparation (partial)";
          write_checkpoint(sim, partial, {{"command", c.command.empty() ? what : c.command}, {"prepared", what}, {"settings", c.settings}}, part);
          last_partial = now;
        }
        // With its stop beside it: how far the path is (the time to I_G's stop depends on the crushing: no ETA).
        fmt::print(stderr, "[campaign] state {}: increment {}, p {:.4g} Pa{}, q/p {:.3f}, I_G {:.4f}{}, {} grains, {} events, {:.0f} s\n",
                   s.name, inc0 + (double)r.increments, r.p, q.path.p_stop > 0 ? fmt::format(" (stop {:.4g})", q.path.p_stop) : "",
                   r.p > 0 ? r.q / r.p : 0.0, r.grading_index, q.path.ig_stop > 0 ? fmt::format(" (stop {:.4g})", q.path.ig_stop) : "",
                   sim.p.size(), crush ? crush->total_events() : 0, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      });
      sim.hook = nullptr;
      if (crush && q.path.quiet_steps > 0) rows.add(sim, &*crush, c.crushing.grading, inc0 + (double)rr.increments, 2);
      fmt::print(stderr, "[campaign] state {}: radial path eta {} -> p {:.4g} Pa, q/p {:.3f}, I_G {:.4f} ({}, {} increments)\n",
                 s.name, q.path.eta, rr.p, rr.q / rr.p, rr.grading_index, rr.reason, rr.increments);
      if (crush) extra.push_back(CrushModel::saved_array(crush->save()));
      extra.push_back(rows.saved());
    }
    std::error_code ec;
    fs::create_directories(fs::path(s.checkpoint).parent_path(), ec);
    if (q.radial) {  // tables first: the checkpoint, written last, marks the state done
      fs::create_directories(c.output + "/paths", ec);
      rows.write(c.output + "/paths/" + s.name, {{"state", s.name}, {"eta", fmt::format("{}", q.path.eta)}});
      write_gsd(sim, crush ? crush->mass_lost() : 0.0, c.crushing.grading, c.output + "/paths/gsd_" + s.name);
    }
    const std::string what = "campaign " + c.source + ": prepared state " + s.name;
    write_checkpoint(sim, s.checkpoint, {{"command", c.command.empty() ? what : c.command}, {"prepared", what}, {"settings", c.settings}},
                     extra);
    fs::remove(partial, ec);
    fmt::print(stderr, "[campaign{}] prepared state {} -> {} ({:.0f} s)\n", ranks > 1 ? fmt::format(" rank {}", rank) : "", s.name, s.checkpoint,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
}

void write_states_table(const Campaign& c) {
  ResultsTable t;
  std::vector<std::string> names;
  std::vector<std::vector<double>> cols(14);
  size_t gens = 0;
  std::vector<std::vector<uint64_t>> by_gen;
  for (const CampaignState& s : c.states) {
    if (!fs::exists(s.checkpoint)) continue;
    Simulation sim = c.open_state ? c.open_state(s.checkpoint, false) : Simulation{};
    if (!c.open_state) {
      read_checkpoint(sim, s.checkpoint);
      sim.init();
    }
    sim.set_threads(1);
    sim.compute_forces();
    std::optional<CrushModel> crush;
    // A state confined without a radial path has no crushing record: no counters to show.
    if (c.crushing.enabled && has_checkpoint_extra(s.checkpoint, "crushing")) {
      const std::vector<double> saved = read_checkpoint_extra(s.checkpoint, "crushing");
      if (!saved.empty()) {
        crush.emplace(c.crushing.params);
        crush->restore(saved);
      }
    }
    const Table2Row row = table2_row(sim, crush ? &*crush : nullptr, s.name, c.crushing.grading);
    const State m = sim.measure();
    const double p = m.mean_stress(), q = m.stress[2] - 0.5 * (m.stress[0] + m.stress[1]);
    names.push_back(s.name);
    const double vals[14] = {s.prepare && s.preparation.radial ? s.preparation.path.eta : -1, p > 0 ? q / p : 0, row.grading_index, p, q,
                             probe_magnitude(c.probe, m), row.sx, row.sy, row.sz, (double)row.n, (double)row.events, row.porosity,
                             row.porosity_mc, row.mass_lost_fraction};
    for (int k = 0; k < 14; ++k) cols[(size_t)k].push_back(vals[k]);
    by_gen.push_back(row.by_generation);
    gens = std::max(gens, row.by_generation.size());
  }
  t.add_text("state_name", names);
  const char* cn[14] = {"eta_path", "q_over_p", "grading_index", "p", "q", "dsigma", "sx", "sy", "sz", "particles", "events",
                        "porosity", "porosity_mc", "mass_lost_fraction"};
  for (int k = 0; k < 14; ++k) t.add(cn[k], cols[(size_t)k]);
  for (size_t g = 0; g < std::min<size_t>(gens, 9); ++g) {
    std::vector<double> v;
    for (const auto& b : by_gen) {
      double n = 0;  // the 9th column holds the 9th and later generations
      for (size_t h = g; h < (g == 8 ? b.size() : std::min(b.size(), g + 1)); ++h) n += (double)b[h];
      v.push_back(n);
    }
    t.add("particles_gen" + std::to_string(g + 1), v);
  }
  t.attrs["campaign"] = c.name;
  std::error_code ec;
  fs::create_directories(c.output + "/tables", ec);
  t.write(c.output + "/tables/states");
}

// ------------------------------------------------------------------------------------ task assignment
double prior_task_cost(TaskModel m, bool crushing, size_t grains, int fragments) {
  // Seconds per task relative to an elastic probe, measured on the tiny campaign (probes/campaigns/tiny_point.toml:
  // 300 grains at 1 MPa, a strength that breaks grains in every direction; task_durations.csv of a 1-thread
  // run, split 14): non-crushable 1.25, load-unload non-crushable 1.65, reference 2.1, pure crushing 2.8,
  // load-unload reference 3.9. Crushing tasks scale with the fragments of a split (more grains to integrate once
  // a grain broke): 1 + fragments / 28, i.e. 1.5 at 14; the same campaign took 3.6x longer in its crushing
  // tasks with split 57 than with 14 (the factor gives 2.0: the order, not the seconds, is what it is for).
  const double f = 1.0 + std::max(fragments, 0) / 28.0;
  double w = 1.0;
  switch (m) {
    case TaskModel::Elastic: w = 1.0; break;
    case TaskModel::NonCrushable: w = 1.25; break;
    case TaskModel::LoadUnloadNonCrushable: w = 1.65; break;
    case TaskModel::Reference: w = crushing ? 1.4 * f : 1.25; break;
    case TaskModel::PureCrushing: w = 1.9 * f; break;
    case TaskModel::PureCrushingProbed: w = (1.9 + 1.25) * f; break;  // pure crushing + a non-crushable probe
    case TaskModel::LoadUnloadReference: w = crushing ? 2.6 * f : 1.65; break;
  }
  return w * (double)std::max<size_t>(grains, 1);
}

std::vector<double> estimate_task_costs(const std::vector<CampaignTask>& tasks, const std::vector<double>& prior,
                                        const std::map<std::string, double>& measured) {
  if (measured.empty()) return prior;
  // Ratio measured / prior of the finished tasks in each group, most specific first.
  using Key = std::tuple<int, long, long, int>;  // (level, state, study, model); -1: any
  std::map<Key, std::pair<double, double>> sums;  // key -> (measured, prior)
  auto keys = [](const CampaignTask& t) {
    const int m = (int)t.model;
    return std::array<Key, 4>{Key{0, (long)t.state, (long)t.study, m}, Key{1, (long)t.state, -1, m}, Key{2, -1, -1, m}, Key{3, -1, -1, -1}};
  };
  for (size_t k = 0; k < tasks.size(); ++k) {
    const auto it = measured.find(tasks[k].key);
    if (it == measured.end() || !(it->second >= 0) || !(prior[k] > 0)) continue;
    for (const Key& g : keys(tasks[k])) {
      sums[g].first += it->second;
      sums[g].second += prior[k];
    }
  }
  if (sums.empty()) return prior;
  std::vector<double> est(tasks.size());
  for (size_t k = 0; k < tasks.size(); ++k) {
    const auto it = measured.find(tasks[k].key);
    if (it != measured.end() && it->second >= 0) {
      est[k] = it->second;  // a finished task (recomputed only when its file was lost): its own duration
      continue;
    }
    for (const Key& g : keys(tasks[k])) {
      const auto s = sums.find(g);
      if (s != sums.end() && s->second.second > 0) {
        est[k] = prior[k] * s->second.first / s->second.second;
        break;
      }
    }
  }
  return est;
}

std::vector<size_t> longest_first(const std::vector<double>& estimate, const std::vector<size_t>& todo) {
  std::vector<size_t> o = todo;
  std::stable_sort(o.begin(), o.end(), [&](size_t a, size_t b) {
    if (estimate[a] != estimate[b]) return estimate[a] > estimate[b];
    return a < b;
  });
  return o;
}

std::map<std::string, double> read_task_durations(const std::string& path) {
  std::map<std::string, double> m;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    // key,seconds,rank: a line torn by a kill has no third field or no newline-terminated number.
    const size_t a = line.find(','), b = a == std::string::npos ? a : line.find(',', a + 1);
    if (b == std::string::npos || line.compare(0, a, "key") == 0) continue;
    const std::string v = line.substr(a + 1, b - a - 1), r = line.substr(b + 1);
    char* end = nullptr;
    const double sec = std::strtod(v.c_str(), &end);
    if (v.empty() || *end || !(sec >= 0) || !std::isfinite(sec) || r.empty()) continue;
    m[line.substr(0, a)] = sec;
  }
  return m;
}

TaskDispatcher::TaskDispatcher(std::vector<CampaignTask> tasks, const std::vector<size_t>& order, std::vector<double> estimate,
                               Schedule schedule, int ranks, int workers, size_t done_before, long max_tasks)
    : tasks_(std::move(tasks)), est_(std::move(estimate)), per_rank_((size_t)std::max(ranks, 1), 0), workers_(std::max(workers, 1)),
      before_(done_before), total_(tasks_.size()), max_tasks_(max_tasks) {
  if (schedule == Schedule::Dynamic) {
    queues_.assign(1, {});
    for (auto it = order.rbegin(); it != order.rend(); ++it) queues_[0].push_back(*it);
  } else {
    std::vector<size_t> canon = order;
    std::sort(canon.begin(), canon.end());
    queues_.assign(per_rank_.size(), {});
    for (auto it = canon.rbegin(); it != canon.rend(); ++it) queues_[*it % per_rank_.size()].push_back(*it);
  }
}

long TaskDispatcher::next(const TaskReport& r) {
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(m_);
  if (r.task >= 0) {
    running_.erase(r.task);
    if (r.outcome == TaskReport::Failed) {
      ++failed_;
    } else if (r.outcome == TaskReport::Done) {
      ++finished_;
      if (r.faulted) ++faulted_;
      if (r.rank >= 0 && (size_t)r.rank < per_rank_.size()) ++per_rank_[(size_t)r.rank];
      measured_s_ += r.seconds;
      measured_est_ += est_[(size_t)r.task];
      if (on_done) on_done(tasks_[(size_t)r.task], r.seconds, r.rank);
    }
  }
  if (r.outcome != TaskReport::Done || r.stop || interrupt_requested()) stop_ = true;
  if (stop_ || (max_tasks_ >= 0 && (long)granted_ >= max_tasks_)) return -1;
  std::vector<size_t>& q = queues_[queues_.size() == 1 ? 0 : (size_t)r.rank % queues_.size()];
  if (q.empty()) return -1;
  const size_t k = q.back();
  q.pop_back();
  ++granted_;
  running_[(long)k] = now;
  return (long)k;
}

TaskDispatcher::Eta TaskDispatcher::eta_locked(std::chrono::steady_clock::time_point now) const {
  Eta e;
  if (finished_ == 0 || !(measured_est_ > 0)) return e;
  const double scale = measured_s_ / measured_est_;
  double queued = 0, running = 0, longest = 0;
  long room = max_tasks_ < 0 ? -1 : max_tasks_ - (long)granted_;
  for (const auto& q : queues_)
    for (auto it = q.rbegin(); it != q.rend() && room != 0; ++it, --room) queued += est_[*it] * scale;
  if (stop_) queued = 0;
  for (const auto& [k, t0] : running_) {
    const double left = est_[(size_t)k] * scale - std::chrono::duration<double>(now - t0).count();
    if (left < 0) {  // past its estimate: how much longer is unknown (counted as 0, the ETA becomes a lower bound)
      ++e.overrun;
      e.overrun_s = std::max(e.overrun_s, -left);
      continue;
    }
    running += left;
    longest = std::max(longest, left);
  }
  e.seconds = std::max((queued + running) / workers_, longest);
  return e;
}

double TaskDispatcher::eta_seconds() const {
  std::lock_guard<std::mutex> lock(m_);
  return eta_locked(std::chrono::steady_clock::now()).seconds;
}
size_t TaskDispatcher::overrunning() const {
  std::lock_guard<std::mutex> lock(m_);
  return eta_locked(std::chrono::steady_clock::now()).overrun;
}
size_t TaskDispatcher::finished() const {
  std::lock_guard<std::mutex> lock(m_);
  return finished_;
}
size_t TaskDispatcher::remaining() const {
  std::lock_guard<std::mutex> lock(m_);
  return total_ - before_ - finished_;
}
bool TaskDispatcher::stopped() const {
  std::lock_guard<std::mutex> lock(m_);
  return stop_;
}

std::string TaskDispatcher::progress_line() const {
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(m_);
  const double el = std::chrono::duration<double>(now - start).count();
  const Eta e = eta_locked(now);
  std::string eta = e.seconds < 0 ? std::string("after the first task") : fmt::format("{:.0f} s", e.seconds);
  if (e.seconds >= 0 && e.overrun)
    eta = fmt::format(">= {} ({} running past {} estimate, by up to {:.0f} s)", eta, e.overrun, e.overrun == 1 ? "its" : "their", e.overrun_s);
  std::string s = fmt::format("[campaign] tasks {}/{} ({} done before), {} running, {} failed, elapsed {:.0f} s, ETA {}", before_ + finished_,
                              total_, before_, running_.size(), failed_, el, eta);
  if (faulted_) {  // after "failed": the line keeps its start for those who grep it
    const size_t at = s.find(" failed,");
    s.insert(at + 8, fmt::format(" {} faulted,", faulted_));
  }
  if (per_rank_.size() > 1) {
    s += " (";
    for (size_t r = 0; r < per_rank_.size(); ++r) s += fmt::format("{}rank {}: {}", r ? ", " : "", r, per_rank_[r]);
    s += ")";
  }
  return s;
}

namespace {
Simulation open_campaign_state(const Campaign& c, size_t s, bool report) {
  Simulation sim;
  if (c.open_state) {
    sim = c.open_state(c.states[s].checkpoint, report);
  } else {
    read_checkpoint(sim, c.states[s].checkpoint);
    sim.init();
  }
  sim.set_threads(1);
  return sim;
}
}  // namespace

CampaignRun prepare_campaign_run(const Campaign& c, const CampaignRunOptions& o) {
  CampaignRun run;
  run.tasks = c.tasks();
  for (size_t k = 0; k < run.tasks.size(); ++k) {
    const auto r = read_task_result(c.result_path(run.tasks[k]), run.tasks[k].key);
    if (r && !(o.retry_faulted && r->faulted())) ++run.skipped;
    else run.todo.push_back(k);
  }
  run.states.resize(c.states.size());
  std::vector<bool> need(c.states.size(), false);
  for (size_t k : run.todo) need[run.tasks[k].state] = true;
  std::vector<size_t> grains(c.states.size(), 1);
  for (size_t s = 0; s < c.states.size(); ++s)
    if (need[s]) {
      run.states[s] = open_campaign_state(c, s, o.report);
      grains[s] = run.states[s].p.size();
    }
  std::vector<double> prior(run.tasks.size());
  for (size_t k = 0; k < run.tasks.size(); ++k) {
    const CampaignTask& t = run.tasks[k];
    const std::string& split = c.studies[t.study].split.empty() ? c.crushing.params.split : c.studies[t.study].split;
    prior[k] = prior_task_cost(t.model, c.crushing.enabled, grains[t.state], std::atoi(split.c_str()));  // "delete": 0
  }
  const std::map<std::string, double> measured = read_task_durations(c.output + "/task_durations.csv");
  run.estimate = estimate_task_costs(run.tasks, prior, measured);
  run.measured = run.estimate != prior;
  run.order = longest_first(run.estimate, run.todo);
  std::error_code ec;  // after the states were read: a bad state writes nothing
  fs::create_directories(c.output + "/results", ec);
  if (ec) throw InputError(c.source + ": key 'campaign.output': cannot create '" + c.output + "/results'");
  return run;
}

CampaignRunStats execute_campaign_run(const Campaign& c, CampaignRun& run, const CampaignRunOptions& o) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const int threads = std::max(1, o.threads > 0 ? o.threads : c.threads);
  const bool distributed = o.size > 1;
  if (distributed && !o.transport) throw std::logic_error("execute_campaign_run: several ranks need a transport");
  const bool dispatcher_here = o.rank == 0;
  CampaignRunStats st;
  st.total = run.tasks.size();
  st.skipped = run.skipped;

  // Rank 0 holds the dispatcher and the duration log.
  std::unique_ptr<TaskDispatcher> disp;
  std::FILE* log = nullptr;
  if (dispatcher_here) {
    const int workers = threads + (distributed ? o.transport->remote_workers : 0);
    disp = std::make_unique<TaskDispatcher>(run.tasks, run.order, run.estimate, o.schedule, o.size, workers, run.skipped, o.max_tasks);
    disp->start = t0;
    const std::string lp = c.output + "/task_durations.csv";
    const bool fresh = !fs::exists(lp);
    log = std::fopen(lp.c_str(), "a");
    if (log && fresh) std::fputs("key,seconds,rank\n", log);
    if (log) std::fflush(log);
    disp->on_done = [log](const CampaignTask& t, double sec, int rank) {
      if (!log) return;
      std::fprintf(log, "%s,%.3f,%d\n", t.key.c_str(), sec, rank);
      std::fflush(log);
    };
    if (o.progress)
      fmt::print(stderr, "[campaign] {} tasks, {} done before, {} to do on {} rank(s) x {} thread(s), {}{}\n", st.total, st.skipped,
                 run.todo.size(), o.size, threads, o.schedule == Schedule::Dynamic ? "longest first" : "static (task k on rank k mod ranks)",
                 o.schedule == Schedule::Dynamic ? (run.measured ? " (estimates from measured durations)" : " (estimates from model and grains)") : "");
  }

  // Another rank's workers ask through the main thread, which alone talks to rank 0.
  struct Slot {
    TaskReport r;
    bool pending = false, ready = false;
    long answer = -1;
  };
  std::mutex m;
  std::condition_variable cv_service, cv_workers;
  std::vector<Slot> slots((size_t)threads);
  int alive = threads;
  size_t computed = 0, faulted = 0;
  double busy = 0, finish = 0;
  std::exception_ptr first_error;
  bool signalled = false;  // a worker stopped asking for a signal
  auto ask = [&](int w, const TaskReport& r) -> long {
    if (dispatcher_here) return disp->next(r);
    std::unique_lock<std::mutex> lock(m);
    slots[(size_t)w].r = r;
    slots[(size_t)w].pending = true;
    slots[(size_t)w].ready = false;
    cv_service.notify_all();
    cv_workers.wait(lock, [&] { return slots[(size_t)w].ready; });
    return slots[(size_t)w].answer;
  };
  auto worker = [&](int w) {
    TaskReport r;
    r.rank = o.rank;
    for (;;) {
      if (interrupt_requested()) {  // a signal between tasks: stop handing out
        r.stop = true;
        std::lock_guard<std::mutex> lock(m);
        signalled = true;
      }
      const long k = ask(w, r);
      if (k < 0) break;
      const CampaignTask& t = run.tasks[(size_t)k];
      const auto a = clock::now();
      r = TaskReport{};
      r.rank = o.rank;
      r.task = k;
      try {
        const TaskResult res = run_task(c, t, run.states[t.state]);
        write_task_result(c.result_path(t), res);
        if (res.faulted()) {  // said when it happens, on the rank that ran it
          r.faulted = true;
          fmt::print(stderr, "[campaign] task {} faulted (recorded, the campaign goes on): {}\n", t.key, res.diagnosis);
        }
      } catch (const Interrupted&) {  // the finished tasks are on disk: a rerun resumes
        r.outcome = TaskReport::Interrupted;
        std::lock_guard<std::mutex> lock(m);
        if (!first_error) first_error = std::current_exception();
      } catch (const RunFault& e) {
        r.outcome = TaskReport::Failed;
        std::lock_guard<std::mutex> lock(m);
        if (!first_error) first_error = std::make_exception_ptr(RunFault(t.key + ": " + e.what(), e.step, e.grain, e.quantity));
      } catch (const InputError& e) {
        r.outcome = TaskReport::Failed;
        std::lock_guard<std::mutex> lock(m);
        if (!first_error) first_error = std::make_exception_ptr(InputError(c.source + ": task " + t.key + ": " + e.what()));
      } catch (const std::exception& e) {
        r.outcome = TaskReport::Failed;
        std::lock_guard<std::mutex> lock(m);
        if (!first_error) first_error = std::make_exception_ptr(std::runtime_error(c.source + ": task " + t.key + ": " + e.what()));
      }
      r.seconds = std::chrono::duration<double>(clock::now() - a).count();
      std::lock_guard<std::mutex> lock(m);
      busy += r.seconds;
      if (r.outcome == TaskReport::Done) ++computed;
      if (r.faulted) ++faulted;
      cv_service.notify_all();
    }
    std::lock_guard<std::mutex> lock(m);
    --alive;
    finish = std::chrono::duration<double>(clock::now() - t0).count();
    cv_service.notify_all();
  };
  std::vector<std::thread> pool;
  for (int w = 0; w < threads; ++w) pool.emplace_back(worker, w);

  // The service loop of the calling thread: answers the other ranks (rank 0) or forwards this rank's requests
  // (other ranks), and prints the progress line.
  int remote_stopped = 0;
  const int remote = dispatcher_here && distributed ? o.transport->remote_workers : 0;
  auto last_line = clock::now();
  size_t last_finished = 0;
  for (;;) {
    if (dispatcher_here) {
      TaskReport r;
      while (remote > remote_stopped && o.transport->poll(r)) {
        const long k = disp->next(r);
        o.transport->answer(r.rank, k);
        if (k < 0) ++remote_stopped;
      }
      if (o.progress) {
        const auto now = clock::now();
        const size_t f = disp->finished();
        const double since = std::chrono::duration<double>(now - last_line).count();
        if ((f != last_finished && since >= o.progress_s) || since >= o.quiet_s) {
          fmt::print(stderr, "{}\n", disp->progress_line());
          last_line = now;
          last_finished = f;
        }
      }
      std::unique_lock<std::mutex> lock(m);
      if (alive == 0 && remote_stopped >= remote) break;
      cv_service.wait_for(lock, distributed ? std::chrono::milliseconds(2) : std::chrono::milliseconds(200));
    } else {
      std::unique_lock<std::mutex> lock(m);
      Slot* s = nullptr;
      for (Slot& x : slots)
        if (x.pending) s = &x;
      if (s) {
        const TaskReport r = s->r;
        s->pending = false;
        lock.unlock();
        const long k = o.transport->ask(r);
        lock.lock();
        s->answer = k;
        s->ready = true;
        cv_workers.notify_all();
        continue;
      }
      if (alive == 0) break;
      cv_service.wait_for(lock, std::chrono::milliseconds(50));
    }
  }
  for (std::thread& t : pool) t.join();
  if (log) std::fclose(log);
  st.computed = computed;
  st.faulted = faulted;
  st.busy_s = busy;
  st.finish_s = finish;
  if (disp) {
    st.remaining = disp->remaining();
    if (o.progress) fmt::print(stderr, "{}\n", disp->progress_line());
  }
  if (first_error) std::rethrow_exception(first_error);
  if (const int sig = interrupt_requested())
    if (signalled || (disp && st.remaining > 0))
      throw Interrupted(disp ? fmt::format("interrupted by signal {} ({} task(s) left)", sig, st.remaining)
                             : fmt::format("interrupted by signal {}", sig), sig);
  return st;
}

CampaignRunStats run_campaign(const Campaign& c, const CampaignRunOptions& o) {
  CampaignRun run = prepare_campaign_run(c, o);
  return execute_campaign_run(c, run, o);
}

// ----------------------------------------------------------------------------------------------- gather
namespace {
using StudyResults = std::map<std::pair<int, TaskModel>, TaskResult>;
bool has_model(const Campaign& c, TaskModel m) { return std::find(c.models.begin(), c.models.end(), m) != c.models.end(); }
// The task results of one state and study, by (direction, model).
StudyResults study_results(const Campaign& c, size_t state, size_t study) {
  StudyResults res;
  for (const CampaignTask& t : c.tasks()) {
    if (t.state != state || t.study != study) continue;
    auto r = read_task_result(c.result_path(t), t.key);
    if (!r) throw InputError(c.result_path(t) + ": missing or incomplete task result (run the campaign again)");
    res[{t.direction, t.model}] = *r;
  }
  return res;
}
// The rows of model m over the directions.
std::vector<ProbeColumns> rows_of(const Campaign& c, const StudyResults& res, TaskModel m) {
  std::vector<ProbeColumns> rows;
  for (int d = 0; d < c.directions; ++d) rows.push_back(columns_of(res.at({d, m})));
  return rows;
}

// The Rendulic plane: every model of the campaign, the load-unload and pure-crushing columns (eqs 13, 15, 16).
ResultsTable rendulic_table(const Campaign& c, const StudyResults& res) {
  auto has = [&](TaskModel m) { return has_model(c, m); };
  ResultsTable tab;
  auto col = [&](const std::string& name, auto fn) {
    std::vector<double> v;
    for (int d = 0; d < c.directions; ++d) v.push_back(fn(d));
    tab.add(name, v);
  };
  auto get = [&](int d, TaskModel m, const std::string& k) { return res.at({d, m}).get(k); };
  // The per-direction vector named pre + "x", "y", "z" of model m.
  auto vec = [&](TaskModel m, const std::string& pre) {
    std::vector<std::array<double, 3>> v;
    for (int d = 0; d < c.directions; ++d) v.push_back({get(d, m, pre + "x"), get(d, m, pre + "y"), get(d, m, pre + "z")});
    return v;
  };
  const TaskModel first = c.models[0];
  col("alpha_sigma_deg", [&](int d) { return get(d, first, "alpha_deg"); });
  for (const char* k : {"dsigma_x", "dsigma_y", "dsigma_z"}) col(k, [&](int d) { return get(d, first, k); });
  using TM = TaskModel;
  for (TaskModel m : c.models) add_model_columns(tab, short_tag(m), rows_of(c, res, m));
  for (TaskModel m : {TM::LoadUnloadReference, TM::LoadUnloadNonCrushable})
    if (has(m)) {  // the strain left at the initial stress (eq 11) and the breakages while unloading
      const std::string s = short_tag(m);
      const auto res_ = vec(m, "residual_");
      col("residual_r_" + s, [&](int d) { return Rendulic::of(res_[d]).r; });
      col("residual_z_" + s, [&](int d) { return res_[d][2]; });
      col("unload_events_" + s, [&](int d) { return get(d, m, "unload_events"); });
    }
  // Parallel probes, eq 16.
  if (has(TM::NonCrushable) && has(TM::Elastic)) add_difference_columns(tab, "pu", vec(TM::NonCrushable, "de_"), vec(TM::Elastic, "de_"));
  if (has(TM::Reference) && has(TM::NonCrushable)) add_difference_columns(tab, "pc", vec(TM::Reference, "de_"), vec(TM::NonCrushable, "de_"));
  // Load-unload, eq 13: residual strains with and without crushing.
  if (has(TM::LoadUnloadReference) && has(TM::LoadUnloadNonCrushable))
    add_difference_columns(tab, "pc_lu", vec(TM::LoadUnloadReference, "residual_"), vec(TM::LoadUnloadNonCrushable, "residual_"));
  // Pure crushing, eq 15: de vs de_ep + de_pc(pure), relative error in the Rendulic plane; one column per variant.
  for (const auto& [m, name] : {std::pair{TM::PureCrushing, "eq15_error"}, std::pair{TM::PureCrushingProbed, "eq15_error_probed"}})
    if (has(m) && has(TM::Reference) && has(TM::NonCrushable)) {
      const auto ref = vec(TM::Reference, "de_"), ep = vec(TM::NonCrushable, "de_"), pure = vec(m, "de_");
      col(name, [&](int d) {
        std::array<double, 3> e;
        for (int a = 0; a < 3; ++a) e[a] = ref[d][a] - ep[d][a] - pure[d][a];
        const double nn = Rendulic::of(ref[d]).norm();
        return nn > 0 ? Rendulic::of(e).norm() / nn : 0.0;
      });
    }
  // The dissipation crushing causes (reference minus non-crushable), as in envelope.csv.
  if (has(TM::Reference) && has(TM::NonCrushable)) {
    const auto ref = rows_of(c, res, TM::Reference), ep = rows_of(c, res, TM::NonCrushable);
    if (has_energy_ledger(ref) && has_energy_ledger(ep))
      col("dissipated_pc", [&](int d) { return ref[(size_t)d].energy.dissipated() - ep[(size_t)d].energy.dissipated(); });
  }
  tab.attrs["angle_convention"] = c.probe.convention + " (rendulic: alpha = atan(dz/dr), dr = sqrt(2) dx, paper eqs 9-10)";
  return tab;
}

// The deviatoric plane: the table of a deviatoric envelope of the same state, directions and models.
ResultsTable deviatoric_table(const Campaign& c, const StudyResults& res) {
  auto has = [&](TaskModel m) { return has_model(c, m); };
  ParallelRows p;
  p.plane = "deviatoric";
  for (int d = 0; d < c.directions; ++d) {
    const TaskResult& r = res.at({d, c.models[0]});
    p.angle_deg.push_back(r.get("alpha_deg"));
    p.dsigma.push_back({r.get("dsigma_x"), r.get("dsigma_y"), r.get("dsigma_z")});
    p.grains = (size_t)r.get("grains");
  }
  p.has_ref = has(TaskModel::Reference), p.has_ep = has(TaskModel::NonCrushable), p.has_e = has(TaskModel::Elastic);
  if (p.has_ref) p.ref = rows_of(c, res, TaskModel::Reference);
  if (p.has_ep) p.ep = rows_of(c, res, TaskModel::NonCrushable);
  if (p.has_e) p.e = rows_of(c, res, TaskModel::Elastic);
  return parallel_table(p);
}
}  // namespace

ResultsTable campaign_table(const Campaign& c, size_t state, size_t study) {
  using TM = TaskModel;
  auto has = [&](TaskModel m) { return has_model(c, m); };
  const StudyResults res = study_results(c, state, study);
  ResultsTable tab = c.plane == "deviatoric" ? deviatoric_table(c, res) : rendulic_table(c, res);
  // Paths relative to the campaign file's folder: tables of copies of one campaign compare byte for byte.
  const fs::path base = fs::absolute(fs::path(c.source)).parent_path();
  tab.attrs["campaign"] = fs::path(c.source).filename().string();
  if (!c.settings.empty()) tab.attrs["settings"] = c.settings;
  tab.attrs["state"] = c.states[state].name + " (" + fs::relative(c.states[state].checkpoint, base).string() + ")";
  tab.attrs["study"] = c.studies[study].name;
  tab.attrs["strain_sign"] = "compression positive";
  if (has(TM::PureCrushing))
    tab.attrs["pure_crushing"] = "de_*_pure: strain of the pure-crushing run; eq15_error = |de_ref - de_ep - de_pure| / |de_ref| (Fig. 9c-d)";
  if (has(TM::PureCrushingProbed))
    tab.attrs["pure_crushing_probed"] = "de_*_pure_probed: the same grains broken at the end of the non-crushable probe, sigma + ds held; eq15_error_probed likewise";
  return tab;
}

bool study_complete(const Campaign& c, size_t state, size_t study) {
  for (const CampaignTask& t : c.tasks())
    if (t.state == state && t.study == study && !read_task_result(c.result_path(t), t.key)) return false;
  return true;
}

ResultsTable campaign_summary(const Campaign& c, bool complete_only) {
  using TM = TaskModel;
  auto has = [&](TaskModel m) { return has_model(c, m); };
  ResultsTable sum;
  for (size_t s = 0; s < c.states.size(); ++s)
    for (size_t u = 0; u < c.studies.size(); ++u) {
      if (complete_only && !study_complete(c, s, u)) continue;
      const auto res = study_results(c, s, u);
      auto vec = [&](TaskModel m, const std::string& pre) {
        std::vector<std::array<double, 3>> v;
        for (int d = 0; d < c.directions; ++d) {
          const TaskResult& r = res.at({d, m});
          v.push_back({r.get(pre + "x"), r.get(pre + "y"), r.get(pre + "z")});
        }
        return v;
      };
      auto diff = [](std::vector<std::array<double, 3>> a, const std::vector<std::array<double, 3>>& b) {
        for (size_t d = 0; d < a.size(); ++d)
          for (int k = 0; k < 3; ++k) a[d][k] -= b[d][k];
        return a;
      };
      std::vector<double> alpha;
      for (int d = 0; d < c.directions; ++d) alpha.push_back(res.at({d, c.models[0]}).get("alpha_deg"));
      std::vector<SummaryComponent> comps;
      if (has(TM::Reference)) comps.push_back({0, "total", vec(TM::Reference, "de_")});
      if (has(TM::Elastic)) comps.push_back({1, "elastic", vec(TM::Elastic, "de_")});
      if (has(TM::NonCrushable) && has(TM::Elastic)) comps.push_back({2, "plastic_uncrushable", diff(vec(TM::NonCrushable, "de_"), vec(TM::Elastic, "de_"))});
      if (has(TM::Reference) && has(TM::NonCrushable)) comps.push_back({3, "plastic_crushing", diff(vec(TM::Reference, "de_"), vec(TM::NonCrushable, "de_"))});
      if (has(TM::Reference) && has(TM::Elastic)) comps.push_back({4, "plastic", diff(vec(TM::Reference, "de_"), vec(TM::Elastic, "de_"))});
      if (has(TM::LoadUnloadReference) && has(TM::LoadUnloadNonCrushable))
        comps.push_back({5, "plastic_crushing_load_unload", diff(vec(TM::LoadUnloadReference, "residual_"), vec(TM::LoadUnloadNonCrushable, "residual_"))});
      if (has(TM::PureCrushing)) comps.push_back({6, "pure_crushing", vec(TM::PureCrushing, "de_")});
      if (has(TM::PureCrushingProbed)) comps.push_back({7, "pure_crushing_probed", vec(TM::PureCrushingProbed, "de_")});
      const ResultsTable part = summary_rows(alpha, comps, c.plane);
      if (sum.names.empty()) {
        sum.add("state", {});
        sum.add("study", {});
        for (const std::string& n : part.names) sum.add(n, {});
      }
      const size_t rows = comps.size();
      for (size_t i = 0; i < rows; ++i) sum.cols[0].push_back((double)s), sum.cols[1].push_back((double)u);
      for (size_t k = 0; k < part.names.size(); ++k) sum.cols[k + 2].insert(sum.cols[k + 2].end(), part.cols[k].begin(), part.cols[k].end());
      for (const auto& [k, v] : part.attrs) sum.attrs[k] = v;
    }
  const fs::path base = fs::absolute(fs::path(c.source)).parent_path();
  sum.attrs["campaign"] = fs::path(c.source).filename().string();
  if (!c.settings.empty()) sum.attrs["settings"] = c.settings;
  for (size_t s = 0; s < c.states.size(); ++s)
    sum.attrs["state_" + std::to_string(s)] = c.states[s].name + " (" + fs::relative(c.states[s].checkpoint, base).string() + ")";
  for (size_t u = 0; u < c.studies.size(); ++u) sum.attrs["study_" + std::to_string(u)] = c.studies[u].name;
  sum.attrs["strain_sign"] = "compression positive";
  if (c.plane == "deviatoric") {  // plane and angle_convention: summary_rows()'s
    sum.attrs["fits"] = "truncated cosine |de_dev| = max(0, A cos(theta - theta0) + B) of the projections on the deviatoric plane "
                        "over the campaign's Lode angles (needs >= 4; otherwise 0); flow: magnitude-weighted mean direction of "
                        "the projections; flow_vol_ratio: their volumetric part per unit deviatoric magnitude";
  } else {
    sum.attrs["angle_convention"] = c.probe.convention + " (rendulic: alpha = atan(dz/dr), dr = sqrt(2) dx, paper eqs 9-10)";
    sum.attrs["fits"] = "truncated cosine |de| = max(0, A cos(alpha - alpha0) + B) over the campaign's directions (needs >= 4; "
                        "otherwise 0); flow: magnitude-weighted mean direction of the component's strain increments";
  }
  return sum;
}

ResultsTable faulted_tasks(const Campaign& c) {
  std::vector<double> state, study, dir, model, step, grain;
  std::vector<std::string> key, why;
  for (const CampaignTask& t : c.tasks()) {
    const auto r = read_task_result(c.result_path(t), t.key);
    if (!r || !r->faulted()) continue;
    state.push_back((double)t.state), study.push_back((double)t.study), dir.push_back(t.direction), model.push_back((double)t.model);
    step.push_back(r->get("fault_step")), grain.push_back(r->get("fault_grain"));
    key.push_back(t.key), why.push_back(r->diagnosis);
  }
  ResultsTable tab;
  if (key.empty()) return tab;
  tab.add_text("key", key);
  tab.add("state", state), tab.add("study", study), tab.add("direction", dir), tab.add("model", model);
  tab.add("fault_step", step), tab.add("fault_grain", grain);
  tab.add_text("diagnosis", why);
  tab.attrs["campaign"] = fs::path(c.source).filename().string();
  tab.attrs["meaning"] = "tasks whose probe stopped with a diagnosed fault (solver/guards.hpp); their table rows are NaN "
                         "with faulted_<tag> = 1 and the fits leave them out; rerun with --retry-faulted after a fix";
  return tab;
}

size_t gather_campaign(const Campaign& c, bool complete_only) {
  std::error_code ec;
  fs::create_directories(c.output + "/tables", ec);
  size_t n = 0;
  for (size_t s = 0; s < c.states.size(); ++s)
    for (size_t u = 0; u < c.studies.size(); ++u) {
      if (complete_only && !study_complete(c, s, u)) continue;
      campaign_table(c, s, u).write(c.output + "/tables/" + c.states[s].name + "__" + c.studies[u].name);
      ++n;
    }
  if (n == 0) return 0;  // complete_only with nothing complete: no summary of nothing
  // No "__" in the name: it cannot be the table of a state and study.
  campaign_summary(c, complete_only).write(c.output + "/tables/campaign_summary");
  const ResultsTable f = faulted_tasks(c);
  if (!f.names.empty()) {
    f.write(c.output + "/tables/faulted_tasks");
  } else {  // a table of an earlier gather that no longer holds (the tasks were retried)
    for (const char* ext : {".csv", ".json", ".h5"}) fs::remove(c.output + "/tables/faulted_tasks" + ext, ec);
  }
  return n;
}

}  // namespace cp
