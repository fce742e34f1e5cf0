// Campaigns (issue 5): a TOML file expands to stable task keys; strict parsing; a campaign stopped after K
// tasks, or with result files deleted or truncated, resumes without recomputing finished tasks and ends
// bit-identical to an uninterrupted run with another thread count; the tables carry the decomposition columns.
#include <fmt/core.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "app/campaign_file.hpp"
#include "solver/io/columns.hpp"
#include "probes/deviatoric.hpp"
#include "probes/envelope.hpp"
#include "probes/rendulic.hpp"
#include "solver/guards.hpp"
#include "solver/io/checkpoint.hpp"
#include "tests/test_util.hpp"

using namespace cp;
namespace fs = std::filesystem;

namespace {
std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
// A fresh folder holding the state checkpoint (300 grains at 1 MPa) and a campaign file.
std::string make_campaign(const std::string& name, const std::string& models,
                          const std::string& probe = "directions = 2\nfirst_deg = 90\nmagnitude = 0.5\n") {
  static const Simulation s = cp::testing::confined_specimen(300, 1e6, 31);
  const fs::path dir = fs::temp_directory_path() / ("crushprobe_campaign_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  write_checkpoint(s, (dir / "A.h5").string());
  const std::string toml = R"([campaign]
name = "t"
output = "out"
[[state]]
name = "A"
checkpoint = "A.h5"
[probe]
)" + probe + R"(ramp_steps = 1000
max_hold_steps = 20000
models = )" + models + R"(
[crushing]
sigma_lim0 = 5e8
)" + std::string(cp::testing::kTestCrushKeys);
  std::ofstream((dir / "c.toml").string()) << toml;
  return (dir / "c.toml").string();
}
std::map<std::string, std::string> result_files(const Campaign& c) {
  std::map<std::string, std::string> m;
  for (const CampaignTask& t : c.tasks()) m[t.key] = slurp(c.result_path(t));
  return m;
}
}  // namespace

TEST(Campaign, ExpandsToStableKeysAndRejectsBadInput) {
  const std::string text = R"([campaign]
name = "k"
[[state]]
name = "A"
checkpoint = "a.h5"
[[state]]
name = "B"
checkpoint = "/abs/b.h5"
[probe]
directions = 2
models = ["reference", "pure_crushing"]
[crushing]
sigma_lim0 = 1e9
[study]
damping = [0.6, 0.3]
split = ["14", "delete"]
)";
  const Campaign c = parse_campaign(text, "/some/dir/k.toml");
  EXPECT_EQ(c.states[0].checkpoint, "/some/dir/a.h5");
  EXPECT_EQ(c.states[1].checkpoint, "/abs/b.h5");
  EXPECT_EQ(c.output, "/some/dir/k_out");
  ASSERT_EQ(c.studies.size(), 4u);
  EXPECT_EQ(c.studies[3].name, "damping0.3_splitdelete");
  const auto t = c.tasks();
  ASSERT_EQ(t.size(), 2u * 4 * 2 * 2);
  EXPECT_EQ(t[0].key, "A/damping0.6_split14/a00/ref");
  EXPECT_EQ(t[3].key, "A/damping0.6_split14/a01/pure");
  EXPECT_EQ(t.back().key, "B/damping0.3_splitdelete/a01/pure");
  EXPECT_EQ(t[3].alpha_deg, 180.0);
  EXPECT_EQ(c.result_path(t[0]), "/some/dir/k_out/results/A__damping0.6_split14__a00__ref.csv");
  // `base` with `from` replaced by `to` must be rejected with an error naming `key`.
  auto rejects = [](const std::string& base, const std::string& from, const std::string& to, const std::string& key) {
    std::string s = base;
    s.replace(s.find(from), from.size(), to);
    try {
      parse_campaign(s, "k.toml");
      ADD_FAILURE() << "accepted: " << to;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("key '" + key + "'"), std::string::npos) << e.what();
    }
  };
  auto bad = [&](const std::string& from, const std::string& to, const std::string& key) { rejects(text, from, to, key); };
  bad("directions = 2", "directoins = 2", "probe.directoins");
  bad("\"pure_crushing\"", "\"pure\"", "probe.models");
  bad("[0.6, 0.3]", "[0.6, 1.5]", "study.damping");
  bad("name = \"B\"", "name = \"A\"", "state[1].name");
  bad("name = \"B\"", "name = \"B/x\"", "state[1].name");
  bad("sigma_lim0 = 1e9", "sigma = 1e9", "crushing.sigma");
  // A state prepared by a radial path (paper Table 4): eta and a stop (I_G level or p).
  const std::string radial = R"(checkpoint = "/abs/b.h5"
[state.prepare]
grains = 300
eta = 0.75
ig_stop = 0.75
)";
  std::string tr = text;
  tr.replace(tr.find("checkpoint = \"/abs/b.h5\"\n"), std::string("checkpoint = \"/abs/b.h5\"\n").size(), radial);
  const Campaign cr = parse_campaign(tr, "/some/dir/k.toml");
  ASSERT_TRUE(cr.states[1].prepare && cr.states[1].preparation.radial);
  EXPECT_EQ(cr.states[1].preparation.path.eta, 0.75);
  EXPECT_EQ(cr.states[1].preparation.path.ig_stop, 0.75);
  EXPECT_EQ(cr.states[1].preparation.path.p_stop, 0.0);
  auto bad_r = [&](const std::string& from, const std::string& to, const std::string& key) { rejects(tr, from, to, key); };
  bad_r("eta = 0.75", "eta = 3.5", "state[1].prepare.eta");
  bad_r("ig_stop = 0.75", "ig_stop = -1", "state[1].prepare.ig_stop");
  bad_r("ig_stop = 0.75", "igstop = 0.75", "state[1].prepare.igstop");
  bad_r("ig_stop = 0.75", "dp_fraction = 0.1", "state[1].prepare.eta");  // no stop criterion
  // A state further along B's path (Table 4: three I_G levels on one path): B's grains, seed and eta.
  std::string tc = tr.substr(0, tr.find("[probe]")) + R"([[state]]
