// Text/HDF5 outputs: history CSV round trip, LAMMPS data round trip and rejection of bad data files,
// dump and VTK structure.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fmt/core.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "solver/io/history.hpp"
#include "solver/io/lammps_io.hpp"
#include "solver/io/vtu.hpp"
#include "solver/specimen.hpp"
#include "tests/test_util.hpp"

namespace fs = std::filesystem;
using namespace cp;

namespace {

// Per-process scratch folder, removed when the test program ends.
struct ScratchDir {
  fs::path dir = fs::temp_directory_path() / ("crushprobe_io_" + std::to_string(::getpid()));
  ScratchDir() { fs::create_directories(dir); }
  ~ScratchDir() { fs::remove_all(dir); }
};

fs::path scratch(const std::string& name) {
  static const ScratchDir d;
  return d.dir / name;
}

std::vector<std::string> split(const std::string& line, char sep = ',') {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string f; std::getline(in, f, sep);) out.push_back(f);
  return out;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A specimen with distinct, non-trivial values in every field the files carry.
Simulation sample(size_t n = 40) {
  Simulation sim;
  SpecimenSpec spec;
  spec.n_grains = n;
  generate_specimen(sim, spec);
  for (size_t k = 0; k < sim.p.size(); ++k) {
    sim.p.v[k] = Vec3(1.0 / (k + 3), -std::sqrt(double(k + 1)) * 1e-3, 1e-300 * k);
    sim.p.w[k] = Vec3(std::exp(-double(k)), 3.14159e7 / (k + 1), -0.1);
  }
  return sim;
}

void expect_data_error(const std::string& text, const std::string& what, const LammpsDataOptions& opt = {}) {
  const fs::path f = scratch("bad.data");
  std::ofstream(f) << text;
  Simulation sim = sample(3);
  const auto x0 = sim.p.x;
  try {
    read_lammps_data(sim, f.string(), opt);
    ADD_FAILURE() << "no error for: " << what;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(f.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
  EXPECT_EQ(sim.p.x, x0);
}

const char* kHeader = "title\n\n2 atoms\n1 atom types\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\n";

}  // namespace

namespace {
State history_state(int k) {
  State s;
  s.step = 100 * k + 7;
  s.time = 1.0 / 3.0 * k;
  s.stress = {1e5 + k / 7.0, 2e5 / 3.0, -1e-310};
  s.strain = {0.1 / 3, 1e-17, -0.2};
  s.porosity = 0.4 + k * 1e-16;
  s.coordination = 4.1 / 3;
  s.mech_coordination = 5.0 / 7;
  s.ufr = 1e-4 / 3;
  s.kinetic = 6.02e-23 * k;
  s.contacts = 1000 + k;
  s.sliding = k;
  s.particles = 300;
  return s;
}
void expect_same_state(const State& a, const State& b) {
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.stress, b.stress);
  EXPECT_EQ(a.strain, b.strain);
  EXPECT_EQ(a.porosity, b.porosity);
  EXPECT_EQ(a.coordination, b.coordination);
  EXPECT_EQ(a.mech_coordination, b.mech_coordination);
  EXPECT_EQ(a.ufr, b.ufr);
  EXPECT_EQ(a.kinetic, b.kinetic);
  EXPECT_EQ(a.contacts, b.contacts);
  EXPECT_EQ(a.sliding, b.sliding);
  EXPECT_EQ(a.particles, b.particles);
}
}  // namespace

// history.csv is a results table (issue 16): one plain header line, a JSON sidecar with the units and the
// attributes, an HDF5 file with units, descriptions and int64 counts; every value reads back bit for bit.
TEST(History, CsvRoundTripsExactly) {
  HistoryWriter h(scratch("hist").string(), 25.0);
  h.set_attribute("command", "crushprobe run x.toml");
  for (int k = 0; k < 5; ++k) h.add(k < 3 ? "isotropic" : "shear, \"drained\"", history_state(k));
  h.write();
  h.write();  // refresh in place
  std::ifstream in(h.csv_path());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "time,step,stage,sx,sy,sz,ex,ey,ez,porosity,coordination,mech_coordination,ufr,kinetic,contacts,sliding,particles");
  for (const HistoryRow& r : h.rows()) {
    ASSERT_TRUE(std::getline(in, line));
    std::string stage;
    if (line[line.find(',', line.find(',') + 1) + 1] == '"') {  // quoted stage: cut it out before splitting
      const size_t a = line.find('"'), b = line.rfind('"');
      stage = "shear, \"drained\"";
      EXPECT_EQ(line.substr(a, b - a + 1), "\"shear, \"\"drained\"\"\"");
      line = line.substr(0, a) + "S" + line.substr(b + 1);
    }
    const auto f = split(line);
    ASSERT_EQ(f.size(), 17u) << line;
    EXPECT_EQ(stage.empty() ? f[2] : stage, r.stage);
    auto d = [&](int c) { return std::strtod(f[c].c_str(), nullptr); };
    auto u = [&](int c) { return std::strtoull(f[c].c_str(), nullptr, 10); };
    State s;
    s.time = d(0), s.step = u(1);
    for (int a = 0; a < 3; ++a) s.stress[a] = d(3 + a), s.strain[a] = d(6 + a);
    s.porosity = d(9), s.coordination = d(10), s.mech_coordination = d(11), s.ufr = d(12), s.kinetic = d(13);
    s.contacts = u(14), s.sliding = u(15), s.particles = u(16);
    expect_same_state(s, r.s);
  }
  EXPECT_FALSE(std::getline(in, line));
  // Units and meanings: the sidecar and the HDF5 file, read as a user would (Debian's python3, h5py).
  const std::string py = fmt::format(
      "import json, h5py; m = json.load(open('{0}.json')); a = m['attributes']; "
      "assert a['density_scale'] == '25' and a['command'] == 'crushprobe run x.toml' and a['table'] == 'history', a; "
      "u = {{c['name']: (c['unit'], c['type']) for c in m['columns']}}; "
      "assert u['sz'] == ('Pa', 'float64') and u['step'] == ('1', 'int64') and u['stage'] == ('-', 'string'), u; "
      "assert u['kinetic'] == ('J', 'float64') and u['contacts'] == ('1', 'int64'), u; "
      "f = h5py.File('{0}.h5', 'r'); assert f['step'].dtype == 'int64' and f['contacts'].dtype == 'int64'; "
      "assert f['sz'].attrs['units'] == b'Pa' and len(f['coordination'].attrs['description']) > 10; "
      "assert f.attrs['format'] == b'crushprobe-table' and f.attrs['format_version'] == b'2'; "
      "assert [s.decode() for s in f['stage'][:]] == ['isotropic'] * 3 + ['shear, \"drained\"'] * 2; "
      "import sys; sys.path.insert(0, '{1}/paper_figures'); import crushprobe_io as c; t = c.read_history('{0}.csv'); "
      "assert t.attrs['units']['sz'] == 'Pa' and list(t['step']) == [7, 107, 207, 307, 407] and t['stage'][4] == 'shear, \"drained\"'; "
      "print('python ok')",
      fs::path(h.csv_path()).replace_extension().string(), CRUSHPROBE_SOURCE_DIR);
  std::ofstream(scratch("hist_check.py")) << py << "\n";
  EXPECT_EQ(std::system(("/usr/bin/python3 " + scratch("hist_check.py").string()).c_str()), 0) << py;
  EXPECT_THROW(HistoryWriter("/nonexistent_dir_crushprobe/h").write(), InputError);
}

