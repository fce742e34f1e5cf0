#include "app/job_file.hpp"

#include <fmt/core.h>

#include <filesystem>

#include "app/sections.hpp"

namespace cp {

using namespace schema;

void JobConfig::fail(const std::string& key, const std::string& what) const {
  throw InputError(key_message(source, set, key, what));
}

namespace {

template <class T> Section<JobConfig> in_job(const Section<T>& s, T JobConfig::*m) {
  return lift<JobConfig, T>(s, [m](JobConfig& c) -> T& { return c.*m; });
}

Section<JobConfig> job_section() {
  Section<JobConfig> s{"job", "what to run and where its outputs go"};
  s.rows = {
      {"kind", "", any(), "prepare: specimen + confinement; oedometer: path A-B-C; envelope: probes (after the path with "
                          "[oedometer]); triaxial: drained compression",
       field(&JobConfig::kind), {"prepare", "oedometer", "envelope", "triaxial"}},
      {"output", "", any(), "folder of the outputs (created)", field(&JobConfig::output)},
      {"threads", "", capped(ge(1), sections::kMaxThreads), "OpenMP threads (results are bit-identical for any count; the cap: far beyond any node)", field(&JobConfig::threads), {}, {}},
      {"checkpoint", "", any(), "start from this checkpoint instead of generating and confining a specimen (\"\": generate)",
       field(&JobConfig::checkpoint)},
      {"progress_interval", "steps", ge(1), "steps between history rows", field(&JobConfig::progress_interval)},
      {"checkpoint_interval", "steps", capped(ge(0), 1e12),
       "steps between checkpoints of the running state along the path (checkpoint.h5, written atomically: run --resume "
       "continues a leg or hold from the last one, bit-identically; also a job.checkpoint for a new job; 0: none)",
       field(&JobConfig::checkpoint_interval)},
  };
  s.check = [](JobConfig& c, Document& d, const std::string&) {
    if (c.output.empty()) d.fail("job.output", "must not be empty");
  };
  return s;
}

Section<JobConfig> output_section() {
  Section<JobConfig> s{"output", "frames over time (VTU series for ParaView, LAMMPS dumps for OVITO / rerun) and progress"};
  auto o = [](auto m) { return [m](JobConfig& c) -> Ref { return &(c.out.*m); }; };
  s.rows = {
      {"particle_interval", "steps", capped(ge(0), 1e12), "steps between particle and wall frames of the path (0: none)",
       o(&OutputSpec::particle_interval)},
      {"contact_interval", "steps", capped(ge(0), 1e12), "steps between contact frames (Fn, Ft, sliding) of the path (0: none)",
       o(&OutputSpec::contact_interval)},
      {"vtu", "", any(), "frames as VTU files with .pvd series (ParaView, meshio)", o(&OutputSpec::vtu)},
      {"lammps", "", any(), "frames as LAMMPS text dumps (OVITO, LAMMPS rerun)", o(&OutputSpec::lammps)},
      {"probe_frames", "", any(), "every probe writes its own frames with the same intervals", o(&OutputSpec::probe_frames)},
      {"heartbeat_s", "s", capped(ge(0), 1e6), "a progress line of each running probe every this many seconds (0: none)",
       o(&OutputSpec::heartbeat_s)},
  };
  // Frames asked for with both formats off would be written nowhere.
  s.check = [](JobConfig& c, Document& d, const std::string& path) {
    if (c.out.vtu || c.out.lammps) return;
    for (const char* k : {".particle_interval", ".contact_interval"})
      if (d.has(path + k) && (k[1] == 'p' ? c.out.particle_interval : c.out.contact_interval) > 0)
        d.fail(path + k, "frames need a format: " + path + ".vtu and " + path + ".lammps are both false (lines " +
                             std::to_string(d.line(path + ".vtu")) + ", " + std::to_string(d.line(path + ".lammps")) + ")");
  };
  return s;
}

Section<JobConfig> triaxial_section() {
  Section<JobConfig> s{"triaxial", "drained triaxial compression, paper Fig. 5a (kind = \"triaxial\")"};
  auto t = [](auto m) { return [m](JobConfig& c) -> Ref { return &(c.triaxial.*m); }; };
  s.rows = {
      {"cell_pressure", "Pa", capped(gt(0), 1e11), "sigma_3, servo-held", t(&TriaxialSpec::cell_pressure), {}, between(1.0, 1e10)},
      {"rate", "1/s", gt(0), "axial strain rate", t(&TriaxialSpec::rate)},
      {"axial_strain", "-", between(0, 0.5, true, true), "the test ends at this axial strain", t(&TriaxialSpec::axial_strain)},
      {"relative_density", "-", between(0, 1, true, true), "target Dr between the material's own density limits",
       t(&TriaxialSpec::relative_density)},
      {"packing_friction", "-", ge(0), "friction while packing, instead of relative_density", t(&TriaxialSpec::packing_friction), {}, {},
       false, true, "unset (relative_density decides)"},
      {"packing_mu_max", "-", gt(0), "the loose limit e_max: compaction at this friction", t(&TriaxialSpec::packing_mu_max)},
      {"dr_tol", "-", gt(0), "the bisection on the packing friction stops within this of the target Dr", t(&TriaxialSpec::dr_tol)},
      {"max_bisections", "", ge(1), "bisection steps at most", t(&TriaxialSpec::max_bisections)},
      {"crushable", "", any(), "grains may break during the test (needs [crushing])", field(&JobConfig::triaxial_crushable)},
  };
  s.shown = [](const JobConfig& c) { return c.kind == "triaxial"; };
  s.check = [](JobConfig& c, Document& d, const std::string& path) {
    if (d.has(path + ".packing_friction") && d.has(path + ".relative_density"))
      d.fail(path + ".relative_density", "contradicts " + path + ".packing_friction (line " + std::to_string(d.line(path + ".packing_friction")) +
                                             "): give one of them");
  };
  return s;
}

const Row<JobConfig>* job_key_row(const std::string& key);

Section<CalibParameter> parameter_section() {
  Section<CalibParameter> s{"parameters", "one calibrated parameter"};
  s.rows = {
      {"key", "", any(), "the key it sets in each trial", field(&CalibParameter::key),
       {"crushing.sigma_lim0", "crushing.var", "crushing.m", "crushing.truncation", "material.mu", "material.G"}},
      {"lo", "", any(), "lower end of the search box (in the key's unit)", field(&CalibParameter::lo)},
      {"hi", "", any(), "upper end of the search box", field(&CalibParameter::hi)},
      {"log", "", any(), "search in ln(value) (lo > 0)", field(&CalibParameter::log)},
  };
  s.check = [](CalibParameter& p, Document& d, const std::string& path) {
    for (const char* k : {".key", ".lo", ".hi"})
      if (!d.has(path + k)) d.fail(path, std::string("needs ") + (k + 1));
    if (!(p.hi > p.lo)) d.fail(path + ".hi", "must be > lo (" + format_number(p.lo) + ")");
    if (p.log && !(p.lo > 0)) d.fail(path + ".lo", "a log-scaled parameter needs lo > 0");
    if (!(p.lo >= 0)) d.fail(path + ".lo", "must be >= 0");
    // The search box lies within the range of the key it sets: every trial is a job the job file would accept.
    const Row<JobConfig>* row = job_key_row(p.key);
    for (const auto& [k, v] : {std::pair<const char*, double>{".lo", p.lo}, {".hi", p.hi}})
      if (row && !row->range.contains(v))
        d.fail(path + k, "must be " + row->range.violated_by(v) + ", the range of " + p.key + " (got " + format_number(v) + ")");
    if (row) p.unit = row->unit.empty() ? "-" : row->unit, p.description = row->doc;  // the trial log's column metadata
  };
  return s;
}

Section<JobConfig> calibration_section() {
  Section<JobConfig> s{"calibration", "crushprobe calibrate: parameters fitted to targets (probes/calibration.hpp)"};
  auto k = [](auto m) { return [m](JobConfig& c) -> Ref { return &(c.calib.*m); }; };
  s.rows = {
      {"targets", "", any(), "the targets file ([[target]]), relative to this file", field(&JobConfig::calib_targets)},
      {"max_trials", "", ge(1), "trials in all (logged ones included)", k(&CalibrationSpec::max_trials)},
      {"parallel", "", capped(ge(1), sections::kMaxThreads), "trials at once, one thread each", k(&CalibrationSpec::parallel)},
      {"min_distance", "-", between(0, 0.5, true, true), "normalised distance below which a proposal is an existing trial",
       k(&CalibrationSpec::min_distance)},
  };
  s.children = {array_of<JobConfig, CalibParameter>("parameters", "one calibrated parameter", parameter_section(),
                                                    [](JobConfig& c) -> std::vector<CalibParameter>& { return c.calib.params; }, false)};
  s.shown = [](const JobConfig& c) { return c.calibration; };
  s.check = [](JobConfig& c, Document& d, const std::string& path) {
    c.calibration = true;
    if (!d.has(path + ".targets")) d.fail(path + ".targets", "required: the path of a targets file");
    if (!d.has(path + ".parameters")) d.fail(path + ".parameters", "required: an array of { key, lo, hi, log } tables");
    for (size_t i = 0; i < c.calib.params.size(); ++i)
      for (size_t j = 0; j < i; ++j)
        if (c.calib.params[i].key == c.calib.params[j].key) {
          const std::string at = path + ".parameters[" + std::to_string(i) + "].key";
          d.fail(at, "'" + c.calib.params[i].key + "' appears twice (parameters[" + std::to_string(j) + "], line " +
                         std::to_string(d.line(path + ".parameters[" + std::to_string(j) + "].key")) + ")");
        }
  };
  return s;
}

void check_job(JobConfig& c, Document& d) {
  c.solver.seed = c.specimen.seed;
  c.solver.threads = c.threads;
  c.envelope.threads = c.threads;
  c.oedometer = d.has("oedometer");
  c.oedo.check_interval = c.stage_check_interval();
  if (d.has("triaxial") && c.kind != "triaxial") d.fail("triaxial", "only with job.kind = \"triaxial\"");
  if (c.triaxial_crushable && !c.crushing.enabled) d.fail("triaxial.crushable", "needs a [crushing] section");
  // Sections the job's kind would never read: both keys named (job.kind by its line, or as the default).
  const std::string kind_at = d.line("job.kind") ? "job.kind, line " + std::to_string(d.line("job.kind")) : "job.kind by default";
  if (c.oedometer && (c.kind == "prepare" || c.kind == "triaxial"))
    d.fail("oedometer", "a " + c.kind + " job runs no oedometric path (" + kind_at + ")");
  for (const char* sec : {"envelope", "probe"})
    if (d.has(sec) && c.kind != "envelope") d.fail(sec, "a " + c.kind + " job runs no probes: only with job.kind = \"envelope\" (" + kind_at + ")");
  sections::refuse_convention_off_rendulic(d, c.envelope.plane, "envelope.plane");
  if (!c.checkpoint.empty()) {
    if (c.kind == "triaxial") d.fail("job.checkpoint", "a triaxial job packs its own specimen");
    for (const auto& [key, line] : d.keys_set())
      if (key.rfind("specimen.", 0) == 0 || key.rfind("confinement.", 0) == 0)
        d.fail(key, "contradicts job.checkpoint (line " + std::to_string(d.line("job.checkpoint")) +
                        "): a state read from a checkpoint is neither generated nor confined");
  }
  if (c.calibration) {
    if (!c.crushing.enabled) d.fail("calibration", "needs a [crushing] section");
    if (!c.oedometer) d.fail("calibration", "needs an [oedometer] section");
    if (!c.checkpoint.empty()) d.fail("job.checkpoint", "a calibration prepares its own compacted specimen");
    std::filesystem::path tp = c.calib_targets;
    if (tp.is_relative()) tp = std::filesystem::path(c.source).parent_path() / tp;
    c.calib_targets = tp.string();
    c.calib.log_csv = c.output + "/calibration_trials.csv";
  }
}

// The README's default job, as the keys where it differs from the defaults of the plain specs.
const char* kDefaultJob = R"([job]
kind = "envelope"
[crushing]
[oedometer]
points = [31.5e6]
rate = 80.0
[probe]
energy_ledger = true
)";

const char* kDefaultHeader = R"(# crushprobe default job: the paper's point A (§4.2) on the small specimen. The small specimen (paper
# §4.1: 4389 grains, ~2.85 mm cube) is confined isotropically to 1 MPa, loaded oedometrically with crushing
# to sigma_z = 31.5 MPa (point A: the leg stops exactly there and the state is held until no grain has broken
# for 20000 steps), and probed: 16 stress directions + DC x 3 models (reference, non-crushable, elastic;
# paper §3.2), |ds| = 1 % of sigma_1 (Table 4's convention). Writes the envelope table (CSV + HDF5), its fits,
# its plot, the per-probe crushing events and the proximity spectrum at A, and the energy balance of every
# probe (probe.energy_ledger: work, stored energy, dissipation by sliding, damping and crushing, closure).
# About 12 minutes on 2 cores.
# mu, sigma_lim0 and var: Table 1 of the paper is unknown; calibrated together to its Table 2 (mid specimen,
# 10397 grains, A-B-C) with `crushprobe calibrate verification/calibration/calib_table2_mid.toml`
# (verification/calibration/README.md). G and nu are first guesses the calibration kept.
# Every key is listed with its default and unit ([unit]); a commented section or key is off in this job.
# The key reference (types, ranges): docs/keys.md.
)";

}  // namespace

