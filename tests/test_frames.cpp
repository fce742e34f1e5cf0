// Frames over time (solver/io/frames.hpp): a run with a FrameWriter is bit-identical to one without; the VTU
// series reads back with meshio (tests/read_frames.py) and the LAMMPS dump with Debian's lmp `rerun`.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "solver/io/frames.hpp"
#include "probes/probe.hpp"
#include "solver/io/lammps_io.hpp"
#include "tests/test_util.hpp"

namespace fs = std::filesystem;
using namespace cp;

namespace {

struct ScratchDir {
  fs::path dir = fs::temp_directory_path() / ("crushprobe_frames_" + std::to_string(::getpid()));
  ScratchDir() { fs::create_directories(dir); }
  ~ScratchDir() { fs::remove_all(dir); }
};
fs::path scratch(const std::string& name) {
  static const ScratchDir d;
  fs::create_directories(d.dir / name);
  return d.dir / name;
}

// 300 steps of a crushing hold: sigma_lim0 = 2e8 breaks grains of the 1 MPa specimen at once (test_crushing.cpp).
struct HoldRun {
  Simulation sim;
  std::unique_ptr<CrushModel> cm;
};
HoldRun crushing_run(FrameWriter* fw) {
  HoldRun r{cp::testing::confined_specimen(150, 1e6, 5, 0.35, 300), nullptr};
  CrushParams prm = cp::testing::test_crush_params(2e8);
  prm.check_interval = 4;
  prm.max_breaks_per_step = 1;
  r.cm = std::make_unique<CrushModel>(prm);
  r.sim.hook = r.cm.get();
  if (fw) fw->attach(r.sim);
  Stage hold = isotropic_stage(1e6, -1, 300);
  hold.min_steps = 300;
  r.sim.run_stage(hold);
  return r;
}

}  // namespace

TEST(Frames, RunIsBitIdenticalWithOrWithoutFrames) {
  const fs::path dir = scratch("bitwise");
  FrameWriter fw(dir.string(), "hold", FrameSpec{40, 25, true, true});
  const HoldRun a = crushing_run(&fw), b = crushing_run(nullptr);
  ASSERT_GT(a.cm->total_events(), 2u);  // the deferred-contact-frame path is exercised
  ASSERT_EQ(a.sim.p.size(), b.sim.p.size());
  EXPECT_EQ(a.cm->total_events(), b.cm->total_events());
  for (size_t k = 0; k < a.sim.p.size(); ++k) {
    ASSERT_EQ(a.sim.p.x[k], b.sim.p.x[k]) << k;
    ASSERT_EQ(a.sim.p.w[k], b.sim.p.w[k]) << k;
  }
  EXPECT_GE(fw.particle_frames(), 7u);  // steps 40, 80, ... within the 300-step hold
  EXPECT_GE(fw.contact_frames(), 10u);
  fw.write_events(a.cm->events());
  const std::string cmd = fmt::format("/usr/bin/python3 '{}/tests/read_frames.py' '{}' hold {} {} {}", CRUSHPROBE_SOURCE_DIR, dir.string(),
                                      fw.particle_frames(), fw.contact_frames(), a.cm->events().size());
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}

