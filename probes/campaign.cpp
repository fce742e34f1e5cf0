#include "probes/campaign.hpp"

#include <fmt/core.h>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "probes/decomposition.hpp"
#include "solver/io/checkpoint.hpp"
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
          t.alpha_deg = first_deg + 360.0 * d / directions;
          t.key = fmt::format("{}/{}/a{:02d}/{}", states[s].name, studies[u].name, d, short_tag(m));
          out.push_back(t);
        }
  return out;
}

std::string Campaign::result_path(const CampaignTask& t) const { return output + "/results/" + t.file_stem() + ".csv"; }

// --------------------------------------------------------------------------------------------- results
double TaskResult::get(const std::string& name) const {
  for (const auto& [k, v] : values)
    if (k == name) return v;
  throw InputError("task " + key + ": no value '" + name + "'");
}

void write_task_result(const std::string& path, const TaskResult& r) {
  std::string s = "crushprobe-task,1\nkey," + r.key + "\n";
  for (const auto& [k, v] : r.values) s += k + "," + fmt::format("{:.17g}", v) + "\n";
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
    char* end = nullptr;
    const double v = std::strtod(val.c_str(), &end);
    if (val.empty() || *end) return std::nullopt;
    if (name == "end") {
      if (v != (double)r.values.size() || std::getline(in, line)) return std::nullopt;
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
  TaskResult r;
  r.key = t.key;
  r.values.emplace_back("alpha_deg", t.alpha_deg);
  const std::array<double, 3> ds = probe_increment(ps, start.measure());
  for (int a = 0; a < 3; ++a) r.values.emplace_back(std::string("dsigma_") + "xyz"[a], ds[a]);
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
    case TaskModel::PureCrushing: {
      // The reference probe is rerun here (bit-identical to the "reference" task) for the ids that broke.
      const ProbeResult ref = run_probe(start, ps, ModelMode::Reference, hook);
      size_t not_in_state = 0;
      const ProbeResult pc = run_crushing_at_constant_stress(start, ps, cp, ref, &not_in_state);
      put_probe(r, "", pc);
      r.values.emplace_back("ref_events", (double)ref.crush_events);
      r.values.emplace_back("fragments_not_rebroken", (double)not_in_state);
      break;
    }
  }
  return r;
}

// ----------------------------------------------------------------------------------------------- runner
void prepare_states(const Campaign& c) {
  for (const CampaignState& s : c.states) {
    if (fs::exists(s.checkpoint) || !s.prepare) continue;
    const StatePreparation& q = s.preparation;
    SpecimenSpec spec;
    spec.preset = "custom";
    spec.n_grains = q.grains;
    spec.seed = q.seed;
    SolverParams prm = c.solver;
    prm.threads = c.threads;
    Simulation sim = generated_specimen(spec, c.material, c.walls, prm);
    const ConfinementResult cr = confine(sim, c.confinement);
    fmt::print(stderr, "[campaign] state {}: confined to {:.4g} Pa ({} / {})\n", s.name, c.confinement.pressure, cr.compaction.reason,
               cr.hold.reason);
    apply_fragment_mass_scaling(sim, c.crushing);
    std::vector<CheckpointArray> extra;
    if (q.radial) {
      std::optional<CrushModel> crush;
      if (c.crushing.enabled) {
        crush.emplace(c.crushing.params);
        sim.hook = &*crush;
      }
      const RadialPathResult rr = run_radial_path(sim, crush ? &*crush : nullptr, q.path, c.crushing.grading);
      sim.hook = nullptr;
      fmt::print(stderr, "[campaign] state {}: radial path eta {} -> p {:.4g} Pa, q/p {:.3f}, I_G {:.4f} ({}, {} increments)\n",
                 s.name, q.path.eta, rr.p, rr.q / rr.p, rr.grading_index, rr.reason, rr.increments);
      if (crush) extra.push_back(CrushModel::saved_array(crush->save()));
    }
    std::error_code ec;
    fs::create_directories(fs::path(s.checkpoint).parent_path(), ec);
    write_checkpoint(sim, s.checkpoint, {{"command", "campaign " + c.source + ": prepare state " + s.name}, {"settings", c.settings}},
                     extra);
    fmt::print(stderr, "[campaign] prepared state {} -> {}\n", s.name, s.checkpoint);
  }
}