// A resumed run reads its history back (load_csv): this format and the one before issue 16 ('#' line, "name [unit]").
TEST(History, LoadCsvReadsBothFormatsBitForBit) {
  HistoryWriter h(scratch("hist_load").string(), 1.0);
  for (int k = 0; k < 4; ++k) h.add(k < 2 ? "compaction" : "oedometer_to_A", history_state(k));
  h.write();
  HistoryWriter back(scratch("hist_load").string(), 1.0);
  ASSERT_EQ(back.load_csv(), 4u);
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(back.rows()[k].stage, h.rows()[k].stage);
    expect_same_state(back.rows()[k].s, h.rows()[k].s);
  }
  // Format 1, as written before issue 16.
  std::ifstream in(h.csv_path());
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text = "# crushprobe 0.1.0 history; density_scale=1\n"
         "time [s],step [-],stage,sx [Pa],sy [Pa],sz [Pa],ex [-],ey [-],ez [-],porosity [-],coordination [-],mech_coordination [-],"
         "ufr [-],kinetic [J],contacts [-],sliding [-],particles [-]" + text.substr(text.find('\n'));
  std::ofstream(scratch("hist_old.csv")) << text;
  HistoryWriter old(scratch("hist_old").string(), 1.0);
  ASSERT_EQ(old.load_csv(), 4u);
  for (size_t k = 0; k < 4; ++k) expect_same_state(old.rows()[k].s, h.rows()[k].s);
  // paper_figures/crushprobe_io.py reads the old format too (it took the '#' line for the header before).
  const std::string py = fmt::format("import sys; sys.path.insert(0, '{}/paper_figures'); import crushprobe_io as c; "
                                     "t = c.read_history('{}'); assert t.attrs['units']['sz'] == 'Pa' and list(t['step']) == [7, 107, 207, 307], t",
                                     CRUSHPROBE_SOURCE_DIR, scratch("hist_old.csv").string());
  std::ofstream(scratch("hist_old.py")) << py << "\n";
  EXPECT_EQ(std::system(("/usr/bin/python3 " + scratch("hist_old.py").string()).c_str()), 0) << py;
}