name = "C"
checkpoint = "c.h5"
[state.prepare]
from = "B"
ig_stop = 0.8
)" + tr.substr(tr.find("[probe]"));
  const Campaign cc = parse_campaign(tc, "/some/dir/k.toml");
  ASSERT_EQ(cc.states.size(), 3u);
  const StatePreparation& q = cc.states[2].preparation;
  EXPECT_EQ(q.from, "B");
  EXPECT_EQ(q.from_index, 1);
  EXPECT_EQ(q.grains, 300u);
  EXPECT_EQ(q.path.eta, 0.75);
  EXPECT_TRUE(q.radial);
  EXPECT_EQ(cc.states[0].preparation.from_index, -1);
  auto bad_c = [&](const std::string& from, const std::string& to, const std::string& key) { rejects(tc, from, to, key); };
  bad_c("from = \"B\"", "from = \"Z\"", "state[2].prepare.from");              // no such state
  bad_c("from = \"B\"", "from = \"A\"", "state[2].prepare.from");              // A is read from a checkpoint: no path
  bad_c("from = \"B\"", "from = \"C\"", "state[2].prepare.from");              // itself: not an earlier state
  bad_c("ig_stop = 0.8", "ig_stop = 0.7", "state[2].prepare.ig_stop");          // not further along B's path
  bad_c("ig_stop = 0.8\n[probe]", "ig_stop = 0.8\neta = 0.3\n[probe]", "state[2].prepare.eta");  // another path
  bad_c("from = \"B\"\n", "from = \"B\"\ngrains = 500\n", "state[2].prepare.grains");  // B's grains
  bad_c("from = \"B\"\nig_stop = 0.8\n", "from = \"B\"\n", "state[2].prepare.from");  // no stop of its own
}

// probe.plane = "deviatoric" (issue 17): the directions are Lode angles, the task keys say so ('t', so that a folder of
// Rendulic results is not read back), and what a deviatoric campaign cannot run is refused naming the key.
TEST(Campaign, DeviatoricPlaneExpandsToLodeAnglesAndRefusesRendulicOnlyKeys) {
  const std::string text = R"([campaign]
name = "d"
[[state]]
name = "A"
checkpoint = "a.h5"
[probe]
plane = "deviatoric"
directions = 3
models = ["reference", "elastic"]
)";
  const Campaign c = parse_campaign(text, "/some/dir/d.toml");
  EXPECT_EQ(c.plane, "deviatoric");
  const auto t = c.tasks();
  ASSERT_EQ(t.size(), 6u);
  EXPECT_EQ(t[0].key, "A/base/t00/ref");
  EXPECT_EQ(t[5].key, "A/base/t02/e");
  EXPECT_EQ(t[2].alpha_deg, 120.0);
  EXPECT_EQ(parse_campaign(R"([campaign]
name = "r"
[[state]]
name = "A"
checkpoint = "a.h5"
[probe]
models = ["elastic"]
)", "/some/dir/r.toml").plane, "rendulic");  // the default, with the keys "a<NN>" of before
  auto bad = [&](const std::string& from, const std::string& to, const std::string& key) {
    std::string s = text;
    s.replace(s.find(from), from.size(), to);
    try {
      parse_campaign(s, "d.toml");
      ADD_FAILURE() << "accepted: " << to;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("d.toml: line "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("key '" + key + "'"), std::string::npos) << e.what();
    }
  };
  bad("\"deviatoric\"", "\"lode\"", "probe.plane");
  bad("directions = 3", "directions = 3\nconvention = \"xz\"", "probe.convention");  // theta is not a Rendulic angle
  bad("\"elastic\"]", "\"elastic\", \"load_unload_reference\"]", "probe.models");  // the Rendulic-only models
  bad("\"elastic\"]", "\"pure_crushing\"]\n[crushing]", "probe.models");
}

