// The oedometric path (paper §4.2): lateral walls fixed, sigma_z loaded to each point, checkpoint at each
// point, Table-2 bookkeeping (N = N0 + 13 events for the 14-ball split).
#include <gtest/gtest.h>

#include <filesystem>

#include "probes/paths.hpp"
#include "solver/io/checkpoint.hpp"
#include "tests/test_util.hpp"

using namespace cp;

TEST(Oedometer, PathReachesPointsWithFixedLateralWallsAndCrushes) {
  Simulation sim = cp::testing::confined_specimen(300, 1e6, 41);
  JobConfig c = parse_config("[crushing]\nsigma_lim0 = 6e8\n[oedometer]\npoints = [4e6, 2e6]\nrate = 50.0\n", "t.toml");
  CrushModel crush(c.crush);
  sim.hook = &crush;
  const double Lx = sim.length(0), Ly = sim.length(1);
  const auto dir = std::filesystem::temp_directory_path() / "crushprobe_test_paths";
  std::filesystem::create_directories(dir);
  ResultsTable path;
  const auto pts = run_oedometer(sim, &crush, c, dir.string(), &path);
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(sim.length(0), Lx);  // oedometric: lateral walls never move
  EXPECT_EQ(sim.length(1), Ly);
  EXPECT_NEAR(pts[0].row.sz / 4e6, 1.0, 0.02);  // servo hold within the default stress tolerance (1 %) + margin
  EXPECT_NEAR(pts[1].row.sz / 2e6, 1.0, 0.02);
  EXPECT_GT(pts[0].row.events, 0u);
  EXPECT_EQ(pts[0].row.n, pts[0].row.n0 + 13 * pts[0].row.events);  // 1 -> 14 split
  EXPECT_GT(pts[0].row.sx / pts[0].row.sz, 0.2);                       // K0 of a granular packing
  EXPECT_LT(pts[0].row.sx / pts[0].row.sz, 1.0);
  EXPECT_GT(pts[1].row.sx / pts[1].row.sz, pts[0].row.sx / pts[0].row.sz);  // unloading raises K0 (Table 2: C > A)
  // The checkpoint at A carries the crushing counters.
  const auto saved = read_checkpoint_extra(pts[0].checkpoint, "crushing");
  CrushModel back(c.crush);
  back.restore(saved);
  EXPECT_EQ(back.total_events(), pts[0].row.events);
  EXPECT_FALSE(path.cols.empty());
  std::filesystem::remove_all(dir);
}
