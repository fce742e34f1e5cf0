// Campaigns (issue 5): a TOML file expands to stable task keys; strict parsing; a campaign stopped after K
// tasks, or with result files deleted or truncated, resumes without recomputing finished tasks and ends
// bit-identical to an uninterrupted run with another thread count; the tables carry the decomposition columns.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/campaign_file.hpp"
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
std::string make_campaign(const std::string& name, const std::string& models) {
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
directions = 2
first_deg = 90
magnitude = 0.5
ramp_steps = 1000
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
}

TEST(Campaign, ResumesBitIdenticallyWithoutRecomputing) {
  const std::string models = R"(["reference", "noncrushable", "elastic", "load_unload_reference", "load_unload_noncrushable", "pure_crushing"])";
  const Campaign full = load_campaign(make_campaign("full", models));
  CampaignRunOptions o;
  o.threads = 2;
  o.progress = false;
  const CampaignRunStats a = run_campaign(full, o);
  EXPECT_EQ(a.computed, 12u);
  ASSERT_EQ(gather_campaign(full), 1u);
  const auto ref = result_files(full);

  // The same campaign on one thread, stopped after 5 tasks, then resumed.
  const Campaign part = load_campaign(make_campaign("part", models));
  o.threads = 1;
  o.max_tasks = 5;
  const CampaignRunStats b = run_campaign(part, o);
  EXPECT_EQ(b.computed, 5u);
  EXPECT_EQ(b.remaining, 7u);
  EXPECT_THROW(gather_campaign(part), InputError);
  // Damage two finished results: one deleted, one torn (a crash mid-write cannot do this, a disk can).
  const auto tasks = part.tasks();
  fs::remove(part.result_path(tasks[0]));
  const std::string torn = slurp(part.result_path(tasks[1]));
  std::ofstream(part.result_path(tasks[1]), std::ios::binary) << torn.substr(0, torn.size() / 2);
  EXPECT_FALSE(read_task_result(part.result_path(tasks[1]), tasks[1].key));
  o.max_tasks = -1;
  const CampaignRunStats c = run_campaign(part, o);
  EXPECT_EQ(c.skipped, 3u);
  EXPECT_EQ(c.computed, 9u);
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
  for (const char* n : {"de_r_pu", "de_z_pu", "de_r_pc", "de_z_pc", "de_r_pc_lu", "de_z_pc_lu", "eq15_error"}) col(n);
  EXPECT_GT(col("events_ref")[0], 0.0);
  EXPECT_EQ(col("events_ep")[0], 0.0);
  EXPECT_GT(col("events_pure")[0], 0.0);
  EXPECT_LE(col("events_pure")[0], col("events_ref")[0]);  // fragments that broke again are not re-broken
  // Crushing leaves axial compression after unloading (eq 13). The parallel de_pc (eq 16) of one probe in
  // 300 grains is not asserted: with 3 events it is of either sign (measured de_z_pc = -6.5e-5).
  EXPECT_GT(col("de_z_pc_lu")[0], 0.0);
  EXPECT_GT(col("de_z_pure")[0], 0.0);
  std::printf("alpha 90: de_pc (r, z) parallel (%.3e, %.3e), load-unload (%.3e, %.3e), pure (%.3e, %.3e); "
              "eq15 error %.3f; events %g\n",
              col("de_r_pc")[0], col("de_z_pc")[0], col("de_r_pc_lu")[0], col("de_z_pc_lu")[0], col("de_r_pure")[0],
              col("de_z_pure")[0], col("eq15_error")[0], col("events_ref")[0]);
  fs::remove_all(fs::path(full.source).parent_path());
  fs::remove_all(fs::path(part.source).parent_path());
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