// A deviatoric campaign's table is the deviatoric envelope's (the engine of an envelope job, run_envelope, on the same
// state, Lode angles, models and probe), column for column and bit for bit, energy ledger included; its summary rows
// are the envelope summary's with flow_vol_ratio; the physics: every increment keeps p and points at its theta, and
// the ledger closes.
TEST(Campaign, DeviatoricTableIsTheDeviatoricEnvelopesWithItsEnergyLedger) {
  const Campaign c = load_campaign(make_campaign("dev", R"(["reference", "noncrushable", "elastic"])",
                                                 "plane = \"deviatoric\"\ndirections = 3\nmagnitude = 0.3\nenergy_ledger = true\n"));
  CampaignRunOptions o;
  o.threads = 2;
  o.progress = false;
  EXPECT_EQ(run_campaign(c, o).computed, 9u);
  ASSERT_EQ(gather_campaign(c), 1u);
  const ResultsTable t = campaign_table(c, 0, 0);

  EnvelopeSpec es;
  es.plane = "deviatoric";
  es.directions = 3;
  es.extra_deg.clear();  // as the job file does in the deviatoric plane
  es.probe = c.probe;
  es.threads = 2;
  Simulation start = c.open_state(c.states[0].checkpoint, false);
  start.set_threads(1);
  const CrushModel crush(c.crushing.params);
  const Envelope env = run_envelope(start, es, &crush);
  const ResultsTable e = env.table();
  ASSERT_EQ(t.names, e.names);
  auto same = [](const std::vector<double>& a, const std::vector<double>& b) {
    if (a.size() != b.size()) return false;
    for (size_t k = 0; k < a.size(); ++k)
      if (!(a[k] == b[k] || (std::isnan(a[k]) && std::isnan(b[k])))) return false;
    return true;
  };
  for (size_t k = 0; k < t.names.size(); ++k) EXPECT_TRUE(same(t.cols[k], e.cols[k])) << t.names[k];
  EXPECT_EQ(t.attrs.at("plane"), "deviatoric");
  EXPECT_EQ(t.attrs.at("angle_convention"), e.attrs.at("angle_convention"));
  for (const auto& n : t.names) EXPECT_TRUE(find_column(n).has_value()) << n;

  auto col = [&](const std::string& n) {
    const auto it = std::find(t.names.begin(), t.names.end(), n);
    if (it == t.names.end()) ADD_FAILURE() << "no column " << n;
    return it == t.names.end() ? std::vector<double>(3, NAN) : t.cols[(size_t)(it - t.names.begin())];
  };
  EXPECT_EQ(col("theta_sigma_deg"), (std::vector<double>{0, 120, 240}));
  for (size_t k = 0; k < 3; ++k) {
    const std::array<double, 3> ds = {col("dsigma_x")[k], col("dsigma_y")[k], col("dsigma_z")[k]};
    const double mag = std::sqrt(ds[0] * ds[0] + ds[1] * ds[1] + ds[2] * ds[2]);
    EXPECT_NEAR(mag, probe_magnitude(c.probe, start.measure()), 1e-12 * mag);  // 30 % of sigma_1
    EXPECT_LE(std::abs(col("dsigma_mean")[k]), 1e-15 * mag) << k;
    EXPECT_LT(std::abs(std::remainder(Deviatoric::of(ds).angle_deg() - col("theta_sigma_deg")[k], 360.0)), 1e-9) << k;
  }
  // The ledger of every probe (work, stored, kinetic, sliding, damping, crushing) and what crushing dissipated.
  for (const char* m : {"ref", "ep", "e"})
    for (size_t k = 0; k < 3; ++k) {
      EXPECT_GT(col(std::string("work_") + m)[k], 0.0) << m << " " << k;
      EXPECT_LT(std::abs(col(std::string("closure_") + m)[k]), 0.01) << m << " " << k;
    }
  col("dissipated_pc");
  std::printf("deviatoric campaign: events_ref %g %g %g; closure ref %.2e %.2e %.2e; dissipated_pc %.3e %.3e %.3e J\n",
              col("events_ref")[0], col("events_ref")[1], col("events_ref")[2], col("closure_ref")[0], col("closure_ref")[1],
              col("closure_ref")[2], col("dissipated_pc")[0], col("dissipated_pc")[1], col("dissipated_pc")[2]);

  // The summary: state, study, then the envelope summary's columns (flow_vol_ratio last), its rows for components 0-3.
  const ResultsTable s = campaign_summary(c), es_ = env.summary();
  std::vector<std::string> names = {"state", "study"};
  names.insert(names.end(), es_.names.begin(), es_.names.end());
  ASSERT_EQ(s.names, names);
  EXPECT_EQ(s.names.back(), "flow_vol_ratio");
  EXPECT_EQ(s.attrs.at("plane"), "deviatoric");
  ASSERT_EQ(s.cols[0].size(), 5u);  // total, elastic, plastic uncrushable, plastic crushing, plastic
  for (size_t k = 0; k < es_.names.size(); ++k)
    EXPECT_TRUE(same(std::vector<double>(s.cols[k + 2].begin(), s.cols[k + 2].begin() + 4), es_.cols[k])) << es_.names[k];
  fs::remove_all(fs::path(c.source).parent_path());
}

// Directions lie in [0, 360) whatever first_deg (as the envelope's): 67.5 + 7 x 45 is 22.5, not 382.5.
TEST(Campaign, DirectionsWrapIntoOneTurn) {
  const Campaign c = parse_campaign(R"([campaign]
name = "w"
[[state]]
name = "A"
checkpoint = "a.h5"
[probe]
directions = 8
first_deg = 67.5
models = ["elastic"]
)", "/some/dir/w.toml");
  std::vector<double> a;
  for (const CampaignTask& t : c.tasks()) a.push_back(t.alpha_deg);
  ASSERT_EQ(a.size(), 8u);
  for (double x : a) EXPECT_TRUE(x >= 0 && x < 360) << x;
  EXPECT_DOUBLE_EQ(a[7], 22.5);
}

