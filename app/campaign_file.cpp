#include "app/campaign_file.hpp"

#include <fmt/core.h>

#include <filesystem>
#include <set>

#include "app/handover.hpp"
#include "app/sections.hpp"

namespace cp {

using namespace schema;
namespace fs = std::filesystem;

namespace {

bool safe_name(const std::string& s) {
  if (s.empty()) return false;
  for (char ch : s)
    if (!(std::isalnum((unsigned char)ch) || ch == '-' || ch == '_' || ch == '.')) return false;
  return true;
}

template <class T> Section<CampaignFile> in_plan(const Section<T>& s, T Campaign::*m) {
  return lift<CampaignFile, T>(s, [m](CampaignFile& f) -> T& { return f.plan.*m; });
}
template <class M> Bind<CampaignFile> plan_field(M Campaign::*m) {
  return [m](CampaignFile& f) -> Ref { return &(f.plan.*m); };
}

Section<CampaignFile> campaign_section() {
  Section<CampaignFile> s{"campaign", "name, outputs and threads of the campaign"};
  s.rows = {
      {"name", "", any(), "letters, digits, '-', '_' and '.'", plan_field(&Campaign::name)},
      {"output", "", any(), "folder of the results, relative to this file", plan_field(&Campaign::output), {}, {}, false, false,
       "\"<name>_out\""},
      {"threads", "", capped(ge(1), sections::kMaxThreads), "probes at once per process (each probe single-threaded), and the threads of a state's preparation (the cap: far beyond any node)", plan_field(&Campaign::threads)},
      {"prepare_checkpoint_s", "s", capped(ge(0), 1e6), "a state's radial path is checkpointed (<checkpoint>.partial.h5) this often, at an increment's end (0: every increment)",
       plan_field(&Campaign::prepare_checkpoint_s)},
  };
  s.check = [](CampaignFile& f, Document& d, const std::string& path) {
    if (!safe_name(f.plan.name)) d.fail(path + ".name", "letters, digits, '-', '_' and '.' only");
  };
  return s;
}

Section<CampaignState> prepare_section() {
  Section<CampaignState> s{"prepare", "made when the checkpoint is missing: generated, confined, then a radial path"};
  auto q = [](auto m) { return [m](CampaignState& c) -> Ref { return &(c.preparation.*m); }; };
  auto r = [](auto m) { return [m](CampaignState& c) -> Ref { return &(c.preparation.path.*m); }; };
  s.rows = {
      {"grains", "", ge(2), "grains of the generated specimen (4389 / 10397 / 35083: small / mid / large)", q(&StatePreparation::grains)},
      {"seed", "", ge(0), "seed of its random streams", q(&StatePreparation::seed)},
      {"eta", "-", between(0, 3, false, true), "radial path at eta = q/p (paper §5)", r(&RadialPathSpec::eta), {}, {}, false, true},
      {"p_stop", "Pa", capped(gt(0), 1e11), "the path stops at this mean stress ...", r(&RadialPathSpec::p_stop), {}, between(1.0, 1e10), false, true,
       "unset"},
      {"ig_stop", "-", gt(0), "... or at this grading index I_G (Table 4)", r(&RadialPathSpec::ig_stop), {}, {}, false, true, "unset"},
      {"dp_fraction", "-", between(0, 1, true, false), "increments of p, as a fraction of p", r(&RadialPathSpec::dp_fraction), {}, {},
       false, true},
      {"from", "", any(), "an earlier state whose radial path this one continues (its grains, seed and eta)", q(&StatePreparation::from),
       {}, {}, false, false, "\"\" (from the confinement)"},
  };
  s.check = [](CampaignState& c, Document& d, const std::string& path) {
    c.prepare = true;
    for (const char* k : {".eta", ".p_stop", ".ig_stop", ".dp_fraction"}) c.preparation.radial |= d.has(path + k);
    if (c.preparation.radial && !(c.preparation.path.p_stop > 0) && !(c.preparation.path.ig_stop > 0))
      d.fail(path + ".eta", "a radial path needs p_stop or ig_stop");
  };
  return s;
}

Section<CampaignState> state_section() {
  Section<CampaignState> s{"state", "an initial state"};
  s.rows = {
      {"name", "", any(), "letters, digits, '-', '_' and '.'", field(&CampaignState::name)},
      {"checkpoint", "", any(), "its checkpoint (e.g. point_A.h5 of an oedometer job), relative to this file",
       field(&CampaignState::checkpoint)},
  };
  s.children = {prepare_section()};
  s.check = [](CampaignState& c, Document& d, const std::string& path) {
    if (!safe_name(c.name)) d.fail(path + ".name", "required; letters, digits, '-', '_' and '.' only");
    if (c.checkpoint.empty()) d.fail(path + ".checkpoint", "required");
  };
  return s;
}

Section<CampaignFile> probe_section() {
  Section<CampaignFile> s = in_plan(sections::probe(), &Campaign::probe);
  s.doc = "the probes: directions, models and one probe (paper §3)";
  s.rows.insert(s.rows.begin(),
                {{"plane", "", any(), sections::kPlaneDoc, plan_field(&Campaign::plane), sections::kPlanes},
                 {"directions", "", capped(ge(1), 3600), "directions over 360 deg (the cap: 0.1 deg apart)", plan_field(&Campaign::directions)},
                 {"first_deg", "deg", any(), "the first direction", plan_field(&Campaign::first_deg)},
                 {"models", "", any(), "the tasks of each direction", field(&CampaignFile::models),
                  {"reference", "noncrushable", "elastic", "load_unload_reference", "load_unload_noncrushable", "pure_crushing",
                   "pure_crushing_probed"}}});
  return s;
}

Section<CampaignFile> study_section() {
  Section<CampaignFile> s{"study", "studies: the product of the listed values (one axis each)"};
  s.rows = {
      {"damping", "-", between(0, 1, false, true), "local damping of the probes (default: the state's)", field(&CampaignFile::damping),
       {}, {}, false, true},
      {"split", "", any(), "split patterns (default: [crushing] split)", field(&CampaignFile::split), split_names(), {}, false, true},
  };
  // A value listed twice would make two studies of one name, whose tasks write the same result files.
  s.check = [](CampaignFile& f, Document& d, const std::string& path) {
    for (size_t i = 0; i < f.damping.size(); ++i)
      for (size_t j = 0; j < i; ++j)
        if (f.damping[i] == f.damping[j]) d.fail(path + ".damping", format_number(f.damping[i]) + " appears twice");
  };
  return s;
}

std::string number_tag(double v) { return fmt::format("{}", v); }

void check_campaign(CampaignFile& f, Document& d) {
  Campaign& c = f.plan;
  c.source = d.name();
  for (const char* sec : {"campaign", "state", "probe"})
    if (!d.has(sec)) d.fail(sec, std::string("missing section") + (std::string(sec) == "state" ? ": expected [[state]] tables" : ""));
  const fs::path base = fs::absolute(fs::path(c.source)).parent_path();
  auto resolve = [&](const std::string& p) { return fs::path(p).is_absolute() ? p : (base / p).lexically_normal().string(); };
  c.output = resolve(c.output.empty() ? c.name + "_out" : c.output);
  std::set<std::string> names;
  for (size_t i = 0; i < c.states.size(); ++i) {
    CampaignState& s = c.states[i];
    if (!names.insert(s.name).second) d.fail("state[" + std::to_string(i) + "].name", "'" + s.name + "' appears twice");
    s.checkpoint = resolve(s.checkpoint);
  }
  // A continued path (prepare.from): the earlier state's grains, seed and eta, and a stop further along its path.
  for (size_t i = 0; i < c.states.size(); ++i) {
    StatePreparation& q = c.states[i].preparation;
    if (q.from.empty()) continue;
    const std::string key = "state[" + std::to_string(i) + "].prepare.";
    long j = -1;
    for (size_t k = 0; k < i; ++k)
      if (c.states[k].name == q.from) j = (long)k;
    if (j < 0) d.fail(key + "from", "'" + q.from + "' is not the name of an earlier [[state]]");
    const StatePreparation& f = c.states[(size_t)j].preparation;
    if (!c.states[(size_t)j].prepare || !f.radial) d.fail(key + "from", "state '" + q.from + "' has no radial path to continue");
    if (!q.radial) d.fail(key + "from", "needs a stop of its own (ig_stop or p_stop)");
    for (const char* k : {"grains", "seed"})
      if (d.has(key + k)) d.fail(key + k, std::string("is that of state '") + q.from + "' (prepare.from): give one of them");
    if (d.has(key + "eta") && q.path.eta != f.path.eta)
      d.fail(key + "eta", "differs from that of state '" + q.from + "' whose path it continues (prepare.from)");
    if (q.path.ig_stop > 0 && f.path.ig_stop > 0 && !(q.path.ig_stop > f.path.ig_stop))
      d.fail(key + "ig_stop", "must exceed that of state '" + q.from + "' (" + format_number(f.path.ig_stop) + "), whose path it continues");
    if (q.path.p_stop > 0 && f.path.p_stop > 0 && !(q.path.p_stop > f.path.p_stop))
      d.fail(key + "p_stop", "must exceed that of state '" + q.from + "' (" + format_number(f.path.p_stop) + "), whose path it continues");
    q.from_index = j;
    q.grains = f.grains;
    q.seed = f.seed;
    q.path.eta = f.path.eta;
  }
  c.models.clear();
  for (const std::string& m : f.models)
    for (TaskModel t : {TaskModel::Reference, TaskModel::NonCrushable, TaskModel::Elastic, TaskModel::LoadUnloadReference,
                        TaskModel::LoadUnloadNonCrushable, TaskModel::PureCrushing, TaskModel::PureCrushingProbed})
      if (m == to_string(t)) c.models.push_back(t);
  if (c.models.empty()) d.fail("probe.models", "must not be empty");
  // In the deviatoric plane the tables are a deviatoric envelope's: the parallel probes only (the load-unload and
  // pure-crushing columns are Rendulic).
  sections::refuse_convention_off_rendulic(d, c.plane, "probe.plane");
  if (c.plane == "deviatoric")
    for (TaskModel m : c.models)
      if (m != TaskModel::Reference && m != TaskModel::NonCrushable && m != TaskModel::Elastic)
        d.fail("probe.models", std::string("'") + to_string(m) + "' is a Rendulic-plane model: probe.plane = \"deviatoric\" (line " +
                                   std::to_string(d.line("probe.plane")) + ") runs reference, noncrushable and elastic");
  for (TaskModel m : c.models)
    if ((m == TaskModel::PureCrushing || m == TaskModel::PureCrushingProbed) && !c.crushing.enabled)
      d.fail("probe.models", std::string(to_string(m)) + " needs a [crushing] section");
  if (d.has("study.split") && !c.crushing.enabled) d.fail("study.split", "needs a [crushing] section");
  if (d.has("study.damping") && d.has("solver.damping"))
    d.fail("study.damping", "contradicts solver.damping (line " + std::to_string(d.line("solver.damping")) + "): give one of them");
  // Studies: the Cartesian product of the listed values.
  const std::vector<double> dampings = f.damping.empty() ? std::vector<double>{-1} : f.damping;
  const std::vector<std::string> splits = f.split.empty() ? std::vector<std::string>{""} : f.split;
  c.studies.clear();
  for (double dv : dampings)
    for (const std::string& s : splits) {
      CampaignStudy u;
      u.damping = dv;
      u.split = s;
      std::string n;
      if (dv >= 0) n += "damping" + number_tag(dv);
      if (!s.empty()) n += (n.empty() ? "" : "_") + std::string("split") + s;
      u.name = n.empty() ? "base" : n;
      c.studies.push_back(u);
    }
  // The state handover of the file's settings to the states read from checkpoints.
  FileSettings fs_;
  fs_.source = c.source;
  fs_.set = d.keys_set();
  fs_.solver = c.solver;
  fs_.material = c.material;
  fs_.walls = c.walls;
  fs_.crushing = c.crushing;
  fs_.threads = 1;
  c.settings = fs_.summary();
  std::map<std::string, std::string> key_of;
  for (size_t i = 0; i < c.states.size(); ++i) key_of[c.states[i].checkpoint] = "state[" + std::to_string(i) + "].checkpoint";
  c.open_state = [fs_, key_of](const std::string& path, bool report) {
    FileSettings f = fs_;
    const auto it = key_of.find(path);
    f.checkpoint_key = it == key_of.end() ? "state" : it->second;
    HandedOver h = open_checkpoint(path, f);
    if (report)
      for (const std::string& a : h.applied) fmt::print(stderr, "[campaign] {}: {}\n", path, a);
    return std::move(h.sim);
  };
}

}  // namespace

const FileKind<CampaignFile>& campaign_file_kind() {
  static const FileKind<CampaignFile> k = [] {
    FileKind<CampaignFile> f{"campaign", "crushprobe campaign FILE"};
    f.sections = {campaign_section(),
                  array_of<CampaignFile, CampaignState>("state", "an initial state", state_section(),
                                                        [](CampaignFile& c) -> std::vector<CampaignState>& { return c.plan.states; },
                                                        false),
                  probe_section(),
                  in_plan(sections::crushing(), &Campaign::crushing),
                  study_section(),
                  in_plan(sections::material(), &Campaign::material),
                  in_plan(sections::walls(), &Campaign::walls),
                  in_plan(sections::solver(), &Campaign::solver),
                  in_plan(sections::contact(), &Campaign::solver),
                  in_plan(sections::confinement(), &Campaign::confinement)};
    f.sections[3].shown = [](const CampaignFile& c) { return c.plan.crushing.enabled; };
    // Optional in a campaign: prepared states use their defaults; set over a checkpoint they apply to it.
    for (size_t k = 5; k < f.sections.size(); ++k) f.sections[k].shown = [](const CampaignFile&) { return false; };
    f.check = check_campaign;
    f.moved = {{"state[].prepare.friction", "the grains' friction is [material] mu"},
               {"state[].prepare.hold_steps", "prepared states are confined by [confinement]"},
               {"state[].prepare.pressure", "the pressure of prepared states is [confinement] pressure"}};
    return f;
  }();
  return k;
}

namespace {
Campaign read_campaign(Document d, std::vector<std::string>* warnings) {
  CampaignFile f;
  read_file(campaign_file_kind(), f, d);
  for (const std::string& w : d.warnings()) {
    if (warnings) warnings->push_back(w);
    else fmt::print(stderr, "crushprobe: warning: {}\n", w);
  }
  return f.plan;
}
}  // namespace

Campaign parse_campaign(const std::string& text, const std::string& source) { return read_campaign(Document::parse(text, source), nullptr); }

Campaign load_campaign(const std::string& path, std::vector<std::string>* warnings) {
  return read_campaign(Document::load(path, "campaign file"), warnings);
}

}  // namespace cp