TEST(LammpsData, RoundTripIsExact) {
  Simulation a = sample();
  a.prm.density_scale = 1.7;  // the density column carries the scaled density
  const fs::path f = scratch("rt.data");
  write_lammps_data(a, f.string());
  Simulation b;
  b.prm.density_scale = 1.7;
  read_lammps_data(b, f.string());
  ASSERT_EQ(b.p.size(), a.p.size());
  EXPECT_EQ(b.p.id, a.p.id);
  EXPECT_EQ(b.p.x, a.p.x);
  EXPECT_EQ(b.p.r, a.p.r);
  EXPECT_EQ(b.p.v, a.p.v);
  EXPECT_EQ(b.p.w, a.p.w);
  EXPECT_EQ(b.p.mat, a.p.mat);
  EXPECT_EQ(b.wall_pos, a.wall_pos);
  b.init();
  EXPECT_EQ(b.next_id, a.p.size());
  a.init();
  for (size_t k = 0; k < a.p.size(); ++k) EXPECT_EQ(b.mass(k), a.mass(k));  // per-atom density: same bits
  // A reader that checks the density against the material: unscaled, it no longer matches.
  Simulation c;
  LammpsDataOptions checked;
  checked.density = LammpsDataOptions::Density::MaterialChecked;
  EXPECT_THROW(read_lammps_data(c, f.string(), checked), InputError);
  // Per-atom densities (the default) need no material agreement: LAMMPS's masses, whatever the material.
  Simulation d;
  read_lammps_data(d, f.string());
  d.init();
  for (size_t k = 0; k < a.p.size(); ++k) EXPECT_EQ(d.mass(k), a.mass(k));
}

// Per-atom densities as LAMMPS reads them (mass = 4/3 pi r^3 rho of each atom); walls from the box or kept.
TEST(LammpsData, PerAtomDensityAndExplicitWalls) {
  const fs::path f = scratch("rho.data");
  std::ofstream(f) << kHeader << "Atoms # sphere\n\n1 1 2e-4 1000 0.5 0.5 0.5\n2 1 1e-4 8000 0.2 0.2 0.2\n";
  Simulation s;
  read_lammps_data(s, f.string());
  EXPECT_EQ(s.wall_pos[1], 1.0);
  s.init();
  EXPECT_NEAR(s.mass(0), 1000 * 4.0 / 3.0 * kPi * 1e-12, 1e-15 * s.mass(0));
  EXPECT_NEAR(s.mass(1), 8000 * 4.0 / 3.0 * kPi * 1.25e-13, 1e-15 * s.mass(1));
  Simulation k;
  k.wall_pos = {-1, 2, -1, 2, -1, 2};
  LammpsDataOptions keep;
  keep.walls = LammpsDataOptions::Walls::Keep;
  read_lammps_data(k, f.string(), keep);
  EXPECT_EQ(k.wall_pos[0], -1.0);
  EXPECT_EQ(k.wall_pos[5], 2.0);
  expect_data_error(std::string(kHeader) + "Atoms # sphere\n\n1 1 1e-4 0 0.5 0.5 0.5\n2 1 1e-4 2650 0.2 0.2 0.2\n",
                    "density must be > 0");
  // Written back, each grain keeps its own density.
  const fs::path g = scratch("rho2.data");
  write_lammps_data(s, g.string());
  Simulation t;
  read_lammps_data(t, g.string());
  EXPECT_EQ(t.p.rho, s.p.rho);
}