TEST(Campaign, ResumesBitIdenticallyWithoutRecomputing) {
  const std::string models = R"(["reference", "noncrushable", "elastic", "load_unload_reference", "load_unload_noncrushable", "pure_crushing",
                                  "pure_crushing_probed"])";
  const Campaign full = load_campaign(make_campaign("full", models));
  CampaignRunOptions o;
  o.threads = 2;
  o.progress = false;
  const CampaignRunStats a = run_campaign(full, o);
  EXPECT_EQ(a.computed, 14u);
  ASSERT_EQ(gather_campaign(full), 1u);
  const auto ref = result_files(full);

  // The same campaign on one thread, stopped after 5 tasks, then resumed.
  const Campaign part = load_campaign(make_campaign("part", models));
  o.threads = 1;
  o.max_tasks = 5;
  const CampaignRunStats b = run_campaign(part, o);
  EXPECT_EQ(b.computed, 5u);
  EXPECT_EQ(b.remaining, 9u);
  EXPECT_THROW(gather_campaign(part), InputError);
  // One worker takes the tasks in the dispatcher's order: the 5 finished are the 5 longest by the prior
  // estimate (pure crushing at sigma + ds and load-unload reference of both directions, a pure crushing).
  const auto tasks = part.tasks();
  std::vector<size_t> finished, all;
  for (size_t k = 0; k < tasks.size(); ++k) {
    all.push_back(k);
    if (read_task_result(part.result_path(tasks[k]), tasks[k].key)) finished.push_back(k);
  }
  std::vector<double> prior;
  for (const CampaignTask& t : tasks) prior.push_back(prior_task_cost(t.model, true, 300));
  std::vector<size_t> first5 = longest_first(prior, all);
  first5.resize(5);
  std::sort(first5.begin(), first5.end());
  EXPECT_EQ(finished, first5);
  // Their durations were logged, and order the rest of a resumed run.
  EXPECT_EQ(read_task_durations(part.output + "/task_durations.csv").size(), 5u);
  // Damage two finished results: one deleted, one torn (a crash mid-write cannot do this, a disk can).
  ASSERT_EQ(finished.size(), 5u);
  fs::remove(part.result_path(tasks[finished[0]]));
  const std::string torn = slurp(part.result_path(tasks[finished[1]]));
  std::ofstream(part.result_path(tasks[finished[1]]), std::ios::binary) << torn.substr(0, torn.size() / 2);
  EXPECT_FALSE(read_task_result(part.result_path(tasks[finished[1]]), tasks[finished[1]].key));
  o.max_tasks = -1;
  const CampaignRunStats c = run_campaign(part, o);
  EXPECT_EQ(c.skipped, 3u);
  EXPECT_EQ(c.computed, 11u);
  EXPECT_EQ(result_files(part), ref);  // bit-identical, and independent of the thread count
  const CampaignRunStats d = run_campaign(part, o);
  EXPECT_EQ(d.computed, 0u);
  ASSERT_EQ(gather_campaign(part), 1u);
  EXPECT_EQ(slurp(part.output + "/tables/A__base.csv"), slurp(full.output + "/tables/A__base.csv"));

  // The table: decomposition columns of the three methods; the compression probe (90 deg) crushes.
  const ResultsTable t = campaign_table(full, 0, 0);
  auto col = [&](const std::string& n) {
    for (size_t k = 0; k < t.names.size(); ++k)
      if (t.names[k] == n) return t.cols[k];
    ADD_FAILURE() << "no column " << n;
    return std::vector<double>(2, 0.0);
  };
  for (const char* n : {"de_r_pu", "de_z_pu", "de_r_pc", "de_z_pc", "de_r_pc_lu", "de_z_pc_lu", "eq15_error", "eq15_error_probed"}) col(n);
  EXPECT_GT(col("events_ref")[0], 0.0);
  EXPECT_EQ(col("events_ep")[0], 0.0);
  EXPECT_GT(col("events_pure")[0], 0.0);
  EXPECT_LE(col("events_pure")[0], col("events_ref")[0]);  // fragments that broke again are not re-broken
  // Crushing leaves axial compression after unloading (eq 13). The parallel de_pc (eq 16) of one probe in
  // 300 grains is not asserted: with 3 events it is of either sign (measured de_z_pc = -6.5e-5).
  EXPECT_GT(col("de_z_pc_lu")[0], 0.0);
  EXPECT_GT(col("de_z_pure")[0], 0.0);
  EXPECT_EQ(col("events_pure_probed")[0], col("events_pure")[0]);  // the same grains, broken at sigma + ds
  EXPECT_GT(col("de_z_pure_probed")[0], 0.0);
  std::printf("alpha 90: de_pc (r, z) parallel (%.3e, %.3e), load-unload (%.3e, %.3e), pure (%.3e, %.3e); "
              "eq15 error %.3f (at sigma + ds %.3f); events %g\n",
              col("de_r_pc")[0], col("de_z_pc")[0], col("de_r_pc_lu")[0], col("de_z_pc_lu")[0], col("de_r_pure")[0],
              col("de_z_pure")[0], col("eq15_error")[0], col("eq15_error_probed")[0], col("events_ref")[0]);
  fs::remove_all(fs::path(full.source).parent_path());
  fs::remove_all(fs::path(part.source).parent_path());
}

