// Checkpoint round trip: a run continued from a checkpoint must be bit-identical to the uninterrupted run,
// and bad files must fail cleanly (InputError, target untouched, no temporary left behind).
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <numeric>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

#include "solver/io/checkpoint.hpp"
#include "solver/io/io_util.hpp"
#include "solver/version.hpp"
#include "solver/specimen.hpp"
#include "tests/test_util.hpp"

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

// A stage continued from a checkpoint written at one of its checks, with the stage's progress record (StageProgress,
// issue 15: run --resume from a periodic checkpoint), ends as the uninterrupted stage does: the same state bit for
// bit and the same result (steps, stress extremes, reason). The stage ramps its servo targets, so the ramp's start
// and position must come back exactly.
TEST(Checkpoint, StageContinuedFromACheckIsBitIdentical) {
  const Simulation base = branch_state(0.3);
  Stage st = isotropic_stage(2e5, -1, 2400);
  st.ramp_steps = 1500;
  st.check_interval = 100;
  st.max_rate = 1000;
  Simulation a = base;
  const StageResult ra = a.run_stage(st);

  struct Stop {};
  const fs::path ck = scratch("stage.h5");
  Simulation b = base;
  StageProgress pr, saved;
  pr.after_check = [&](const StageProgress& p) {
    if (p.steps < 700) return;
    write_checkpoint(b, ck.string());
    saved = p;
    throw Stop{};  // the run is killed here
  };
  EXPECT_THROW(b.run_stage(st, {}, &pr), Stop);
  ASSERT_EQ(saved.steps, 700u);

  Simulation c;
  read_checkpoint(c, ck.string());
  c.init();
  saved.after_check = nullptr;
  const StageResult rc = c.run_stage(st, {}, &saved);
  expect_identical(a, c);
  EXPECT_EQ(rc.steps, ra.steps);
  EXPECT_EQ(rc.converged, ra.converged);
  EXPECT_EQ(rc.reason, ra.reason);
  EXPECT_EQ(rc.peak_stress, ra.peak_stress);
  EXPECT_EQ(rc.low_stress, ra.low_stress);
  EXPECT_EQ(saved.steps, 0u) << "a finished stage's record continues nothing";
}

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
  EXPECT_EQ(cp::testing::in_id_order(b, [&](size_t k) { return b.mass(k); }),
            cp::testing::in_id_order(a, [&](size_t k) { return a.mass(k); }));
  for (int k = 0; k < 1000; ++k) {
    a.step();
    b.step();
  }
  expect_identical(a, b);
}

