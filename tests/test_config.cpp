// The input files' schema (app/schema.hpp): the default job is the one it always was, every shipped file parses,
// every key is in docs/keys.md and in the templates, bad input is refused with a one-line error naming the file,
// line and key (a table of cases), implausible values warn, and the state handover applies or refuses the file's
// settings over a checkpoint. The program's exit codes on hostile input: tests/test_cli_hostile.cpp.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "app/campaign_file.hpp"
#include "app/handover.hpp"
#include "app/job_file.hpp"
#include "app/keys.hpp"
#include "solver/io/checkpoint.hpp"
#include "tests/test_util.hpp"

using namespace cp;
namespace fs = std::filesystem;

namespace {
std::string error_of(const std::string& text) {
  try {
    parse_job_file(text, "job.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
// "section.key" of every key line of a template, commented or not (headers: [a.b] and [[a]]).
std::set<std::string> template_keys(const std::string& text) {
  std::set<std::string> keys;
  std::string section;
  std::stringstream ss(text);
  for (std::string l; std::getline(ss, l);) {
    if (l.rfind("# ", 0) == 0) l = l.substr(2);
    if (l.rfind("[", 0) == 0) {
      const size_t a = l.find_first_not_of('['), b = l.find(']');
      section = l.substr(a, b - a);
      continue;
    }
    const size_t eq = l.find(" = ");
    if (eq == std::string::npos || l.find(' ') < eq || section.empty()) continue;
    keys.insert(section + "." + l.substr(0, eq));
  }
  return keys;
}
std::string undecorated(std::string k) {
  for (size_t p; (p = k.find("[]")) != std::string::npos;) k.erase(p, 2);
  return k;
}
}  // namespace

TEST(Config, EmbeddedDefaultParses) {
  const JobConfig c = parse_job_file(default_config_text(), "<embedded default>");
  EXPECT_EQ(c.kind, "envelope");
  EXPECT_EQ(c.specimen.n_grains, 4389u);
  EXPECT_DOUBLE_EQ(c.solver.damping, 0.6);
  EXPECT_TRUE(c.crushing.enabled);  // the default job is point A of the oedometric path, with crushing
  EXPECT_TRUE(c.oedometer);
  EXPECT_TRUE(c.warnings.empty());
}

// The default job generated from the schema is the one embedded before it (ee6f821): every key has the same value,
// but for probe.energy_ledger, which issue 17 switched on in the default job (it observes only: same probes).
TEST(Config, DefaultJobIsTheOneItWas) {
  const fs::path old = fs::path(CRUSHPROBE_SOURCE_DIR) / "tests/golden/default_job_ee6f821.toml";
  JobConfig a = parse_job_file(slurp(old), old.string());
  const JobConfig b = parse_job_file(default_config_text(), "<embedded default>");
  EXPECT_FALSE(a.envelope.probe.energy_ledger);
  EXPECT_TRUE(b.envelope.probe.energy_ledger);
  a.envelope.probe.energy_ledger = true;
  EXPECT_EQ(dump_values(a), dump_values(b));
  EXPECT_EQ(dump_values(b), dump_values(parse_job_file(dump_values(b), "round trip")));  // the template reads back to itself
}

// Every input file in the repository parses (a typo in a shipped file would fail only when someone runs it).
TEST(Config, EveryShippedFileParses) {
  size_t n = 0;
  const fs::path root = CRUSHPROBE_SOURCE_DIR;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it) {
    const std::string name = it->path().filename().string();
    if (it->is_directory() && (name.rfind("build", 0) == 0 || name[0] == '.' || name == "out")) {
      it.disable_recursion_pending();
      continue;
    }
    if (it->path().extension() != ".toml") continue;
    const std::string text = slurp(it->path());
    SCOPED_TRACE(it->path().string());
    // The kind by its table headers at the start of a line (a job written by a run mentions them in comments).
    auto has_header = [&](const std::string& h) { return text.rfind(h, 0) == 0 || text.find("\n" + h) != std::string::npos; };
    if (has_header("[[target]]")) EXPECT_FALSE(load_targets_file(it->path().string()).empty());
    else if (has_header("[campaign]")) EXPECT_GT(load_campaign(it->path().string()).tasks().size(), 0u);
    else EXPECT_TRUE(load_job_file(it->path().string()).warnings.empty());
    ++n;
  }
  EXPECT_GE(n, 10u);
}

// docs/keys.md is `crushprobe keys`: regenerate it with `build/crushprobe keys > docs/keys.md`.
TEST(Config, KeyReferenceIsCurrent) {
  EXPECT_EQ(slurp(fs::path(CRUSHPROBE_SOURCE_DIR) / "docs/keys.md"), key_reference())
      << "docs/keys.md is stale: build/crushprobe keys > docs/keys.md";
}

// Every key the parser knows is in the key reference with a unit column and a doc, and in the template of its kind
// (default-config), which parses.
TEST(Config, EveryKeyIsDocumentedAndInItsTemplate) {
  const std::string ref = key_reference();
  auto check = [&](const std::vector<schema::KeyDoc>& keys, const std::string& tmpl) {
    const std::set<std::string> in_template = template_keys(tmpl);
    for (const schema::KeyDoc& k : keys) {
      EXPECT_NE(ref.find("| `" + k.key + "` |"), std::string::npos) << k.key;
      EXPECT_FALSE(k.doc.empty()) << k.key;
      EXPECT_TRUE(in_template.count(undecorated(k.key))) << k.key << " is not in its template";
    }
    EXPECT_GT(keys.size(), 5u);
  };
  check(schema::describe(job_file_kind()), default_config_text());
  check(schema::describe(campaign_file_kind()), campaign_template());
  check(schema::describe(targets_file_kind()), targets_template());
  EXPECT_NO_THROW(parse_campaign(campaign_template(), "/tmp/campaign_template.toml"));
  // Units where a key has one: moduli, pressures, strengths, lengths, densities.
  for (const schema::KeyDoc& k : schema::describe(job_file_kind()))
    for (const char* name : {"material.G", "walls.G", "confinement.pressure", "crushing.sigma_lim0", "crushing.d0", "material.density",
                             "oedometer.points", "triaxial.cell_pressure"})
      if (k.key == name) EXPECT_FALSE(k.unit.empty() || k.unit == "-") << k.key;
}

TEST(Config, BadInputNamesFileLineAndKey) {
  struct Case { std::string text, expect; };
  const Case cases[] = {
      {"[material]\nGG = 1.0\n", "job.toml: line 2: key 'material.GG': unknown key; did you mean 'material.G'?"},
      {"[materials]\nG = 1.0\n", "job.toml: line 1: key 'materials': unknown section; did you mean 'material'?"},
      {"[material]\nnu = 0.5\n", "job.toml: line 2: key 'material.nu': must be in (-1, 0.5) (got 0.5)"},
      {"[material]\nG = -3e9\n", "job.toml: line 2: key 'material.G': must be > 0 (got -3e9)"},
      {"[material]\nG = \"stiff\"\n", "job.toml: line 2: key 'material.G': expected a number"},
      {"[specimen]\ngrading = []\n", "job.toml: line 2: key 'specimen.grading': expected a non-empty array"},
      {"[specimen]\ngrading = [[1e-4, 0.0], [-2e-4, 1.0]]\n", "job.toml: line 2: key 'specimen.grading': grading: diameters must be > 0"},
      {"[specimen]\npreset = \"huge\"\n", "job.toml: line 2: key 'specimen.preset': must be one of tiny, small, mid, large or custom"},
      {"[job]\nthreads = 0\n", "job.toml: line 2: key 'job.threads': must be >= 1 (got 0)"},
      {"[solver]\ndamping = 1.5\n", "job.toml: line 2: key 'solver.damping': must be in [0, 1) (got 1.5)"},
      {"[job\n", "job.toml: line 1:"},
      {"[crushing]\nsigma_lim0 = -1.0\n", "job.toml: line 2: key 'crushing.sigma_lim0': must be > 0 (got -1.0)"},
      {"[crushing]\nsplit = \"13\"\n", "job.toml: line 2: key 'crushing.split': must be one of 14, 57 or delete (got '13')"},
      {"[crushing]\nenabled = \"yes\"\n", "job.toml: line 2: key 'crushing.enabled': expected true or false"},
      {"[job]\nkind = \"oedometer\"\n[oedometer]\npoints = [31.5e6, -1.0]\n", "job.toml: line 4: key 'oedometer.points': must be > 0 (got -1.0)"},
      {"[job]\nkind = \"oedometer\"\n[oedometer]\nprobe_at = \"D\"\n", "job.toml: line 4: key 'oedometer.probe_at': must name one of the points A..C"},
      {"[probe]\nramp_steps = 4000.0\n", "job.toml: line 2: key 'probe.ramp_steps': expected an integer (got 4000.0)"},
      {"[probe]\ncheck_interval = -5\n", "job.toml: line 2: key 'probe.check_interval': must be >= 1 (got -5)"},
      {"[envelope]\nfirst_deg = inf\n", "job.toml: line 2: key 'envelope.first_deg': must be finite (got inf)"},
      {"# only a comment\n", "job.toml: no keys (an empty or comments-only file)"},
      {"[confinement]\napproach = 1.5\n", "job.toml: line 2: key 'confinement.approach': must be in (0, 1] (got 1.5)"},
      {"[probe]\nmagnitude_of = \"sigma_1\"\n", "did you mean 'sigma1'?"},
  };
  for (const auto& c : cases) {
    const std::string e = error_of(c.text);
    EXPECT_NE(e.find(c.expect), std::string::npos) << "input:\n" << c.text << "got: " << e;
    EXPECT_EQ(e.rfind("job.toml", 0), 0u) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos);  // one line
  }
}

TEST(Config, MissingFileIsInputError) {
  EXPECT_THROW(load_job_file("/nonexistent/job.toml"), InputError);
  EXPECT_THROW(load_job_file("/tmp"), InputError);
}

// Values far outside physical ranges are accepted with a warning naming the key (G = 3.0 where GPa was meant).
TEST(Config, ImplausibleValuesWarn) {
  const JobConfig c = parse_job_file("[material]\nG = 3.0\n[confinement]\npressure = 0.5\n", "j.toml");
  ASSERT_EQ(c.warnings.size(), 2u);
  EXPECT_NE(c.warnings[0].find("j.toml: line 2: key 'material.G': 3.0 Pa is outside the plausible range"), std::string::npos) << c.warnings[0];
  EXPECT_NE(c.warnings[1].find("key 'confinement.pressure'"), std::string::npos);
  EXPECT_TRUE(parse_job_file("[material]\nG = 3e9\n", "j.toml").warnings.empty());
}

TEST(Config, CrushingAndOedometerSections) {
  const JobConfig c = parse_job_file(
      "[job]\nkind = \"envelope\"\n[crushing]\nsigma_lim0 = 1.5e9\nsplit = \"57\"\nvar = 0.2\nfractal_D = 2.6\n[oedometer]\n"
      "points = [1e7, 2e7]\nprobe_at = \"B\"\n",
      "j.toml");
  EXPECT_TRUE(c.crushing.enabled);
  EXPECT_DOUBLE_EQ(c.crushing.params.sigma_lim0, 1.5e9);
  EXPECT_EQ(c.crushing.params.split, "57");
  EXPECT_DOUBLE_EQ(c.crushing.params.var, 0.2);
  EXPECT_DOUBLE_EQ(c.crushing.grading.fractal_D, 2.6);
  ASSERT_EQ(c.oedo.points.size(), 2u);
  EXPECT_EQ(c.oedo.names[1], "B");
  EXPECT_EQ(c.oedo.probe_at, "B");
  EXPECT_FALSE(parse_job_file("[crushing]\nenabled = false\n", "j.toml").crushing.enabled);
}

// [contact] law picks a registry row; anything else is a one-line error naming the key.
TEST(Config, ContactLaw) {
  EXPECT_EQ(parse_job_file(default_config_text(), "d").solver.contact_law, "hertz_mindlin");
  EXPECT_EQ(parse_job_file("[contact]\nlaw = \"lammps_mindlin_force\"\n", "j").solver.contact_law, "lammps_mindlin_force");
  EXPECT_NE(error_of("[contact]\nlaw = \"hooke\"\n").find("key 'contact.law': must be one of hertz_mindlin, lammps_mindlin or lammps_mindlin_force"),
            std::string::npos);
  EXPECT_NE(error_of("[contact]\nlaw = 3\n").find("key 'contact.law': expected a string"), std::string::npos);
  EXPECT_NE(error_of("[contact]\nrule = \"x\"\n").find("key 'contact.rule': unknown key"), std::string::npos);
}

// [probe] is one section for job and campaign files: the same keys, the same integer rules (issue 13: ramp_steps was
// truncated in one reader and exact in the other), and [crushing] the same keys (fractal_D was missing in campaigns).
TEST(Config, JobAndCampaignShareTheirSections) {
  const std::string campaign = "[campaign]\nname = \"c\"\n[[state]]\nname = \"A\"\ncheckpoint = \"a.h5\"\n[probe]\nramp_steps = 1234\n"
                               "[crushing]\nfractal_D = 2.7\ngrading_d_max = 3e-4\nfragment_mass_scaling = false\n";
  const Campaign c = parse_campaign(campaign, "/x/c.toml");
  EXPECT_EQ(c.probe.ramp_steps, 1234u);
  EXPECT_DOUBLE_EQ(c.crushing.grading.fractal_D, 2.7);
  EXPECT_DOUBLE_EQ(c.crushing.grading.d_max, 3e-4);
  EXPECT_FALSE(c.crushing.fragment_mass_scaling);
  for (const char* bad : {"ramp_steps = 12.5", "ramp_steps = -1"}) {
    std::string t = campaign;
    t.replace(t.find("ramp_steps = 1234"), 17, bad);
    EXPECT_THROW(parse_campaign(t, "/x/c.toml"), InputError) << bad;
    EXPECT_THROW(parse_job_file(std::string("[probe]\n") + bad + "\n", "j.toml"), InputError) << bad;
  }
}

// State handover (app/handover.hpp): the keys a file sets in [solver] and [material] apply over a checkpoint and
// are recorded; a strength law other than the state's is refused unless redraw_strengths draws them anew.
TEST(Handover, FileSettingsApplyOrAreRefusedNeverDropped) {
  Simulation s = cp::testing::confined_specimen(100, 1e6, 5, 0.35, 300);
  CrushModel crush(cp::testing::test_crush_params(6e8));
  crush.assign_strengths(s);
  const fs::path dir = fs::temp_directory_path() / ("crushprobe_handover_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string ck = (dir / "s.h5").string();
  write_checkpoint(s, ck, {}, {{"crushing", crush.save()}});
  auto settings = [&](const std::string& text) {
    const JobConfig c = parse_job_file("[job]\ncheckpoint = \"" + ck + "\"\n" + text, "j.toml");
    FileSettings f;
    f.source = c.source, f.set = c.set, f.checkpoint_key = "job.checkpoint";
    f.solver = c.solver, f.material = c.material, f.walls = c.walls, f.crushing = c.crushing;
    return f;
  };
  const std::string law = std::string("[crushing]\nsigma_lim0 = 6e8\n") + cp::testing::kTestCrushKeys;
  {  // nothing set: the state as it was
    const HandedOver h = open_checkpoint(ck, settings(law));
    EXPECT_EQ(h.sim.prm.damping, s.prm.damping);
    EXPECT_EQ(h.sim.materials[0].mu, 0.35);
    EXPECT_EQ(h.sim.dt, s.dt);
    EXPECT_EQ(cp::testing::strengths_by_id(h.sim), cp::testing::strengths_by_id(s));
  }
  {  // set: applied and recorded; the time step follows the modulus
    const HandedOver h = open_checkpoint(ck, settings("[solver]\ndamping = 0.3\n[material]\nG = 6e9\n" + law));
    EXPECT_EQ(h.sim.prm.damping, 0.3);
    EXPECT_EQ(h.sim.materials[0].G, 6e9);
    EXPECT_EQ(h.sim.materials[0].mu, 0.35);  // not set: the state's
    EXPECT_LT(h.sim.dt, s.dt);
    std::string all;
    for (const auto& a : h.applied) all += a + "\n";
    EXPECT_NE(all.find("solver.damping = 0.3 (state: 0.6)"), std::string::npos) << all;
    EXPECT_NE(all.find("material.G = 6e9 (state: 3e9)"), std::string::npos) << all;
  }
  try {  // another strength law: refused, naming the key
    open_checkpoint(ck, settings(std::string("[crushing]\nsigma_lim0 = 8e8\n") + cp::testing::kTestCrushKeys));
    ADD_FAILURE() << "another sigma_lim0 was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("j.toml: line 4: key 'crushing.sigma_lim0': 8e8 differs from the state's 6e8"), std::string::npos)
        << e.what();
  }
  {  // ... unless the strengths are drawn anew
    const HandedOver h =
        open_checkpoint(ck, settings(std::string("[crushing]\nsigma_lim0 = 8e8\nredraw_strengths = true\n") + cp::testing::kTestCrushKeys));
    Simulation fresh = s;
    std::fill(fresh.p.strength.begin(), fresh.p.strength.end(), 0.0);
    CrushModel(cp::testing::test_crush_params(8e8)).assign_strengths(fresh);
    EXPECT_EQ(cp::testing::strengths_by_id(h.sim), cp::testing::strengths_by_id(fresh));
  }
  EXPECT_THROW(open_checkpoint((dir / "none.h5").string(), settings("")), InputError);
  fs::remove_all(dir);
}
