// Checkpoint round trip: a run continued from a checkpoint must be bit-identical to the uninterrupted run,
// and bad files must fail cleanly (InputError, target untouched, no temporary left behind).
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "solver/io/checkpoint.hpp"
#include "solver/version.hpp"
#include "solver/specimen.hpp"

namespace fs = std::filesystem;
using namespace cp;

namespace {

// Per-process scratch folder, removed when the test program ends.
struct ScratchDir {
  fs::path dir = fs::temp_directory_path() / ("crushprobe_ckpt_" + std::to_string(::getpid()));
  ScratchDir() { fs::create_directories(dir); }
  ~ScratchDir() { fs::remove_all(dir); }
};

fs::path scratch(const std::string& name) {
  static const ScratchDir d;
  return d.dir / name;
}

// Tiny specimen compacted with friction, then left under servo control: contacts, pair and (with rough
// walls) wall shear histories are nonzero, and the walls are moving at the branch point.
Simulation branch_state(double wall_mu) {
  Simulation sim;
  SpecimenSpec spec;
  spec.preset = "tiny";
  spec.n_grains = preset_grains("tiny");
  generate_specimen(sim, spec);
  sim.wall_material.mu = wall_mu;
  sim.init();
  Stage st = isotropic_stage(1e5, -1, 6000);
  st.max_rate = 1000;  // fast servo: the test only needs a stressed, sheared packing, not an equilibrated one
  sim.run_stage(st);
  sim.control = st.axis;
  sim.max_rate_override = st.max_rate;
  for (int k = 0; k < 200; ++k) sim.step();
  return sim;
}

// Compared by id: the solver may put particles in another memory order (spatial sort), which by design does
// not change any result.
void expect_identical(const Simulation& a, const Simulation& b) {
  ASSERT_EQ(a.p.size(), b.p.size());
  EXPECT_EQ(a.step_count, b.step_count);
  EXPECT_EQ(a.time, b.time);
  auto by_id = [](const Simulation& s) {
    std::vector<size_t> o(s.p.size());
    std::iota(o.begin(), o.end(), size_t{0});
    std::sort(o.begin(), o.end(), [&](size_t i, size_t j) { return s.p.id[i] < s.p.id[j]; });
    return o;
  };
  const auto oa = by_id(a), ob = by_id(b);
  size_t did = 0, dx = 0, dv = 0, dw = 0;
  for (size_t q = 0; q < oa.size(); ++q) {
    const size_t i = oa[q], j = ob[q];
    did += a.p.id[i] != b.p.id[j];
    dx += a.p.x[i] != b.p.x[j];
    dv += a.p.v[i] != b.p.v[j];
    dw += a.p.w[i] != b.p.w[j];
  }
  EXPECT_EQ(did, 0u) << "different grains";
  EXPECT_EQ(dx, 0u) << "positions differ";
  EXPECT_EQ(dv, 0u) << "velocities differ";
  EXPECT_EQ(dw, 0u) << "spins differ";
  EXPECT_EQ(a.wall_pos, b.wall_pos);
  EXPECT_EQ(a.wall_force, b.wall_force);
}

size_t nonzero_wall_shear(const Simulation& s) {
  size_t n = 0;
  for (const auto& ws : s.wall_shear)
    for (const Vec3& v : ws) n += v.squaredNorm() != 0.0;
  return n;
}

void restart_matches_continuous_run(double wall_mu) {
  Simulation a = branch_state(wall_mu);
  ASSERT_GT(a.export_pair_histories().size(), 0u) << "test needs nonzero contact histories";
  if (wall_mu > 0) ASSERT_GT(nonzero_wall_shear(a), 0u) << "test needs nonzero wall histories";
  const fs::path ck = scratch("branch.h5");
  write_checkpoint(a, ck.string(), {{"command", "test_checkpoint"}}, {{"counters", {1.0, 2.5, 42.0}}});

  Simulation b;
  read_checkpoint(b, ck.string());
  b.init();
  EXPECT_EQ(b.export_pair_histories().size(), a.export_pair_histories().size());
  for (int k = 0; k < 2000; ++k) {
    a.step();
    b.step();
  }
  expect_identical(a, b);
  EXPECT_EQ(read_checkpoint_extra(ck.string(), "counters"), (std::vector<double>{1.0, 2.5, 42.0}));
  const auto prov = read_checkpoint_provenance(ck.string());
  EXPECT_EQ(prov.at("command"), "test_checkpoint");
  EXPECT_EQ(prov.at("crushprobe_version"), std::string(version_string()));
  EXPECT_EQ(prov.at("density_scale"), "1");
}

}  // namespace