CampaignRunStats run_campaign(const Campaign& c, const CampaignRunOptions& o) {
  const std::vector<CampaignTask> all = c.tasks();
  std::vector<const CampaignTask*> todo;
  CampaignRunStats st;
  for (size_t k = 0; k < all.size(); ++k) {
    if ((int)(k % (size_t)o.size) != o.rank) continue;
    ++st.total;
    if (read_task_result(c.result_path(all[k]), all[k].key)) ++st.skipped;
    else todo.push_back(&all[k]);
  }
  if (o.max_tasks >= 0 && (long)todo.size() > o.max_tasks) {
    st.remaining = todo.size() - (size_t)o.max_tasks;
    todo.resize((size_t)o.max_tasks);
  }
  std::vector<Simulation> states(c.states.size());
  std::vector<bool> need(c.states.size(), false);
  for (const CampaignTask* t : todo) need[t->state] = true;
  for (size_t s = 0; s < c.states.size(); ++s)
    if (need[s]) {
      if (c.open_state) {
        states[s] = c.open_state(c.states[s].checkpoint);
      } else {
        read_checkpoint(states[s], c.states[s].checkpoint);
        states[s].init();
      }
      states[s].set_threads(1);
    }
  std::error_code ec;  // after the states were read: a bad state writes nothing
  fs::create_directories(c.output + "/results", ec);
  if (ec) throw InputError(c.source + ": key 'campaign.output': cannot create '" + c.output + "/results'");
  const int threads = o.threads > 0 ? o.threads : c.threads;
  const auto t0 = std::chrono::steady_clock::now();
  size_t done = 0;
  std::string error;
  bool bad_input = false;  // the first error's kind: bad input (exit 2) or an internal error (exit 1)
  std::exception_ptr interrupt, fault;  // a signal (exit 128 + signal) or a run-time fault (exit 3)
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (size_t j = 0; j < todo.size(); ++j) {
    try {
      const TaskResult r = run_task(c, *todo[j], states[todo[j]->state]);
      write_task_result(c.result_path(*todo[j]), r);
    } catch (const Interrupted& e) {  // the finished tasks are on disk: a rerun resumes
#pragma omp critical(campaign_error)
      if (!interrupt) interrupt = std::current_exception();
    } catch (const RunFault& e) {
#pragma omp critical(campaign_error)
      if (!fault) fault = std::make_exception_ptr(RunFault(todo[j]->key + ": " + e.what(), e.step, e.grain, e.quantity));
    } catch (const std::exception& e) {
#pragma omp critical(campaign_error)
      if (error.empty()) {
        error = todo[j]->key + ": " + e.what();
        bad_input = dynamic_cast<const InputError*>(&e) != nullptr;
      }
    }
#pragma omp critical(campaign_progress)
    {
      ++done;
      if (o.progress) {
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        fmt::print(stderr, "[campaign rank {}] probes {}/{} ({} done before)  elapsed {:.0f}s  ETA {:.0f}s\n", o.rank,
                   st.skipped + done, st.total, st.skipped, el, el / done * (todo.size() - done));
      }
    }
  }
  if (interrupt) std::rethrow_exception(interrupt);
  if (fault) std::rethrow_exception(fault);
  if (!error.empty()) {
    if (bad_input) throw InputError(c.source + ": task " + error);
    throw std::runtime_error(c.source + ": task " + error);
  }
  st.computed = todo.size();
  return st;
}

// ----------------------------------------------------------------------------------------------- gather
ResultsTable campaign_table(const Campaign& c, size_t state, size_t study) {
  std::map<std::pair<int, TaskModel>, TaskResult> res;
  for (const CampaignTask& t : c.tasks()) {
    if (t.state != state || t.study != study) continue;
    auto r = read_task_result(c.result_path(t), t.key);
    if (!r) throw InputError(c.result_path(t) + ": missing or incomplete task result (run the campaign again)");
    res[{t.direction, t.model}] = *r;
  }
  auto has = [&](TaskModel m) { return std::find(c.models.begin(), c.models.end(), m) != c.models.end(); };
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
  for (TaskModel m : c.models) {
    std::vector<ProbeColumns> rows;
    for (int d = 0; d < c.directions; ++d)
      rows.push_back({{get(d, m, "de_x"), get(d, m, "de_y"), get(d, m, "de_z")}, get(d, m, "events"), get(d, m, "mass_lost"),
                      get(d, m, "equilibrated"), get(d, m, "overshoot"), get(d, m, "steps")});
    add_model_columns(tab, short_tag(m), rows);
  }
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
  // Pure crushing, eq 15: de vs de_ep + de_pc(pure), relative error in the Rendulic plane.
  if (has(TM::PureCrushing) && has(TM::Reference) && has(TM::NonCrushable)) {
    const auto ref = vec(TM::Reference, "de_"), ep = vec(TM::NonCrushable, "de_"), pure = vec(TM::PureCrushing, "de_");
    col("eq15_error", [&](int d) {
      std::array<double, 3> e;
      for (int a = 0; a < 3; ++a) e[a] = ref[d][a] - ep[d][a] - pure[d][a];
      const double nn = Rendulic::of(ref[d]).norm();
      return nn > 0 ? Rendulic::of(e).norm() / nn : 0.0;
    });
  }
  // Paths relative to the campaign file's folder: tables of copies of one campaign compare byte for byte.
  const fs::path base = fs::absolute(fs::path(c.source)).parent_path();
  tab.attrs["campaign"] = fs::path(c.source).filename().string();
  if (!c.settings.empty()) tab.attrs["settings"] = c.settings;
  tab.attrs["state"] = c.states[state].name + " (" + fs::relative(c.states[state].checkpoint, base).string() + ")";
  tab.attrs["study"] = c.studies[study].name;
  tab.attrs["angle_convention"] = c.probe.convention + " (rendulic: alpha = atan(dz/dr), dr = sqrt(2) dx, paper eqs 9-10)";
  tab.attrs["strain_sign"] = "compression positive";
  tab.attrs["pure_crushing"] = "de_*_pure: strain of the pure-crushing run; eq15_error = |de_ref - de_ep - de_pure| / |de_ref| (Fig. 9c-d)";
  return tab;
}

size_t gather_campaign(const Campaign& c) {
  std::error_code ec;
  fs::create_directories(c.output + "/tables", ec);
  size_t n = 0;
  for (size_t s = 0; s < c.states.size(); ++s)
    for (size_t u = 0; u < c.studies.size(); ++u, ++n)
      campaign_table(c, s, u).write(c.output + "/tables/" + c.states[s].name + "__" + c.studies[u].name);
  return n;
}

}  // namespace cp