// Issue 11: a probe that stops with a diagnosed fault (here a wall stress limit the compression probe passes, as
// the Table-4 probe C075/base/a02/ref passed the overlap limit) is a recorded result, not the end of the campaign:
// the other tasks run, the faulted ones are not repeated by a rerun unless asked, and the tables show them as NaN
// rows with faulted_<tag> = 1, listed in tables/faulted_tasks.csv, left out of the fits.
TEST(Campaign, FaultedTaskIsRecordedAndTheCampaignGoesOn) {
  Campaign c = load_campaign(make_campaign("fault", R"(["reference", "noncrushable", "elastic"])"));
  // The state at 1 MPa; probes of magnitude 0.5 sigma_1: a00 (90 deg, compression) takes sigma_z to 1.5 MPa,
  // a01 (270 deg) lowers it. The limit sits between.
  c.open_state = [](const std::string& ckpt, bool) {
    Simulation s;
    read_checkpoint(s, ckpt);
    s.init();
    s.guard.max_stress = 1.3e6;
    return s;
  };
  CampaignRunOptions o;
  o.threads = 2;
  o.progress = false;
  const CampaignRunStats a = run_campaign(c, o);
  EXPECT_EQ(a.computed, 6u);
  EXPECT_EQ(a.faulted, 3u);
  EXPECT_EQ(a.remaining, 0u);
  for (const CampaignTask& t : c.tasks()) {
    const auto r = read_task_result(c.result_path(t), t.key);
    ASSERT_TRUE(r) << t.key;
    EXPECT_EQ(r->faulted(), t.direction == 0) << t.key;
    if (t.direction != 0) continue;
    EXPECT_NE(r->diagnosis.find("stress"), std::string::npos) << r->diagnosis;
    EXPECT_GT(r->get("fault_step"), 0.0);
    EXPECT_TRUE(std::isnan(r->get("de_z")));  // the probe did not finish: no strain
    EXPECT_EQ(r->get("alpha_deg"), 90.0);     // what the task knew before the probe is kept
  }
  const auto first = result_files(c);
  // Not repeated (the same inputs fault the same way), unless asked; then the same bytes again.
  EXPECT_EQ(run_campaign(c, o).computed, 0u);
  o.retry_faulted = true;
  o.threads = 1;
  const CampaignRunStats b = run_campaign(c, o);
  EXPECT_EQ(b.computed, 3u);
  EXPECT_EQ(b.faulted, 3u);
  EXPECT_EQ(result_files(c), first);
  // A torn faulted file (diagnosis lost) is incomplete, as any torn result.
  const CampaignTask t0 = c.tasks()[0];
  std::string txt = slurp(c.result_path(t0));
  const size_t at = txt.find("diagnosis,");
  ASSERT_NE(at, std::string::npos);
  std::ofstream(c.result_path(t0), std::ios::binary) << txt.substr(0, at) + txt.substr(txt.find('\n', at) + 1);
  EXPECT_FALSE(read_task_result(c.result_path(t0), t0.key));
  std::ofstream(c.result_path(t0), std::ios::binary) << txt;

  ASSERT_EQ(gather_campaign(c), 1u);
  const ResultsTable tab = campaign_table(c, 0, 0);
  auto col = [&](const ResultsTable& t, const std::string& n) {
    for (size_t k = 0; k < t.names.size(); ++k)
      if (t.names[k] == n) return t.cols[k];
    ADD_FAILURE() << "no column " << n;
    return std::vector<double>(2, 0.0);
  };
  for (const char* tag : {"ref", "ep", "e"}) {
    EXPECT_EQ(col(tab, std::string("faulted_") + tag), (std::vector<double>{1, 0})) << tag;
    EXPECT_TRUE(std::isnan(col(tab, std::string("de_z_") + tag)[0])) << tag;
    EXPECT_TRUE(std::isfinite(col(tab, std::string("de_z_") + tag)[1])) << tag;
  }
  EXPECT_EQ(col(tab, "alpha_sigma_deg"), (std::vector<double>{90, 270}));
  const ResultsTable f = faulted_tasks(c);
  ASSERT_EQ(f.rows(), 3u);
  EXPECT_EQ(col(f, "direction"), (std::vector<double>{0, 0, 0}));
  EXPECT_EQ(col(f, "model"), (std::vector<double>{0, 1, 2}));
  EXPECT_TRUE(fs::exists(c.output + "/tables/faulted_tasks.csv"));
  for (const std::string& n : f.names) EXPECT_TRUE(find_column(n)) << n << " is not in the column dictionary";
  // The summary's fits and flows use the finite rows only: the elastic flow is the 270-deg probe's direction.
  const ResultsTable sum = campaign_summary(c);
  const auto comp = col(sum, "component"), used = col(sum, "flow_probes_used"), flow = col(sum, "flow_direction_deg");
  for (size_t i = 0; i < comp.size(); ++i) {
    EXPECT_TRUE(std::isfinite(flow[i]) || used[i] == 0) << "component " << comp[i];
    EXPECT_LE(used[i], 1.0) << "component " << comp[i];
  }
  for (size_t i = 0; i < comp.size(); ++i)
    if (comp[i] == 1) {
      EXPECT_EQ(used[i], 1.0);
      EXPECT_NEAR(flow[i], Rendulic::of({col(tab, "de_x_e")[1], col(tab, "de_y_e")[1], col(tab, "de_z_e")[1]}).angle_deg(), 1e-9);
    }
  // Retried after a fix (the limit lifted): the tasks compute, and the faulted table goes away at the next gather.
  c.open_state = nullptr;
  const CampaignRunStats d = run_campaign(c, o);
  EXPECT_EQ(d.computed, 3u);
  EXPECT_EQ(d.faulted, 0u);
  ASSERT_EQ(gather_campaign(c), 1u);
  EXPECT_FALSE(fs::exists(c.output + "/tables/faulted_tasks.csv"));
  EXPECT_TRUE(std::isfinite(col(campaign_table(c, 0, 0), "de_z_ref")[0]));
  fs::remove_all(fs::path(c.source).parent_path());
}

// A long campaign's finished states while the rest runs (crushprobe campaign --gather-only): the tables of the
// complete states and a summary over them; the full gather still refuses an incomplete campaign.
TEST(Campaign, GathersTheCompleteStatesOnly) {
  const std::string file = make_campaign("partial", R"(["elastic"])");
  {  // a second state, B, on the same checkpoint
    std::string toml = slurp(file);
    toml.replace(toml.find("[probe]"), 7, "[[state]]\nname = \"B\"\ncheckpoint = \"A.h5\"\n[probe]");
    std::ofstream(file) << toml;
  }
  const Campaign c = load_campaign(file);
  ASSERT_EQ(c.states.size(), 2u);
  CampaignRunOptions o;
  o.threads = 1;
  o.progress = false;
  o.max_tasks = 2;  // equal estimates: canonical order, so state A's two tasks
  EXPECT_EQ(run_campaign(c, o).computed, 2u);
  EXPECT_TRUE(study_complete(c, 0, 0));
  EXPECT_FALSE(study_complete(c, 1, 0));
  EXPECT_THROW(gather_campaign(c), InputError);
  EXPECT_EQ(gather_campaign(c, true), 1u);
  EXPECT_TRUE(fs::exists(c.output + "/tables/A__base.csv"));
  EXPECT_FALSE(fs::exists(c.output + "/tables/B__base.csv"));
  const ResultsTable sum = campaign_summary(c, true);
  ASSERT_GT(sum.rows(), 0u);
  for (double s : sum.cols[0]) EXPECT_EQ(s, 0.0);  // state indices of the full file: A only
  EXPECT_THROW(campaign_summary(c), InputError);
  o.max_tasks = -1;
  EXPECT_EQ(run_campaign(c, o).computed, 2u);
  EXPECT_EQ(gather_campaign(c, true), 2u);
  EXPECT_EQ(gather_campaign(c), 2u);
  fs::remove_all(fs::path(c.source).parent_path());
}