const FileKind<JobConfig>& job_file_kind();

namespace {
// The schema row of a job-file key ("material.G": range, unit, doc); nullptr when there is no such key.
const Row<JobConfig>* job_key_row(const std::string& key) {
  const size_t dot = key.find('.');
  for (const Section<JobConfig>& s : job_file_kind().sections)
    if (s.name == key.substr(0, dot))
      if (const Row<JobConfig>* r = find_row(s, key.substr(dot + 1))) return r;
  return nullptr;
}
}  // namespace

const FileKind<JobConfig>& job_file_kind() {
  static const FileKind<JobConfig> k = [] {
    FileKind<JobConfig> f{"job", "crushprobe run FILE, crushprobe calibrate FILE"};
    Section<JobConfig> crushing = in_job(sections::crushing(), &JobConfig::crushing);
    crushing.shown = [](const JobConfig& c) { return c.crushing.enabled; };
    Section<JobConfig> oedometer = in_job(sections::oedometer(), &JobConfig::oedo);
    oedometer.shown = [](const JobConfig& c) { return c.oedometer; };
    Section<JobConfig> probe = lift<JobConfig, ProbeSpec>(sections::probe(), [](JobConfig& c) -> ProbeSpec& { return c.envelope.probe; });
    f.sections = {job_section(),
                  in_job(sections::specimen(), &JobConfig::specimen),
                  in_job(sections::material(), &JobConfig::material),
                  in_job(sections::walls(), &JobConfig::walls),
                  in_job(sections::solver(), &JobConfig::solver),
                  in_job(sections::contact(), &JobConfig::solver),
                  in_job(sections::confinement(), &JobConfig::confinement),
                  crushing,
                  oedometer,
                  triaxial_section(),
                  in_job(sections::envelope(), &JobConfig::envelope),
                  probe,
                  output_section(),
                  calibration_section()};
    f.check = check_job;
    return f;
  }();
  return k;
}