// LAMMPS reads the particle dump back (rerun): every frame's step and centre of mass as crushprobe wrote them.
TEST(Frames, LammpsRerunReadsTheDump) {
  if (std::system("command -v lmp > /dev/null 2>&1") != 0) GTEST_SKIP() << "lmp (Debian lammps) not installed";
  const fs::path dir = scratch("rerun");
  Simulation sim = cp::testing::confined_specimen(150, 1e6, 5, 0.35, 300);
  write_lammps_data(sim, (dir / "start.data").string());
  FrameWriter fw(dir.string(), "hold", FrameSpec{50, 0, false, true});
  fw.attach(sim);
  Stage hold = isotropic_stage(1e6, -1, 200);
  hold.min_steps = 200;
  sim.run_stage(hold);
  const auto frames = read_lammps_dump((dir / "hold.dump").string());
  ASSERT_EQ(frames.size(), fw.particle_frames());
  ASSERT_GE(frames.size(), 4u);
  std::ofstream in(dir / "in.rerun");
  in << "units si\natom_style sphere\natom_modify map array\nboundary f f f\ncomm_modify vel yes\n"
        "read_data start.data\npair_style zero 1e-3\npair_coeff * *\nneighbor 1e-4 bin\n"
        "variable sx equal xcm(all,x)\nthermo_style custom step atoms v_sx\nthermo_modify format float %.17g\nthermo 1\n"
        "rerun hold.dump dump x y z vx vy vz\n";
  in.close();
  const std::string cmd = fmt::format("cd '{}' && lmp -in in.rerun -log lmp.log -screen none", dir.string());
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream log(dir / "lmp.log");
  std::string line, text;
  std::vector<std::pair<uint64_t, double>> rows;
  const std::regex row(R"(^\s*(\d+)\s+(\d+)\s+(\S+)\s*$)");
  std::smatch m;
  while (std::getline(log, line)) {
    text += line + "\n";
    if (std::regex_match(line, m, row) && std::stoull(m[2]) == sim.p.size()) rows.push_back({std::stoull(m[1]), std::stod(m[3])});
  }
  ASSERT_EQ(rows.size(), frames.size()) << text;
  for (size_t f = 0; f < frames.size(); ++f) {
    EXPECT_EQ(rows[f].first, frames[f].timestep);
    // xcm from the dump's x column with the data file's masses (per-atom density x volume).
    const auto& cols = frames[f].columns;
    const size_t cx = std::find(cols.begin(), cols.end(), "x") - cols.begin(), cr = std::find(cols.begin(), cols.end(), "radius") - cols.begin();
    ASSERT_LT(cx, cols.size());
    double mx = 0, mt = 0;
    for (const auto& r : frames[f].rows) {
      const double v = r[cr] * r[cr] * r[cr];  // one density: the mass ratio is the volume ratio
      mx += v * r[cx], mt += v;
    }
    // round-off: LAMMPS sums m x in its own order over 150 grains (a few 1e-16 of the coordinates)
    EXPECT_NEAR(rows[f].second, mx / mt, 1e-13 * std::abs(mx / mt) + 1e-18) << "frame " << f;
  }
}

// A probe with [output] frames writes its own series (start, every N steps, end) and, with a heartbeat, says
// where it is while it runs; its result is the same as without either.
TEST(Frames, ProbeWritesItsOwnSeriesAndHeartbeat) {
  const fs::path dir = scratch("probe");
  const Simulation start = cp::testing::confined_specimen(150, 1e6, 5, 0.35, 300);
  ProbeSpec spec;
  spec.alpha_deg = 90;
  spec.ramp_steps = 400;
  spec.check_interval = 200;
  spec.max_hold_steps = 2000;
  const ProbeResult plain = run_probe(start, spec, ModelMode::Reference, nullptr);
  spec.frames = FrameSpec{200, 200, true, true};
  spec.frames_dir = dir.string();
  spec.heartbeat_s = 1e-9;
  ::testing::internal::CaptureStderr();
  const ProbeResult framed = run_probe(start, spec, ModelMode::Reference, nullptr);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(plain.dstrain, framed.dstrain);
  EXPECT_EQ(plain.steps, framed.steps);
  EXPECT_NE(err.find("[probe 90.00 deg reference] step"), std::string::npos) << err;
  const auto frames = read_lammps_dump((dir / "probe_090.00_reference.dump").string());
  EXPECT_EQ(frames.size(), 2 + plain.steps / 200 - (plain.steps % 200 == 0 ? 1 : 0));  // start, every 200, end
  EXPECT_TRUE(fs::exists(dir / "probe_090.00_reference_particles.pvd"));
  EXPECT_TRUE(fs::exists(dir / "probe_090.00_reference_contacts.pvd"));
}