// Every campaign file shipped in probes/campaigns/ parses and expands (a typo there would fail only hours in).
TEST(Campaign, ShippedCampaignFilesParse) {
  size_t n = 0;
  for (const auto& e : fs::directory_iterator(std::string(CRUSHPROBE_SOURCE_DIR) + "/probes/campaigns")) {
    if (e.path().extension() != ".toml") continue;
    const Campaign c = load_campaign(e.path().string());
    EXPECT_GT(c.tasks().size(), 0u) << e.path();
    ++n;
  }
  EXPECT_GE(n, 2u);
}

// Issue 11: the order tasks are handed out. A priori the models' costs (load-unload = two probes, pure crushing =
// a reference probe and the crushing run, crushing costs more than none, elastic least) times the state's
// grains; measured durations of finished tasks (a resumed campaign) take over; equal estimates keep the
// canonical order, so every rank and run agree.
TEST(CampaignSchedule, LongestFirstFromModelsStatesAndMeasuredDurations) {
  using TM = TaskModel;
  // The measured order of the tiny campaign (split 14).
  const TM order[] = {TM::LoadUnloadReference, TM::PureCrushing, TM::Reference, TM::LoadUnloadNonCrushable, TM::NonCrushable, TM::Elastic};
  for (size_t i = 1; i < 6; ++i) EXPECT_GT(prior_task_cost(order[i - 1], true, 300), prior_task_cost(order[i], true, 300)) << i;
  EXPECT_GT(prior_task_cost(TM::Elastic, true, 4389), prior_task_cost(TM::LoadUnloadReference, true, 300));  // 15x the grains
  EXPECT_EQ(prior_task_cost(TM::Reference, false, 300), prior_task_cost(TM::NonCrushable, false, 300));  // nothing breaks
  // More fragments per split, more grains once one broke: crushing tasks only.
  EXPECT_GT(prior_task_cost(TM::Reference, true, 300, 57), prior_task_cost(TM::Reference, true, 300, 14));
  EXPECT_GT(prior_task_cost(TM::Reference, true, 300, 14), prior_task_cost(TM::Reference, true, 300, 0));
  EXPECT_EQ(prior_task_cost(TM::NonCrushable, true, 300, 57), prior_task_cost(TM::NonCrushable, true, 300, 0));

  // Two states (300 and 3000 grains) x 2 directions x 3 models, in the canonical order.
  const Campaign c = parse_campaign(R"([campaign]
name = "o"
[[state]]
name = "S"
checkpoint = "s.h5"
[[state]]
name = "L"
checkpoint = "l.h5"
[probe]
directions = 2
models = ["elastic", "reference", "noncrushable"]
[crushing]
sigma_lim0 = 1e9
)", "/x/o.toml");
  const std::vector<CampaignTask> t = c.tasks();
  ASSERT_EQ(t.size(), 12u);
  std::vector<double> prior;
  for (const CampaignTask& k : t) prior.push_back(prior_task_cost(k.model, true, k.state == 0 ? 300 : 3000));
  std::vector<size_t> todo;
  for (size_t k = 0; k < t.size(); ++k) todo.push_back(k);
  auto keys = [&](const std::vector<size_t>& o) {
    std::vector<std::string> v;
    for (size_t k : o) v.push_back(t[k].key);
    return v;
  };
  // Large state first; in each, reference > non-crushable > elastic; directions in canonical order.
  EXPECT_EQ(keys(longest_first(prior, todo)),
            (std::vector<std::string>{"L/base/a00/ref", "L/base/a01/ref", "L/base/a00/ep", "L/base/a01/ep", "L/base/a00/e", "L/base/a01/e",
                                      "S/base/a00/ref", "S/base/a01/ref", "S/base/a00/ep", "S/base/a01/ep", "S/base/a00/e", "S/base/a01/e"}));
  // A resumed run: the first direction was measured, and its elastic probes took longest (a state that
  // equilibrates slowly without friction, say). The unmeasured second direction follows the measurement of its
  // (state, model) group, in seconds; a measured task that must be redone (its file lost) keeps its own time.
  const std::map<std::string, double> measured = {{"S/base/a00/e", 9.0}, {"S/base/a00/ref", 2.0}, {"S/base/a00/ep", 1.0},
                                                  {"L/base/a00/e", 90.0}, {"L/base/a00/ref", 20.0}, {"L/base/a00/ep", 10.0}};
  const std::vector<double> est = estimate_task_costs(t, prior, measured);
  EXPECT_DOUBLE_EQ(est[0], 9.0);   // S/a00/e: measured
  EXPECT_DOUBLE_EQ(est[3], 9.0);   // S/a01/e: its group's ratio x its prior (the same prior as a00)
  EXPECT_DOUBLE_EQ(est[9], 90.0);  // L/a01/e
  std::vector<size_t> rest;  // the second direction is what is left
  for (size_t k = 0; k < t.size(); ++k)
    if (t[k].direction == 1) rest.push_back(k);
  EXPECT_EQ(keys(longest_first(est, rest)),
            (std::vector<std::string>{"L/base/a01/e", "L/base/a01/ref", "L/base/a01/ep", "S/base/a01/e", "S/base/a01/ref", "S/base/a01/ep"}));
  // A model never measured takes the all-task ratio; the log's torn last line and header are ignored.
  const fs::path dir = fs::temp_directory_path() / ("crushprobe_durations_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream((dir / "d.csv").string()) << "key,seconds,rank\nS/base/a00/e,9.5,0\nS/base/a00/e,9,1\nS/base/a00/ref,2,0\nS/base/a0";
  const auto d = read_task_durations((dir / "d.csv").string());
  EXPECT_EQ(d, (std::map<std::string, double>{{"S/base/a00/e", 9.0}, {"S/base/a00/ref", 2.0}}));
  const std::vector<double> e2 = estimate_task_costs(t, prior, d);
  // ep never measured: all-task ratio (9 + 2) / (prior e + prior ref) x prior ep.
  EXPECT_NEAR(e2[2], prior[2] * 11.0 / (prior[0] + prior[1]), 1e-12 * e2[2]);
  fs::remove_all(dir);
}

// The dispatcher: dynamic hands the one longest-first queue to whichever rank asks; static gives rank r the
// tasks k mod R in canonical order; a failure stops it; max_tasks caps the grants; the ETA appears once a task
// has finished and scales the estimates by the measured durations.
TEST(CampaignSchedule, DispatcherHandsOutDynamicallyOrStatically) {
  std::vector<CampaignTask> tasks(6);
  for (size_t k = 0; k < 6; ++k) tasks[k].key = "t" + std::to_string(k);
  const std::vector<double> est = {1, 6, 2, 5, 3, 4};
  const std::vector<size_t> order = longest_first(est, {0, 1, 2, 3, 4, 5});
  ASSERT_EQ(order, (std::vector<size_t>{1, 3, 5, 4, 2, 0}));
  auto ask = [](TaskDispatcher& d, int rank, long done = -1, double s = 0) {
    TaskReport r;
    r.rank = rank;
    r.task = done;
    r.seconds = s;
    return d.next(r);
  };
  {
    TaskDispatcher d(tasks, order, est, Schedule::Dynamic, 2, 2, 0, -1);
    EXPECT_LT(d.eta_seconds(), 0);
    std::vector<std::string> log;
    d.on_done = [&](const CampaignTask& t, double s, int rank) { log.push_back(fmt::format("{} {} {}", t.key, s, rank)); };
    // Rank 1 asks first and gets the longest; rank 0 the next; rank 1 again (it is quicker), ...
    EXPECT_EQ(ask(d, 1), 1);
    EXPECT_EQ(ask(d, 0), 3);
    EXPECT_EQ(ask(d, 1, 1, 12.0), 5);  // t1 took 12 s for an estimate of 6: everything takes 2x
    EXPECT_NEAR(d.eta_seconds(), 2 * (3 + 2 + 1 + 5 + 4) / 2.0, 0.1);  // queued + running (just started), 2 workers
    EXPECT_EQ(ask(d, 1, 5, 8.0), 4);
    EXPECT_EQ(ask(d, 0, 3, 10.0), 2);
    EXPECT_EQ(ask(d, 0, 2, 4.0), 0);
    EXPECT_EQ(ask(d, 1, 4, 6.0), -1);
    EXPECT_EQ(ask(d, 0, 0, 2.0), -1);
    EXPECT_EQ(d.finished(), 6u);
    EXPECT_EQ(d.remaining(), 0u);
    EXPECT_EQ(log.front(), "t1 12 1");
    EXPECT_NE(d.progress_line().find("tasks 6/6 (0 done before)"), std::string::npos) << d.progress_line();
    EXPECT_NE(d.progress_line().find("rank 0: 3, rank 1: 3"), std::string::npos) << d.progress_line();
  }
  {
    TaskDispatcher d(tasks, order, est, Schedule::Static, 2, 2, 0, -1);
    EXPECT_EQ(ask(d, 1), 1);
    EXPECT_EQ(ask(d, 1, 1, 1), 3);
    EXPECT_EQ(ask(d, 1, 3, 1), 5);
    EXPECT_EQ(ask(d, 1, 5, 1), -1);  // rank 1 is done; rank 0 has all of its own left
    EXPECT_EQ(ask(d, 0), 0);
    EXPECT_EQ(ask(d, 0, 0, 1), 2);
    EXPECT_EQ(ask(d, 0, 2, 1), 4);
    EXPECT_EQ(ask(d, 0, 4, 1), -1);
  }
  {
    TaskDispatcher d(tasks, order, est, Schedule::Dynamic, 2, 2, 3, 2);  // 3 done before, at most 2 grants
    EXPECT_EQ(ask(d, 0), 1);
    EXPECT_EQ(ask(d, 1), 3);
    EXPECT_EQ(ask(d, 0, 1, 1), -1);
    TaskReport r;
    r.rank = 1;
    r.task = 3;
    r.outcome = TaskReport::Failed;
    EXPECT_EQ(d.next(r), -1);
    EXPECT_TRUE(d.stopped());
    EXPECT_NE(d.progress_line().find("tasks 4/6 (3 done before), 0 running, 1 failed"), std::string::npos) << d.progress_line();
  }
  {  // a faulted task is done (its result is on disk) and counted apart: the dispatcher goes on
    TaskDispatcher d(tasks, order, est, Schedule::Dynamic, 1, 1, 0, -1);
    EXPECT_EQ(ask(d, 0), 1);
    TaskReport r;
    r.task = 1;
    r.faulted = true;
    EXPECT_EQ(d.next(r), 3);
    EXPECT_FALSE(d.stopped());
    EXPECT_NE(d.progress_line().find("tasks 1/6 (0 done before), 1 running, 0 failed, 1 faulted, elapsed"), std::string::npos)
        << d.progress_line();
  }
  {  // a running task past its scaled estimate: its remainder is unknown, and the ETA says it is a lower bound
    const std::vector<double> tiny = {1e-3, 6e-3, 2e-3, 5e-3, 3e-3, 4e-3};  // seconds
    TaskDispatcher d(tasks, order, tiny, Schedule::Dynamic, 1, 2, 0, -1);
    EXPECT_EQ(ask(d, 0), 1);
    EXPECT_EQ(ask(d, 0), 3);
    EXPECT_EQ(ask(d, 0, 1, 6e-3), 5);  // as estimated: scale 1
    EXPECT_EQ(d.overrunning(), 0u);
    std::this_thread::sleep_for(std::chrono::milliseconds(30));  // t3 (5 ms) and t5 (4 ms) are now past their estimates
    EXPECT_EQ(d.overrunning(), 2u);
    EXPECT_NEAR(d.eta_seconds(), (1e-3 + 2e-3 + 3e-3) / 2, 1e-9);  // the queued tasks only: a lower bound
    const std::string line = d.progress_line();
    EXPECT_NE(line.find("ETA >= 0 s (2 running past their estimate, by up to "), std::string::npos) << line;
    EXPECT_EQ(ask(d, 0, 3, 1.0), 4);  // t3 took 1 s for 5 ms: the scale follows (1.006 / 0.011)
    EXPECT_EQ(d.overrunning(), 0u) << d.progress_line();  // t5 now expects 4 ms x 91, t4 just started
  }
  {
    TaskDispatcher d(tasks, order, est, Schedule::Dynamic, 1, 1, 0, -1);
    request_interrupt(15);  // a signal: nothing more is handed out
    EXPECT_EQ(ask(d, 0), -1);
    clear_interrupt();
  }
}

// Issue 11: the campaign summary, one row per state x study x component, with the documented columns (each in
// the column dictionary, so docs/outputs.md lists it: tests/test_columns.cpp) and the fits of summary_rows().
// Synthetic task results with a known truncated cosine per component: the fit recovers it. The data are exact;
// the tolerance, 1e-6 relative, is the fit's: GSL stops on a relative step of 1e-10, which left 1e-7 on the
// truncated component (plastic crushing, zero in 10 of 16 directions) and 1e-12 on the others.
TEST(CampaignSummary, FitsAndFlowDirectionsPerStateAndStudy) {
  const fs::path dir = fs::temp_directory_path() / ("crushprobe_summary_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const Campaign c = parse_campaign(R"([campaign]
name = "s"
output = "out"
[[state]]
name = "A"
checkpoint = "a.h5"
[[state]]
name = "B"
checkpoint = "b.h5"
[probe]
directions = 16
models = ["reference", "noncrushable", "elastic"]
[crushing]
sigma_lim0 = 1e9
[study]
damping = [0.6, 0.7]
)", (dir / "s.toml").string());
  // A component: magnitude max(0, A cos(alpha - a0) + B), all along the Rendulic direction `flow`.
  struct Shape {
    double A, a0, B, flow;
  };
  auto vec = [](const Shape& s, double alpha, double scale) {
    const double m = scale * std::max(0.0, s.A * std::cos((alpha - s.a0) * kPi / 180) + s.B), f = s.flow * kPi / 180;
    return Rendulic{m * std::cos(f), m * std::sin(f)}.xyz();
  };
  const Shape el{1e-4, 90, 3e-4, 60}, pu{2e-4, 100, 0.5e-4, 80}, pc{3e-4, 120, -1e-4, 110};
  fs::create_directories(c.output + "/results");
  for (const CampaignTask& t : c.tasks()) {
    const double scale = 1 + t.state + 2.0 * t.study;  // every state and study its own amplitudes
    const auto e = vec(el, t.alpha_deg, scale), u = vec(pu, t.alpha_deg, scale), p = vec(pc, t.alpha_deg, scale);
    std::array<double, 3> de = e;
    if (t.model != TaskModel::Elastic)
      for (int a = 0; a < 3; ++a) de[a] += u[a];
    if (t.model == TaskModel::Reference)
      for (int a = 0; a < 3; ++a) de[a] += p[a];
    TaskResult r;
    r.key = t.key;
    r.values = {{"alpha_deg", t.alpha_deg}, {"de_x", de[0]}, {"de_y", de[1]}, {"de_z", de[2]}};
    write_task_result(c.result_path(t), r);
  }
  const ResultsTable s = campaign_summary(c);
  const std::vector<std::string> columns = {"state", "study", "component", "fit_A", "fit_A_err", "fit_alpha0_deg", "fit_alpha0_err_deg",
                                            "fit_B", "fit_B_err", "flow_direction_deg", "flow_scatter_deg", "flow_probes_used"};
  EXPECT_EQ(s.names, columns);
  for (const std::string& n : s.names) EXPECT_TRUE(find_column(n).has_value()) << n << " is not in the column dictionary";
  auto col = [&](const std::string& n) { return s.cols[std::find(s.names.begin(), s.names.end(), n) - s.names.begin()]; };
  // 2 states x 2 studies x (total, elastic, plastic uncrushable, plastic crushing, plastic).
  ASSERT_EQ(col("state").size(), 20u);
  EXPECT_EQ(s.attrs.at("state_1"), "B (b.h5)");
  EXPECT_EQ(s.attrs.at("study_1"), "damping0.7");
  EXPECT_EQ(s.attrs.at("component_4"), "plastic");
  for (size_t i = 0; i < 20; ++i) {
    const double st = col("state")[i], su = col("study")[i], scale = 1 + st + 2 * su;
    EXPECT_EQ(st, (double)(i / 10));
    EXPECT_EQ(su, (double)(i / 5 % 2));
    EXPECT_EQ(col("component")[i], (double)(i % 5));
    const int comp = (int)col("component")[i];
    const Shape* sh = comp == 1 ? &el : comp == 2 ? &pu : comp == 3 ? &pc : nullptr;
    if (!sh) continue;  // total and plastic are sums of differently directed shapes
    EXPECT_NEAR(col("fit_A")[i], scale * sh->A, 1e-6 * scale * sh->A) << i;
    EXPECT_NEAR(col("fit_alpha0_deg")[i], sh->a0, 1e-6) << i;
    EXPECT_NEAR(col("fit_B")[i], scale * sh->B, 1e-6 * scale * sh->A) << i;
    EXPECT_NEAR(col("flow_direction_deg")[i], sh->flow, 1e-9) << i;
    EXPECT_NEAR(col("flow_scatter_deg")[i], 0.0, 1e-5) << i;
  }
  // Written with units: the CSV header and the JSON sidecar.
  s.write(c.output + "/summary");
  EXPECT_EQ(slurp(c.output + "/summary.csv").substr(0, 30), "state,study,component,fit_A,fi");
  EXPECT_NE(slurp(c.output + "/summary.json").find("flow_direction_deg"), std::string::npos);
  fs::remove_all(dir);
}