namespace {
JobConfig read_job(Document d) {
  JobConfig c;
  c.source = d.name();
  read_file(job_file_kind(), c, d);
  c.raw = d.text();
  c.set = d.keys_set();
  c.warnings = d.warnings();
  return c;
}
}  // namespace

JobConfig parse_job_file(const std::string& text, const std::string& source) { return read_job(Document::parse(text, source)); }

JobConfig load_job_file(const std::string& path) { return read_job(Document::load(path, "job file")); }

const std::string& default_config_text() {
  static const std::string text = kDefaultHeader + render(job_file_kind(), parse_job_file(kDefaultJob, "<default job>"), "");
  return text;
}

std::string dump_values(const JobConfig& c) { return render(job_file_kind(), c, ""); }

// ------------------------------------------------------------------------------------------- targets files
namespace {
Section<CalibTarget> target_section() {
  Section<CalibTarget> s{"target", "one calibration target"};
  s.rows = {
      {"name", "", any(), "output name, \"<point>.<quantity>\": events, N, gen1..3, sz, sx, sy, K0, n, n_mc, ig, mass_lost, overshoot",
       field(&CalibTarget::name)},
      {"value", "", any(), "target value (in the output's unit)", field(&CalibTarget::value)},
      {"tol", "", gt(0), "tolerance: relative (relative = true) or absolute", field(&CalibTarget::tol)},
      {"relative", "", any(), "tol is relative (counts): residual ln(1 + y) against ln(1 + value)", field(&CalibTarget::relative)},
      {"weight", "-", ge(0), "weight in the loss", field(&CalibTarget::weight)},
      {"source", "", any(), "where the value comes from", field(&CalibTarget::source)},
  };
  s.check = [](CalibTarget& t, Document& d, const std::string& path) {
    for (const char* k : {".name", ".value", ".tol"})
      if (!d.has(path + k)) d.fail(path + k, "required");
    // "<point>.<quantity>": a name no trial outputs would count as missed in every trial.
    const size_t dot = t.name.find('.');
    const std::string point = t.name.substr(0, dot), q = dot == std::string::npos ? "" : t.name.substr(dot + 1);
    if (point.size() != 1 || point[0] < 'A' || point[0] > 'Z')
      d.fail(path + ".name", "must be \"<point>.<quantity>\" with a point A..Z (got '" + t.name + "')");
    const std::vector<std::string> quantities = target_quantities();
    if (std::find(quantities.begin(), quantities.end(), q) == quantities.end()) {
      std::string what = "unknown quantity '" + q + "' (one of";
      for (const std::string& k : quantities) what += " " + k;
      what += ")";
      const std::string sg = suggestion(q, quantities);
      if (!sg.empty()) what += "; did you mean '" + point + "." + sg + "'?";
      d.fail(path + ".name", what);
    }
  };
  return s;
}
}  // namespace