TEST(Checkpoint, RestartIsBitIdentical) { restart_matches_continuous_run(0.0); }

// Rough walls: the wall shear histories (stored by particle id) must survive read + init + first build.
TEST(Checkpoint, RestartIsBitIdenticalWithWallFriction) { restart_matches_continuous_run(0.3); }

TEST(Checkpoint, BadFilesThrowInputErrorAndLeaveSimulationUntouched) {
  Simulation sim;
  SpecimenSpec spec;
  spec.n_grains = 20;
  generate_specimen(sim, spec);
  const auto x0 = sim.p.x;
  const fs::path missing = scratch("missing.h5"), corrupt = scratch("corrupt.h5");
  std::ofstream(corrupt) << "not an hdf5 file\n";
  for (const fs::path& p : {missing, corrupt}) {
    try {
      read_checkpoint(sim, p.string());
      ADD_FAILURE() << "no exception for " << p;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(p.string() + ": cannot read checkpoint: "), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(read_checkpoint_extra(missing.string(), "x"), InputError);
  EXPECT_EQ(sim.p.x, x0);
  // A valid HDF5 file that is not a checkpoint (a truncated checkpoint is not HDF5 any more).
  const fs::path good = scratch("good.h5");
  write_checkpoint(sim, good.string());
  fs::resize_file(good, fs::file_size(good) / 2);
  EXPECT_THROW(read_checkpoint(sim, good.string()), InputError);
  EXPECT_EQ(sim.p.x, x0);
}

TEST(Checkpoint, FailedWriteKeepsExistingFileAndLeavesNoTemporary) {
  Simulation sim;
  SpecimenSpec spec;
  spec.n_grains = 20;
  generate_specimen(sim, spec);
  const fs::path dir = scratch("nonexistent_dir");
  EXPECT_THROW(write_checkpoint(sim, (dir / "c.h5").string()), InputError);
  EXPECT_FALSE(fs::exists(dir));
  // An invalid extra name fails half-way through the write: the old checkpoint stays, no .tmp is left.
  const fs::path ck = scratch("keep.h5");
  write_checkpoint(sim, ck.string());
  const auto size0 = fs::file_size(ck);
  sim.p.x[0].x() += 1e-3;
  EXPECT_THROW(write_checkpoint(sim, ck.string(), {}, {{"a/b", {1.0}}}), InputError);
  EXPECT_EQ(fs::file_size(ck), size0);
  for (const auto& e : fs::directory_iterator(ck.parent_path()))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  Simulation back;
  read_checkpoint(back, ck.string());
  EXPECT_NE(back.p.x[0], sim.p.x[0]);
}

// LAMMPS mode: the law, the wall set, per-grain densities and velocity-controlled walls are part of the state;
// a restart continues bit for bit (the law's history is a displacement here, not a force).
TEST(Checkpoint, LammpsModeStateRestartsBitIdentical) {
  Simulation a = branch_state(0.3);
  a.prm.contact_law = "lammps_mindlin";
  a.wall_set.nearer_only = {true, false, true};
  a.wall_set.touch_at_zero = {true, true, false, false, true, true};
  for (size_t k = 0; k < a.p.size(); ++k) a.p.rho[k] = 2000 + (double)(a.p.id[k] % 7) * 100;
  a.control[0].mode = AxisControl::Mode::Velocity;
  a.control[0].speed = 1e-4;
  a.import_pair_histories({});
  for (auto& ws : a.wall_shear) std::fill(ws.begin(), ws.end(), Vec3::Zero());
  a.init();
  for (int k = 0; k < 300; ++k) a.step();
  const fs::path ck = scratch("lammps_mode.h5");
  write_checkpoint(a, ck.string());
  Simulation b;
  read_checkpoint(b, ck.string());
  b.init();
  EXPECT_EQ(b.prm.contact_law, "lammps_mindlin");
  EXPECT_EQ(b.wall_set, a.wall_set);
  EXPECT_EQ(b.control[0].mode, AxisControl::Mode::Velocity);
  EXPECT_EQ(b.control[0].speed, 1e-4);
  for (size_t k = 0; k < a.p.size(); ++k) EXPECT_EQ(b.mass(k), a.mass(k));
  for (int k = 0; k < 1000; ++k) {
    a.step();
    b.step();
  }
  expect_identical(a, b);
}
