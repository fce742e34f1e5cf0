// Issue 10, exact stops, on the README's default specimen and model (small, 4389 grains, calibrated crushing):
// point A reached exactly and held until quiescent is normally consolidated, so a further 1 % oedometric
// increment breaks grains and a 1 % unloading does not; the same point reached by overshooting (+3 %) and
// unloading is overconsolidated and crushes under neither (the paper's point-C situation). A few minutes.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "probes/paths.hpp"
#include "app/job_file.hpp"

using namespace cp;

namespace {
const JobConfig& config() {
  static const JobConfig c = parse_job_file(default_config_text(), "<embedded default>");
  return c;
}
const Simulation& confined() {
  static const Simulation s = [] {
    const JobConfig& c = config();
    SolverParams prm = c.solver;
    prm.threads = 2;
    Simulation sim = generated_specimen(c.specimen, c.material, c.walls, prm);
    confine(sim, c.confinement, c.stage_check_interval());
    apply_fragment_mass_scaling(sim, c.crushing);  // as the app does
    return sim;
  }();
  return s;
}
struct Branch {
  Simulation sim;
  CrushModel crush;
};
// Runs the oedometric points from `start` (its crushing state in `crush`); returns the events of the last leg.
uint64_t run_points(Simulation& sim, CrushModel& crush, const std::vector<double>& points, const char* tag) {
  OedometerSpec o = config().oedo;
  o.points = points;
  o.names = OedometerSpec::point_names(points.size());
  const auto dir = std::filesystem::temp_directory_path() / (std::string("crushprobe_exact_stop_") + tag);
  std::filesystem::create_directories(dir);
  sim.hook = &crush;
  const uint64_t before = crush.total_events();
  const auto pts = run_oedometer(sim, &crush, o, config().crushing.grading, dir.string(), {}, nullptr);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(pts.size(), points.size());
  for (const auto& p : pts) EXPECT_LE(p.overshoot, 5e-4) << tag << " point " << p.name;
  return crush.total_events() - before;
}
}  // namespace

TEST(ExactStop, NormallyConsolidatedPointACrushesOnLoadingOnly) {
  Simulation a = confined();
  CrushModel ca(config().crushing.params);
  ASSERT_GT(run_points(a, ca, {31.5e6}, "A"), 0u);  // the calibrated model crushes on the way to A
  {
    Simulation s = a;
    CrushModel c = ca;
    EXPECT_GT(run_points(s, c, {31.5e6 * 1.01}, "A_plus"), 0u) << "a 1 % oedometric increment from an exact A";
  }
  {
    Simulation s = a;
    CrushModel c = ca;
    EXPECT_EQ(run_points(s, c, {31.5e6 * 0.99}, "A_minus"), 0u) << "a 1 % unloading from an exact A";
  }
}

TEST(ExactStop, OvershotAndUnloadedPointACrushesUnderNeither) {
  Simulation a = confined();
  CrushModel ca(config().crushing.params);
  run_points(a, ca, {31.5e6 * 1.03, 31.5e6}, "overshot");
  {
    Simulation s = a;
    CrushModel c = ca;
    EXPECT_EQ(run_points(s, c, {31.5e6 * 1.01}, "over_plus"), 0u) << "1 % loading of an overconsolidated A";
  }
  {
    Simulation s = a;
    CrushModel c = ca;
    EXPECT_EQ(run_points(s, c, {31.5e6 * 0.99}, "over_minus"), 0u) << "1 % unloading of an overconsolidated A";
  }
}