const FileKind<TargetsFile> & targets_file_kind() {
  static const FileKind<TargetsFile> k = [] {
    FileKind<TargetsFile> f{"targets", "[calibration] targets of crushprobe calibrate"};
    f.sections = {array_of<TargetsFile, CalibTarget>("target", "one calibration target", target_section(),
                                                     [](TargetsFile& t) -> std::vector<CalibTarget>& { return t.targets; }, false)};
    f.check = [](TargetsFile& t, Document& d) {
      if (t.targets.empty()) d.fail("target", "expected [[target]] tables");
      for (size_t i = 0; i < t.targets.size(); ++i)
        for (size_t j = 0; j < i; ++j)
          if (t.targets[i].name == t.targets[j].name)
            d.fail("target[" + std::to_string(i) + "].name", "'" + t.targets[i].name + "' appears twice (target[" + std::to_string(j) +
                                                                "], line " + std::to_string(d.line("target[" + std::to_string(j) + "].name")) + ")");
    };
    return f;
  }();
  return k;
}

TargetsFile load_targets(const std::string& path) {
  Document d = Document::load(path, "targets file");
  TargetsFile t;
  read_file(targets_file_kind(), t, d);
  t.source = d.name();
  t.set = d.keys_set();
  return t;
}

std::vector<CalibTarget> load_targets_file(const std::string& path) { return load_targets(path).targets; }

std::vector<std::string> target_quantities() {
  return {"events", "N", "gen1", "gen2", "gen3", "sz", "sx", "sy", "K0", "n", "n_mc", "ig", "mass_lost", "overshoot"};
}

}  // namespace cp