namespace {

// The message of read_checkpoint's refusal of `path` ("" when it reads).
std::string refusal(const fs::path& path) {
  Simulation s;
  try {
    read_checkpoint(s, path.string());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// The memory index of the grain with this id. Checkpoints store grains in id order (row = rank of the id; here ids
// are 0..n-1, so row = id), while memory follows the spatial sort.
size_t ix(const Simulation& s, uint64_t id) {
  return (size_t)(std::find(s.p.id.begin(), s.p.id.end(), id) - s.p.id.begin());
}

// A tiny loose specimen, initialised (dt set), with one pair and one wall history.
Simulation small_state() {
  Simulation sim;
  SpecimenSpec spec;
  spec.n_grains = 20;
  generate_specimen(sim, spec);
  sim.init();
  sim.import_pair_histories({{sim.p.id[0], sim.p.id[1], Vec3(1e-9, 0, 0)}});
  sim.wall_shear[3][2] = Vec3(0, 2e-9, 0);
  return sim;
}

// Overwrites one value of a dataset (the HDF5 C API: a fault a Simulation could not hold).
template <class T> void poke(const fs::path& file, const char* dataset, hid_t type, size_t index, T value) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t ds = H5Dopen2(f, dataset, H5P_DEFAULT), space = H5Dget_space(ds);
  std::vector<T> v((size_t)H5Sget_simple_extent_npoints(space));
  H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  v.at(index) = value;
  H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(space);
  H5Dclose(ds);
  H5Fclose(f);
}

// Rewrites a string attribute or dataset as h5py writes a str by default: variable-length, UTF-8.
void rewrite_as_h5py(hid_t loc, const char* name, bool dataset) {
  const hid_t vt = H5Tcopy(H5T_C_S1);
  H5Tset_size(vt, H5T_VARIABLE);
  H5Tset_cset(vt, H5T_CSET_UTF8);
  if (!dataset) {
    const std::string v = io::get_attr_string(loc, name);
    H5Adelete(loc, name);
    const hid_t sp = H5Screate(H5S_SCALAR), a = H5Acreate2(loc, name, vt, sp, H5P_DEFAULT, H5P_DEFAULT);
    const char* p = v.c_str();
    H5Awrite(a, vt, &p);
    H5Aclose(a);
    H5Sclose(sp);
  } else {
    const std::vector<std::string> v = io::read_strings(loc, name);
    H5Ldelete(loc, name, H5P_DEFAULT);
    const hsize_t n = v.size();
    const hid_t sp = H5Screate_simple(1, &n, nullptr), ds = H5Dcreate2(loc, name, vt, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    std::vector<const char*> p;
    for (const auto& s : v) p.push_back(s.c_str());
    H5Dwrite(ds, vt, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data());
    H5Dclose(ds);
    H5Sclose(sp);
  }
  H5Tclose(vt);
}

}  // namespace

// Issue 15: a checkpoint is validated on read; a state that would run into NaN or index outside its arrays is
// refused naming the file and the dataset or attribute, and the caller's Simulation is left as it was.
TEST(Checkpoint, ValidatedOnReadNamingTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const fs::path good = scratch("valid.h5");
  write_checkpoint(small_state(), good.string());
  EXPECT_EQ(refusal(good), "");
  struct Fault {
    std::string field;
    std::function<void(Simulation&)> apply;
  };
  const std::vector<Fault> faults = {
      {"particles/x: not finite at row 3", [&](Simulation& s) { s.p.x[ix(s, 3)].y() = nan; }},
      {"particles/v: not finite at row 1", [&](Simulation& s) { s.p.v[ix(s, 1)].x() = -inf; }},
      {"particles/w: not finite at row 2", [&](Simulation& s) { s.p.w[ix(s, 2)].z() = nan; }},
      {"particles/f: not finite at row 0", [&](Simulation& s) { s.p.f[ix(s, 0)].z() = inf; }},
      {"particles/t: not finite at row 4", [&](Simulation& s) { s.p.t[ix(s, 4)].x() = nan; }},
      {"particles/r: must be finite and > 0 at row 5", [](Simulation& s) { s.p.r[ix(s, 5)] = 0; }},
      {"particles/r: must be finite and > 0 at row 6", [&](Simulation& s) { s.p.r[ix(s, 6)] = nan; }},
      {"particles/id: id 3 appears twice (rows 3 and 4)", [](Simulation& s) { s.p.id[ix(s, 9)] = 3; }},
      {"particles/mat: index -1 at row 7", [](Simulation& s) { s.p.mat[ix(s, 7)] = -1; }},
      {"particles/strength: must be finite and >= 0 at row 8", [&](Simulation& s) { s.p.strength[ix(s, 8)] = nan; }},
      {"particles/rho: must be finite and >= 0 at row 2", [](Simulation& s) { s.p.rho[ix(s, 2)] = -1; }},
      {"particles/gen: must be >= 0 at row 1", [](Simulation& s) { s.p.gen[ix(s, 1)] = -2; }},
      {"materials/nu: must be in (-1, 0.5) (material 0)", [](Simulation& s) { s.materials[0].nu = 0.7; }},
      {"materials/density: must be finite and > 0", [&](Simulation& s) { s.materials[0].density = inf; }},
      {"wall_material/G: must be finite and >= 0", [](Simulation& s) { s.wall_material.G = -1; }},
      {"solver/damping: must be in [0, 1)", [](Simulation& s) { s.prm.damping = 1.0; }},
      {"solver/dt_safety: must be in (0, ", [](Simulation& s) { s.prm.dt_safety = 0.9; }},
      {"solver/density_scale: must be finite and > 0", [](Simulation& s) { s.prm.density_scale = 0; }},
      {"state/wall_pos: the walls of axis x are crossed", [](Simulation& s) { std::swap(s.wall_pos[0], s.wall_pos[1]); }},
      {"state/wall_pos: must be finite (wall 5)", [&](Simulation& s) { s.wall_pos[5] = inf; }},
      {"state/wall_vel: must be finite (wall 2)", [&](Simulation& s) { s.wall_vel[2] = nan; }},
      {"state/control_target: must be finite (axis z)", [&](Simulation& s) { s.control[2].target = nan; }},
      {"state/time: must be finite and >= 0", [&](Simulation& s) { s.time = nan; }},
      {"state/dt: ", [](Simulation& s) { s.dt *= 200; }},  // issue 15: a checkpoint with dt x 200 gave NaN rows
      {"contacts/pair_id_hi: row 0 names grain id 77777", [](Simulation& s) { s.import_pair_histories({{s.p.id[ix(s, 0)], 77777, Vec3(1e-9, 0, 0)}}); }},
      {"contacts/pair_id_lo: row 0 is not below pair_id_hi", [](Simulation& s) { s.import_pair_histories({{s.p.id[ix(s, 4)], s.p.id[ix(s, 1)], Vec3(1e-9, 0, 0)}}); }},
      {"contacts/pair_id_lo: the pair (0, 1) appears twice",
       [](Simulation& s) { s.import_pair_histories({{0, 1, Vec3(1e-9, 0, 0)}, {0, 1, Vec3(2e-9, 0, 0)}}); }},
      {"contacts/pair_shear: not finite at row 0", [&](Simulation& s) { s.import_pair_histories({{0, 1, Vec3(0, nan, 0)}}); }},
      {"contacts/wall_shear: not finite", [&](Simulation& s) { s.wall_shear[0][4] = Vec3(nan, 0, 0); }},
  };
  for (const Fault& f : faults) {
    Simulation s = small_state();
    f.apply(s);
    const fs::path bad = scratch("fault.h5");
    write_checkpoint(s, bad.string());
    const std::string e = refusal(bad);
    EXPECT_NE(e.find(bad.string() + ": cannot read checkpoint: " + f.field), std::string::npos) << f.field << "\ngot: " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
  // Faults a Simulation cannot hold, edited in the file: a wall history of an unknown grain, a wall index.
  for (const auto& [field, edit] : std::vector<std::pair<std::string, std::function<void(const fs::path&)>>>{
           {"contacts/wall_id: row 0 names grain id 55555", [](const fs::path& p) { poke<uint64_t>(p, "contacts/wall_id", H5T_NATIVE_UINT64, 0, 55555); }},
           {"contacts/wall_index: row 0 names wall 6", [](const fs::path& p) { poke<int32_t>(p, "contacts/wall_index", H5T_NATIVE_INT32, 0, 6); }},
           {"particles/mat: index 3 at row 0", [](const fs::path& p) { poke<int32_t>(p, "particles/mat", H5T_NATIVE_INT32, 0, 3); }}}) {
    const fs::path bad = scratch("edited.h5");
    fs::copy_file(good, bad, fs::copy_options::overwrite_existing);
    edit(bad);
    EXPECT_NE(refusal(bad).find(bad.string() + ": cannot read checkpoint: " + field), std::string::npos) << field << "\ngot: " << refusal(bad);
  }
  // The caller's Simulation is untouched by a refusal.
  Simulation keep = small_state();
  const auto x0 = keep.p.x;
  EXPECT_THROW(read_checkpoint(keep, scratch("edited.h5").string()), InputError);
  EXPECT_EQ(keep.p.x, x0);
}

// io_util.hpp reads variable-length UTF-8 strings (h5py's default for a str): a checkpoint whose string attributes
// and datasets were rewritten so reads back the same state and provenance.
TEST(Checkpoint, H5pyStringsAreRead) {
  const Simulation a = small_state();
  const fs::path ck = scratch("h5py_strings.h5");
  write_checkpoint(a, ck.string(), {{"command", "test"}, {"config", "[job]\nkind = \"prepare\"\n"}});
  {
    const hid_t f = H5Fopen(ck.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    for (const char* n : {"format", "crushprobe_version", "command"}) rewrite_as_h5py(f, n, false);
    const hid_t prov = H5Gopen2(f, "provenance", H5P_DEFAULT), solver = H5Gopen2(f, "solver", H5P_DEFAULT),
                mats = H5Gopen2(f, "materials", H5P_DEFAULT), state = H5Gopen2(f, "state", H5P_DEFAULT);
    rewrite_as_h5py(prov, "config", false);
    rewrite_as_h5py(solver, "mode", false);
    rewrite_as_h5py(solver, "contact_law", false);
    rewrite_as_h5py(mats, "name", true);
    rewrite_as_h5py(state, "control_mode", true);
    for (hid_t g : {prov, solver, mats, state}) H5Gclose(g);
    H5Fclose(f);
  }
  Simulation b;
  ASSERT_NO_THROW(read_checkpoint(b, ck.string())) << refusal(ck);
  EXPECT_EQ(cp::testing::in_id_order(b, [&](size_t k) { return b.p.x[k]; }),
            cp::testing::in_id_order(a, [&](size_t k) { return a.p.x[k]; }));
  EXPECT_EQ(b.materials[0].name, a.materials[0].name);
  EXPECT_EQ(b.prm.contact_law, a.prm.contact_law);
  EXPECT_EQ(b.control[2].mode, a.control[2].mode);
  const auto prov = read_checkpoint_provenance(ck.string());
  EXPECT_EQ(prov.at("config"), "[job]\nkind = \"prepare\"\n");
  EXPECT_EQ(prov.at("command"), "test");
}

// Every dataset of a checkpoint has units and a description, and the crushing counters are labelled entry by
// entry (issue 16), checked by tests/check_outputs.py through h5py; the labels change no value that is read back.
TEST(Checkpoint, DatasetsAreDescribedAndCrushingCountersLabelled) {
  const fs::path dir = scratch("described");
  fs::create_directories(dir);
  Simulation a = small_state();
  a.wall_set.active[1] = false;  // a non-default wall set: its arrays are written (and described) too
  a.control[0].speed = 1e-3;
  // version 2: assigned, 37 events (30 of generation 0, 7 of 1), 1.5e-9 kg lost, then the strength law
  const std::vector<double> saved{2, 1, 37, 1.5e-9, 2, 30, 7, 7.6e8, 2e-3, 10, 0.275, 2};
  const fs::path ck = dir / "labelled.h5";
  write_checkpoint(a, ck.string(), {{"command", "test"}}, {CrushModel::saved_array(saved), {"counters", {1.0, 2.0}}});
  EXPECT_EQ(read_checkpoint_extra(ck.string(), "crushing"), saved);
  const std::string py = fmt::format(
      "import h5py; f = h5py.File('{}', 'r'); c = f['extra/crushing']; "
      "labels = [s.decode() for s in c.attrs['labels']]; units = [s.decode() for s in c.attrs['units']]; "
      "assert labels == ['layout_version', 'strengths_assigned', 'total_events', 'mass_lost', 'generations', "
      "'events_of_generation_0', 'events_of_generation_1', 'sigma_lim0', 'd0', 'm', 'var', 'truncation'], labels; "
      "assert units[3] == 'kg' and units[7] == 'Pa' and units[8] == 'm' and len(units) == 12, units; "
      "assert dict(zip(labels, c[:]))['total_events'] == 37; "
      "assert f['extra/counters'].attrs['units'] == b'-'; "
      "assert f['particles/x'].attrs['units'] == b'm' and f['state/wall_active'].attrs['units'] == b'1'; print('labels ok')",
      ck.string());
  std::ofstream(dir / "labels.py") << py << "\n";
  EXPECT_EQ(std::system(("/usr/bin/python3 '" + (dir / "labels.py").string() + "'").c_str()), 0) << py;
  const std::string check = fmt::format("/usr/bin/python3 '{0}/tests/check_outputs.py' '{0}/docs/outputs.md' '{1}'", CRUSHPROBE_SOURCE_DIR,
                                        dir.string());
  EXPECT_EQ(std::system(check.c_str()), 0) << check;
  // Version 1 (no strength law) is labelled too; a malformed vector is stored as it is, unlabelled.
  EXPECT_EQ(CrushModel::saved_array({1, 1, 3, 0.0, 1, 3}).labels.size(), 6u);
  EXPECT_TRUE(CrushModel::saved_array({7, 1}).labels.empty());
  // Labels that do not match the values are a programming error, refused before a file appears.
  CheckpointArray bad{"bad", {1.0, 2.0}, {"one"}, {"1"}, ""};
  EXPECT_THROW(write_checkpoint(a, (dir / "bad.h5").string(), {}, {bad}), InputError);
  EXPECT_FALSE(fs::exists(dir / "bad.h5"));
}