TEST(LammpsData, BadFilesThrowInputErrorNamingThePath) {
  expect_data_error(std::string(kHeader) + "Atoms # sphere\n\n1 1 -1e-4 2650 0.5 0.5 0.5\n2 1 1e-4 2650 0.2 0.2 0.2\n",
                    "diameter must be > 0");
  LammpsDataOptions checked;
  checked.density = LammpsDataOptions::Density::MaterialChecked;
  expect_data_error(std::string(kHeader) + "Atoms # sphere\n\n1 1 1e-4 2650 0.5 0.5 0.5\n2 1 1e-4 2000 0.2 0.2 0.2\n",
                    "bad.data:12: density", checked);
  expect_data_error(kHeader, "missing Atoms section");
  expect_data_error(std::string(kHeader) + "Atoms # sphere\n\n1 1 1e-4 2650 0.5 0.5 0.5\n", "expected 2 rows, found 1");
  expect_data_error("\x7f" "ELF garbage\n\x01\x02\x03 \xff\xfe\n", "unsupported header line");
  expect_data_error("", "empty");
  expect_data_error(std::string(kHeader) + "Atoms # sphere\n\n1 1 1e-4 2650 0.5 0.5 0.5\n1 1 1e-4 2650 0.2 0.2 0.2\n",
                    "duplicate atom id 1");
  expect_data_error(std::string(kHeader) + "Atoms # atomic\n\n", "not supported");
  Simulation sim = sample(3);
  EXPECT_THROW(read_lammps_data(sim, scratch("does_not_exist.data").string()), InputError);
}

TEST(LammpsDump, FramesAppendAndParse) {
  Simulation sim = sample(5);
  const fs::path f = scratch("traj.dump");
  write_lammps_dump(sim, f.string(), false);
  sim.step_count = 10;
  write_lammps_dump(sim, f.string(), true);
  std::istringstream in(slurp(f));
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 2u * (9 + 5));
  EXPECT_EQ(lines[0], "ITEM: TIMESTEP");
  EXPECT_EQ(lines[14 + 1], "10");
  EXPECT_EQ(lines[4], "ITEM: BOX BOUNDS ff ff ff");
  EXPECT_EQ(lines[8], "ITEM: ATOMS id type radius x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz");
  const auto c = split(lines[9], ' ');
  ASSERT_EQ(c.size(), 18u);
  EXPECT_EQ(std::stoull(c[0]), sim.p.id[0] + 1);
  EXPECT_EQ(std::strtod(c[3].c_str(), nullptr), sim.p.x[0][0]);
  EXPECT_EQ(std::strtod(c[9].c_str(), nullptr), sim.p.w[0][0]);
  write_lammps_dump(sim, f.string(), false);  // replace: one frame again
  const std::string one = slurp(f);
  EXPECT_EQ(std::count(one.begin(), one.end(), '\n'), 9 + 5);
  EXPECT_THROW(write_lammps_dump(sim, "/nonexistent_dir_crushprobe/t.dump", true), InputError);
}

// VTU files and the .pvd series (solver/io/vtu.hpp) read back by meshio (Debian python3-meshio), as ParaView's
// own reader would: counts, ids, radii, contact forces, wall stresses and event order survive the round trip.
TEST(Vtu, FilesReadBackWithMeshio) {
  Simulation sim = cp::testing::confined_specimen(100, 1e6, 5, 0.35, 300);
  sim.compute_forces();
  const fs::path dir = scratch("vtu");
  fs::create_directories(dir);
  // Given per memory index, a grain's value follows it into the file, which lists grains by id (ids 0..n-1 here).
  std::vector<double> ratio(sim.p.size());
  for (size_t k = 0; k < ratio.size(); ++k) ratio[k] = 0.01 * (double)sim.p.id[k];
  write_vtu_particles(sim, (dir / "particles_0.vtu").string(), ratio);
  write_vtu_contacts(sim, (dir / "contacts_0.vtu").string());
  write_vtu_walls(sim, (dir / "walls_0.vtu").string());
  std::vector<CrushEvent> ev(3);
  for (int k = 0; k < 3; ++k) ev[k].id = 10 + k, ev[k].x = sim.p.x[k], ev[k].radius = sim.p.r[k], ev[k].force = 1.0 + k;
  write_vtu_events(ev, (dir / "events.vtu").string());
  PvdSeries series(dir.string(), "particles");
  series.add(sim.time, "particles_0.vtu");
  write_vtu_particles(sim, (dir / "particles_1.vtu").string());
  series.add(sim.time + 1e-6, "particles_1.vtu");
  size_t contacts = 0;
  sim.for_each_contact([&](const Simulation::ContactView&) { ++contacts; });
  ASSERT_GT(contacts, 0u);
  const std::string cmd = "/usr/bin/python3 '" + std::string(CRUSHPROBE_SOURCE_DIR) + "/tests/read_vtu.py' '" + dir.string() + "' " +
                          std::to_string(sim.p.size()) + " " + std::to_string(contacts) + " " +
                          fmt::format("{:.17g}", sim.wall_stress(2));
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  EXPECT_THROW(write_vtu_walls(sim, "/nonexistent_dir_crushprobe/w.vtu"), InputError);
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}

// Per-contact dumps (LAMMPS dump local): the rows are the solver's contacts, F = F_n n + F_t, read back exactly.
TEST(ContactDump, PairsAndWallsRoundTrip) {
  Simulation sim = cp::testing::confined_specimen(100, 1e6, 5, 0.35, 300);
  const fs::path f = scratch("contacts.dump"), w = scratch("walls.dump");
  EXPECT_THROW(write_contact_dump(sim, f.string(), false), InputError);  // grains moved since the forces
  sim.compute_forces();
  write_contact_dump(sim, f.string(), false);
  write_contact_dump(sim, f.string(), true);
  write_contact_dump(sim, w.string(), false, ContactSet::Walls);
  const auto frames = read_lammps_dump(f.string());
  ASSERT_EQ(frames.size(), 2u);
  const DumpFrame& d = frames[0];
  EXPECT_EQ(d.timestep, sim.step_count);
  std::vector<Simulation::ContactView> cs;
  sim.for_each_contact([&](const Simulation::ContactView& c) { cs.push_back(c); });
  ASSERT_EQ(d.rows.size(), cs.size());
  ASSERT_GT(cs.size(), 50u);
  size_t matched = 0;
  for (const auto& c : cs) {
    const double a = sim.p.id[c.i] + 1, b = sim.p.id[c.j] + 1;
    for (const auto& r : d.rows) {
      if (r[0] != a || r[1] != b) continue;
      ++matched;
      const Vec3 n = (sim.p.x[c.i] - sim.p.x[c.j]).normalized();
      const Vec3 ft(r[d.column("ftx")], r[d.column("fty")], r[d.column("ftz")]);
      EXPECT_NEAR((r[d.column("fn")] * n + ft - c.force).norm(), 0.0, 1e-15 * c.force.norm());
      EXPECT_NEAR(ft.dot(n), 0.0, 1e-15 * c.force.norm());
      EXPECT_EQ(r[d.column("hx")], c.history[0]);
      EXPECT_EQ(r[d.column("sliding")], c.sliding ? 1.0 : 0.0);
      EXPECT_EQ(r[d.column("overlap")], c.overlap);
    }
  }
  EXPECT_EQ(matched, cs.size());
  const auto wf = read_lammps_dump(w.string());
  ASSERT_EQ(wf.size(), 1u);
  EXPECT_EQ(wf[0].columns[1], "wall");
  size_t nw = 0;
  sim.for_each_wall_contact([&](const Simulation::WallContactView&) { ++nw; });
  EXPECT_EQ(wf[0].rows.size(), nw);
  EXPECT_GT(nw, 0u);
}
