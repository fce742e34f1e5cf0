// Hostile input to the crushprobe program (issues 13, 15), one table row per case: the input (a job, campaign or
// targets file, or command-line values), and what must follow: exit code 2, one line on stderr naming the file,
// line and key (or the option), and nothing created or changed in the folder the job would write to.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include "solver/io/checkpoint.hpp"
#include "solver/specimen.hpp"
#include "solver/stability.hpp"

namespace fs = std::filesystem;

namespace {

struct Case {
  std::string name;
  std::string file;    // input written to <dir>/<file> ("" : none); "@DIR@" and "@OUT@" are replaced
  std::string text;
  std::string args;    // the command after the executable; "@FILE@" is the input's path
  std::string expect;  // a fragment of the one-line message
};

std::string subst(std::string s, const std::map<std::string, std::string>& m) {
  for (const auto& [k, v] : m)
    for (size_t p; (p = s.find(k)) != std::string::npos;) s.replace(p, k.size(), v);
  return s;
}
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
// Every file under dir with (a hash of) its content, every folder with "<dir>".
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    m[e.path().string()] = e.is_directory() ? "<dir>" : std::to_string(std::hash<std::string>{}(slurp(e.path())));  // binary files: a hash
  return m;
}

// Checkpoints the cases read: a good one of a small loose specimen, and copies each broken in one field (written
// from a modified Simulation, or edited with the HDF5 C API where a Simulation cannot hold the fault).
cp::Simulation small_state() {
  cp::Simulation sim;
  cp::SpecimenSpec spec;
  spec.n_grains = 20;
  cp::generate_specimen(sim, spec);
  sim.init();
  return sim;
}
void write_state(const fs::path& dir, const std::string& name, const std::function<void(cp::Simulation&)>& fault) {
  cp::Simulation sim = small_state();
  fault(sim);
  cp::write_checkpoint(sim, (dir / name).string(), {{"command", "test_cli_hostile fixture"}});
}
void h5_edit(const fs::path& file, const std::function<void(hid_t)>& edit) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0) << file;
  edit(f);
  H5Fclose(f);
}
template <class T> void h5_poke(hid_t f, const char* dataset, hid_t type, size_t index, T value) {
  const hid_t ds = H5Dopen2(f, dataset, H5P_DEFAULT), space = H5Dget_space(ds);
  hsize_t n = (hsize_t)H5Sget_simple_extent_npoints(space);
  std::vector<T> v(n);
  H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  v.at(index) = value;
  H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(space);
  H5Dclose(ds);
}
void make_checkpoints(const fs::path& dir) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  write_state(dir, "good.h5", [](cp::Simulation&) {});
  write_state(dir, "nan_x.h5", [&](cp::Simulation& s) { s.p.x[3].x() = nan; });
  write_state(dir, "inf_v.h5", [&](cp::Simulation& s) { s.p.v[4].y() = inf; });
  write_state(dir, "nan_w.h5", [&](cp::Simulation& s) { s.p.w[5].z() = nan; });
  write_state(dir, "neg_r.h5", [](cp::Simulation& s) { s.p.r[6] = -1e-4; });
  write_state(dir, "dup_id.h5", [](cp::Simulation& s) { s.p.id[7] = s.p.id[2]; });
  write_state(dir, "bad_mat.h5", [](cp::Simulation& s) { s.p.mat[8] = 5; });
  write_state(dir, "neg_strength.h5", [](cp::Simulation& s) { s.p.strength[9] = -3e8; });
  write_state(dir, "neg_G.h5", [](cp::Simulation& s) { s.materials[0].G = -3e9; });
  write_state(dir, "crossed.h5", [](cp::Simulation& s) { s.wall_pos[4] = s.wall_pos[5] + 1e-4; });
  write_state(dir, "nan_wall.h5", [&](cp::Simulation& s) { s.wall_pos[1] = nan; });
  write_state(dir, "big_dt.h5", [](cp::Simulation& s) { s.dt *= 200; });
  write_state(dir, "dt_safety.h5", [](cp::Simulation& s) { s.prm.dt_safety = 1.0; });
  write_state(dir, "ghost_pair.h5", [](cp::Simulation& s) { s.import_pair_histories({{s.p.id[0], 999999, cp::Vec3(1e-9, 0, 0)}}); });
  write_state(dir, "nan_shear.h5", [&](cp::Simulation& s) { s.import_pair_histories({{s.p.id[0], s.p.id[1], cp::Vec3(nan, 0, 0)}}); });
  write_state(dir, "wall_hist.h5", [](cp::Simulation& s) { s.wall_shear[2][0] = cp::Vec3(1e-9, 0, 0); });
  fs::copy_file(dir / "wall_hist.h5", dir / "ghost_wall.h5");
  h5_edit(dir / "ghost_wall.h5", [](hid_t f) { h5_poke<uint64_t>(f, "contacts/wall_id", H5T_NATIVE_UINT64, 0, 999999); });
  fs::copy_file(dir / "good.h5", dir / "newer.h5");
  h5_edit(dir / "newer.h5", [](hid_t f) {
    const hid_t a = H5Aopen(f, "format_version", H5P_DEFAULT);
    const uint64_t v = 99;
    H5Awrite(a, H5T_NATIVE_UINT64, &v);
    H5Aclose(a);
  });
  fs::copy_file(dir / "good.h5", dir / "no_r.h5");
  h5_edit(dir / "no_r.h5", [](hid_t f) { H5Ldelete(f, "particles/r", H5P_DEFAULT); });
  const hid_t other = H5Fcreate((dir / "other.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);  // HDF5, not a checkpoint
  H5Gclose(H5Gcreate2(other, "data", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  H5Fclose(other);
  fs::copy_file(dir / "good.h5", dir / "truncated.h5");
  fs::resize_file(dir / "truncated.h5", fs::file_size(dir / "good.h5") / 2);
  std::ofstream(dir / "text.h5") << "x y z\n1 2 3\n";
  fs::create_directories(dir / "folder.h5");
  std::ofstream(dir / "plain_file") << "a regular file\n";
  // The calibration job the targets-file cases run (points A, B, C) and a valid targets file.
  std::ofstream(dir / "calib.toml") << "[job]\nkind = \"oedometer\"\noutput = \"" << (dir / "out" / "new").string()
                                    << "\"\n[crushing]\n[oedometer]\n[calibration]\ntargets = \"t.toml\"\n"
                                       "parameters = [ { key = \"material.mu\", lo = 0.1, hi = 0.5 } ]\n";
  std::ofstream(dir / "targets.toml") << "[[target]]\nname = \"A.events\"\nvalue = 100.0\ntol = 0.1\n";
}

std::string replaced(std::string s, const std::string& from, const std::string& to) { return s.replace(s.find(from), from.size(), to); }

const std::string kCampaign = "[campaign]\nname = \"h\"\noutput = \"@OUT@\"\n[[state]]\nname = \"A\"\ncheckpoint = \"@DIR@/A.h5\"\n"
                              "[state.prepare]\ngrains = 50\n[probe]\ndirections = 2\n";

const Case kCases[] = {
    // Job files: keys, types, ranges.
    {"unknown key", "j.toml", "[material]\nGG = 1.0\n", "run @FILE@", "j.toml: line 2: key 'material.GG': unknown key; did you mean 'material.G'?"},
    {"unknown section", "j.toml", "[materials]\nG = 1.0\n", "run @FILE@", "j.toml: line 1: key 'materials': unknown section; did you mean 'material'?"},
    {"key under the wrong header", "j.toml", "[solver]\nthreads = 2\n", "run @FILE@", "key 'solver.threads': unknown key; did you mean 'job.threads'?"},
    {"top-level key", "j.toml", "threads = 2\n", "run @FILE@", "j.toml: line 1: key 'threads': unknown key; did you mean 'job.threads'?"},
    {"wrong type", "j.toml", "[material]\nG = \"stiff\"\n", "run @FILE@", "j.toml: line 2: key 'material.G': expected a number"},
    {"outside the range", "j.toml", "[material]\nnu = 0.7\n", "run @FILE@", "key 'material.nu': must be in (-1, 0.5) (got 0.7)"},
    {"negative modulus", "j.toml", "[material]\nG = -3e9\n", "run @FILE@", "key 'material.G': must be > 0 (got -3e9)"},
    {"infinite", "j.toml", "[material]\nG = inf\n", "run @FILE@", "key 'material.G': must be finite (got inf)"},
    {"not a number", "j.toml", "[confinement]\npressure = nan\n", "run @FILE@", "key 'confinement.pressure': must be finite (got nan)"},
    {"fractional count", "j.toml", "[probe]\nramp_steps = 2.5\n", "run @FILE@", "j.toml: line 2: key 'probe.ramp_steps': expected an integer (got 2.5)"},
    {"negative count", "j.toml", "[probe]\nramp_steps = -1\n", "run @FILE@", "key 'probe.ramp_steps': must be >= 1 (got -1)"},
    {"count as a huge float", "j.toml", "[oedometer]\nmax_steps = 1e30\n", "run @FILE@", "key 'oedometer.max_steps': expected an integer (got 1e30)"},
    {"count beyond its type", "j.toml", "[solver]\nsort_interval = 99999999999\n", "run @FILE@", "key 'solver.sort_interval': must be at most 2147483647 (got 99999999999)"},
    {"zero threads", "j.toml", "[job]\nthreads = 0\n", "run @FILE@", "key 'job.threads': must be >= 1 (got 0)"},
    {"not a boolean", "j.toml", "[crushing]\nenabled = \"yes\"\n", "run @FILE@", "key 'crushing.enabled': expected true or false"},
    {"misspelled choice", "j.toml", "[job]\nkind = \"envelop\"\n", "run @FILE@",
     "key 'job.kind': must be one of prepare, oedometer, envelope or triaxial (got 'envelop'); did you mean 'envelope'?"},
    {"unknown contact law", "j.toml", "[contact]\nlaw = \"hooke\"\n", "run @FILE@", "key 'contact.law': must be one of hertz_mindlin"},
    {"list of strings for numbers", "j.toml", "[envelope]\nextra_deg = [\"DC\"]\n", "run @FILE@", "key 'envelope.extra_deg': expected an array of numbers"},
    {"bad grading", "j.toml", "[specimen]\ngrading = [[1e-4, 0.0], [-2e-4, 1.0]]\n", "run @FILE@", "key 'specimen.grading': grading: diameters must be > 0"},
    {"truncation below half a deviation", "j.toml", "[crushing]\ntruncation = 0.3\n", "run @FILE@", "key 'crushing.truncation': must be 0 (off) or >= 0.5"},
    {"point that does not exist", "j.toml", "[job]\nkind = \"envelope\"\n[oedometer]\nprobe_at = \"D\"\n", "run @FILE@", "key 'oedometer.probe_at': must name one of the points"},
    {"empty point list", "j.toml", "[job]\nkind = \"oedometer\"\n[oedometer]\npoints = []\n", "run @FILE@", "key 'oedometer.points': expected a non-empty array of numbers"},
    // Issue 15: infinities, NaN, casts and upper bounds (sanity caps far beyond physical values).
    {"infinite friction", "j.toml", "[material]\nmu = inf\n", "run @FILE@", "j.toml: line 2: key 'material.mu': must be finite (got inf)"},
    {"infinite wall modulus", "j.toml", "[walls]\nG = inf\n", "run @FILE@", "key 'walls.G': must be finite (got inf)"},
    {"infinite probe", "j.toml", "[job]\nkind = \"envelope\"\n[probe]\nmagnitude = inf\n", "run @FILE@", "key 'probe.magnitude': must be finite (got inf)"},
    {"infinite compaction friction", "j.toml", "[confinement]\nfriction = inf\n", "run @FILE@", "key 'confinement.friction': must be finite (got inf)"},
    {"minus infinity", "j.toml", "[material]\nnu = -inf\n", "run @FILE@", "key 'material.nu': must be finite (got -inf)"},
    {"NaN first direction", "j.toml", "[job]\nkind = \"envelope\"\n[envelope]\nfirst_deg = nan\n", "run @FILE@", "j.toml: line 4: key 'envelope.first_deg': must be finite (got nan)"},
    {"fractional directions", "j.toml", "[job]\nkind = \"envelope\"\n[envelope]\ndirections = 2.5\n", "run @FILE@", "key 'envelope.directions': expected an integer (got 2.5)"},
    {"negative check interval", "j.toml", "[job]\nkind = \"envelope\"\n[probe]\ncheck_interval = -1\n", "run @FILE@", "key 'probe.check_interval': must be >= 1 (got -1)"},
    {"huge ramp", "j.toml", "[job]\nkind = \"envelope\"\n[probe]\nramp_steps = 1e30\n", "run @FILE@", "key 'probe.ramp_steps': expected an integer (got 1e30)"},
    {"threads that would wrap", "j.toml", "[job]\nthreads = 4294967297\n", "run @FILE@", "key 'job.threads': must be at most 1024 (got 4294967297)"},
    {"modulus beyond any solid", "j.toml", "[material]\nG = 1e300\n", "run @FILE@", "j.toml: line 2: key 'material.G': must be at most 1e13 (got 1e300)"},
    {"wall modulus beyond any solid", "j.toml", "[walls]\nG = 1e20\n", "run @FILE@", "key 'walls.G': must be at most 1e13 (got 1e20)"},
    {"pressure beyond any solid", "j.toml", "[confinement]\npressure = 1e30\n", "run @FILE@", "key 'confinement.pressure': must be at most 1e11 (got 1e30)"},
    {"oedometric point beyond any solid", "j.toml", "[job]\nkind = \"oedometer\"\n[oedometer]\npoints = [3e6, 1e20]\n", "run @FILE@",
     "key 'oedometer.points': must be at most 1e11 (got 1e20)"},
    {"density beyond any solid", "j.toml", "[material]\ndensity = 1e9\n", "run @FILE@", "key 'material.density': must be at most 100000 (got 1e9)"},
    {"vanishing density scale", "j.toml", "[solver]\ndensity_scale = 1e-300\n", "run @FILE@", "key 'solver.density_scale': must be >= 1e-6 (got 1e-300)"},
    {"skin of a kilometre", "j.toml", "[solver]\nskin = 1e3\n", "run @FILE@", "key 'solver.skin': must be at most 0.1"},
    {"five million grains", "j.toml", "[specimen]\npreset = \"custom\"\ngrains = 5000000\n", "run @FILE@", "key 'specimen.grains': must be at most 1000000 (got 5000000)"},
    {"strength beyond any solid", "j.toml", "[crushing]\nsigma_lim0 = 1e20\n", "run @FILE@", "key 'crushing.sigma_lim0': must be at most 1e12 (got 1e20)"},
    {"directions beyond use", "j.toml", "[job]\nkind = \"envelope\"\n[envelope]\ndirections = 100000000\n", "run @FILE@", "key 'envelope.directions': must be at most 3600"},
    {"campaign in a run file", "j.toml", "[campaign]\nname = \"x\"\n", "run @FILE@", "j.toml: line 1: key 'campaign': unknown section"},
    {"envelope in a prepare job", "j.toml", "[job]\nkind = \"prepare\"\n[envelope]\ndirections = 4\n", "run @FILE@",
     "j.toml: line 3: key 'envelope': a prepare job runs no probes: only with job.kind = \"envelope\" (job.kind, line 2)"},
    {"probe in an oedometer job", "j.toml", "[job]\nkind = \"oedometer\"\n[oedometer]\n[probe]\nramp_steps = 10\n", "run @FILE@",
     "key 'probe': a oedometer job runs no probes"},
    {"probe in a default-kind job", "j.toml", "[probe]\nramp_steps = 10\n", "run @FILE@", "(job.kind by default)"},
    {"checkpoint with a preset", "j.toml", "[job]\ncheckpoint = \"@DIR@/x.h5\"\n[specimen]\npreset = \"mid\"\n", "run @FILE@",
     "key 'specimen.preset': contradicts job.checkpoint (line 2)"},
    {"campaign NaN direction", "c.toml", kCampaign + "first_deg = nan\n", "campaign @FILE@", "c.toml: line 11: key 'probe.first_deg': must be finite (got nan)"},
    {"campaign NaN damping", "c.toml", kCampaign + "[study]\ndamping = [nan]\n", "campaign @FILE@", "c.toml: line 12: key 'study.damping': must be finite (got nan)"},
    {"negative max tasks", "c.toml", kCampaign, "campaign @FILE@ --max-tasks -5", "--max-tasks: must be >= 0 (got -5)"},
    {"campaign 1e8 directions", "c.toml",
     "[campaign]\nname = \"h\"\noutput = \"@OUT@\"\n[[state]]\nname = \"A\"\ncheckpoint = \"@DIR@/A.h5\"\n[state.prepare]\ngrains = 50\n[probe]\ndirections = 100000000\n",
     "campaign @FILE@", "c.toml: line 10: key 'probe.directions': must be at most 3600"},
    // Files that are not job files.
    {"empty file", "j.toml", "", "run @FILE@", "j.toml: no keys (an empty or comments-only file)"},
    {"comments only", "j.toml", "# nothing here\n\n", "run @FILE@", "j.toml: no keys (an empty or comments-only file)"},
    {"a directory", "", "", "run @DIR@", "is a directory, not a job file"},
    {"missing file", "", "", "run @DIR@/none.toml", "none.toml: cannot open job file"},
    {"TOML syntax", "j.toml", "[job\nkind = 1\n", "run @FILE@", "j.toml: line 1:"},
    {"duplicate key", "j.toml", "[job]\nthreads = 1\nthreads = 2\n", "run @FILE@", "j.toml: line 3:"},
    // Contradictions name both keys.
    {"grains with a preset", "j.toml", "[specimen]\npreset = \"small\"\ngrains = 100\n", "run @FILE@",
     "j.toml: line 3: key 'specimen.grains': only with specimen.preset = \"custom\""},
    {"custom without grains", "j.toml", "[specimen]\npreset = \"custom\"\n", "run @FILE@", "key 'specimen.preset': preset = \"custom\" needs specimen.grains"},
    {"density and packing friction", "j.toml", "[job]\nkind = \"triaxial\"\n[triaxial]\nrelative_density = 0.5\npacking_friction = 0.2\n", "run @FILE@",
     "key 'triaxial.relative_density': contradicts triaxial.packing_friction (line 5)"},
    {"triaxial section in an envelope job", "j.toml", "[job]\nkind = \"envelope\"\n[triaxial]\nrate = 1.0\n", "run @FILE@", "key 'triaxial': only with job.kind = \"triaxial\""},
    {"oedometer in a prepare job", "j.toml", "[job]\nkind = \"prepare\"\n[oedometer]\nrate = 1.0\n", "run @FILE@", "key 'oedometer': a prepare job runs no oedometric path"},
    {"checkpoint and specimen", "j.toml", "[job]\ncheckpoint = \"@DIR@/x.h5\"\n[specimen]\nseed = 3\n", "run @FILE@",
     "j.toml: line 4: key 'specimen.seed': contradicts job.checkpoint (line 2)"},
    // Run-time errors name the file and key too, and come before anything is written.
    {"unreadable checkpoint", "j.toml", "[job]\noutput = \"@OUT@\"\ncheckpoint = \"@DIR@/missing.h5\"\n", "run @FILE@",
     "j.toml: line 3: key 'job.checkpoint': @DIR@/missing.h5: cannot read checkpoint"},
    // Command-line values.
    {"negative threads", "", "", "run --threads -3", "--threads: must be >= 1 (got -3)"},
    {"zero threads on the command line", "", "", "run -t 0", "--threads: must be >= 1 (got 0)"},
    {"bench without steps", "", "", "bench --steps 0", "--steps: must be >= 1 (got 0)"},
    {"bench thread list", "", "", "bench --threads 1,x", "--threads: expected comma-separated counts >= 1"},
    {"bench pressure", "", "", "bench --pressure -1", "--pressure: must be > 0"},
    {"campaign threads", "c.toml", kCampaign, "campaign @FILE@ --threads -1", "--threads: must be >= 1 (got -1)"},
    {"default-config kind", "", "", "default-config jobs", "default-config: kind must be job, campaign or targets"},
    // Campaign files: the same reader, with lines.
    {"campaign state twice", "c.toml", kCampaign + "[[state]]\nname = \"A\"\ncheckpoint = \"b.h5\"\n", "campaign @FILE@",
     "c.toml: line 12: key 'state[1].name': 'A' appears twice"},
    {"campaign moved key", "c.toml", kCampaign + "friction = 0.3\n", "campaign @FILE@",
     "c.toml: line 11: key 'probe.friction': unknown key"},
    {"campaign prepare friction", "c.toml",
     "[campaign]\nname = \"h\"\n[[state]]\nname = \"A\"\ncheckpoint = \"a.h5\"\n[state.prepare]\nfriction = 0.3\n[probe]\n", "campaign @FILE@",
     "c.toml: line 7: key 'state[0].prepare.friction': unknown key (the grains' friction is [material] mu)"},
    {"campaign model", "c.toml", kCampaign + "models = [\"ref\"]\n", "campaign @FILE@", "key 'probe.models': must be one of reference"},
    {"campaign without campaign section", "c.toml", "[[state]]\nname = \"A\"\ncheckpoint = \"a.h5\"\n[probe]\n", "campaign @FILE@",
     "c.toml: key 'campaign': missing section"},
    {"campaign damping twice", "c.toml", kCampaign + "[study]\ndamping = [0.3]\n[solver]\ndamping = 0.5\n", "campaign @FILE@",
     "c.toml: line 12: key 'study.damping': contradicts solver.damping (line 14)"},
    {"campaign count", "c.toml", kCampaign + "ramp_steps = 1.5\n", "campaign @FILE@", "c.toml: line 11: key 'probe.ramp_steps': expected an integer (got 1.5)"},
    {"campaign unreadable state", "c.toml",
     "[campaign]\nname = \"h\"\noutput = \"@OUT@\"\n[[state]]\nname = \"A\"\ncheckpoint = \"@DIR@/none.h5\"\n[probe]\ndirections = 1\n",
     "campaign @FILE@", "c.toml: line 6: key 'state[0].checkpoint': @DIR@/none.h5: cannot read checkpoint"},
    {"empty campaign file", "c.toml", "\n", "campaign @FILE@", "c.toml: no keys"},
    // Calibration: the job file's [calibration] and its targets file.
    {"calibration key", "j.toml",
     "[job]\nkind = \"oedometer\"\noutput = \"@OUT@\"\n[crushing]\n[oedometer]\n[calibration]\ntargets = \"t.toml\"\nbogus = 1\n", "calibrate @FILE@",
     "j.toml: line 8: key 'calibration.bogus': unknown key"},
    {"calibration parameter", "j.toml",
     "[job]\nkind = \"oedometer\"\noutput = \"@OUT@\"\n[crushing]\n[oedometer]\n[calibration]\ntargets = \"t.toml\"\n"
     "parameters = [ { key = \"crushing.sigma\", lo = 1.0, hi = 2.0 } ]\n",
     "calibrate @FILE@", "key 'calibration.parameters[0].key': must be one of crushing.sigma_lim0"},
    {"calibration without crushing", "j.toml",
     "[job]\nkind = \"oedometer\"\noutput = \"@OUT@\"\n[oedometer]\n[calibration]\ntargets = \"t.toml\"\n"
     "parameters = [ { key = \"material.mu\", lo = 0.1, hi = 0.5 } ]\n",
     "calibrate @FILE@", "key 'calibration': needs a [crushing] section"},
    {"calibration targets missing", "j.toml",
     "[job]\nkind = \"oedometer\"\noutput = \"@OUT@\"\n[crushing]\n[oedometer]\n[calibration]\ntargets = \"none.toml\"\n"
     "parameters = [ { key = \"material.mu\", lo = 0.1, hi = 0.5 } ]\n",
     "calibrate @FILE@", "j.toml: line 7: key 'calibration.targets': @DIR@/none.toml: cannot open targets file"},

    // ---- issue 15, second round: every key of every section, and each class of fault once.
    // [job], [specimen]
    {"empty output", "j.toml", "[job]\noutput = \"\"\n", "run @FILE@", "j.toml: line 2: key 'job.output': must not be empty"},
    {"progress interval zero", "j.toml", "[job]\nprogress_interval = 0\n", "run @FILE@", "key 'job.progress_interval': must be >= 1 (got 0)"},
    {"checkpoint not a string", "j.toml", "[job]\ncheckpoint = 5\n", "run @FILE@", "j.toml: line 2: key 'job.checkpoint': expected a string"},
    {"kind not a string", "j.toml", "[job]\nkind = 3\n", "run @FILE@", "key 'job.kind': expected a string: prepare, oedometer, envelope or triaxial"},
    {"threads beyond any node", "j.toml", "[job]\nthreads = 5000\n", "run @FILE@", "key 'job.threads': must be at most 1024 (got 5000)"},
    {"section as a value", "j.toml", "job = 3\n", "run @FILE@", "j.toml: line 1: key 'job': expected a table [job]"},
    {"key as a table", "j.toml", "[material.G]\nvalue = 3e9\n", "run @FILE@", "key 'material.G': expected a number"},
    {"negative seed", "j.toml", "[specimen]\nseed = -1\n", "run @FILE@", "key 'specimen.seed': must be >= 0 (got -1)"},
    {"fractional seed", "j.toml", "[specimen]\nseed = 3.5\n", "run @FILE@", "key 'specimen.seed': expected an integer (got 3.5)"},
    {"integer beyond 64 bits", "j.toml", "[specimen]\nseed = 99999999999999999999\n", "run @FILE@", "j.toml: line 2:"},
    {"zero grains", "j.toml", "[specimen]\npreset = \"custom\"\ngrains = 0\n", "run @FILE@", "key 'specimen.grains': must be >= 1 (got 0)"},
    {"solid fraction too dense", "j.toml", "[specimen]\ninitial_solid_fraction = 0.6\n", "run @FILE@",
     "key 'specimen.initial_solid_fraction': must be in (0, 0.5) (got 0.6)"},
    {"preset not a string", "j.toml", "[specimen]\npreset = 3\n", "run @FILE@", "key 'specimen.preset': expected a string"},
    {"grading row of one number", "j.toml", "[specimen]\ngrading = [[1e-4], [2e-4, 1.0]]\n", "run @FILE@",
     "key 'specimen.grading': each row must be [diameter_m, fraction_passing]"},
    {"grading passing not at 0", "j.toml", "[specimen]\ngrading = [[1e-4, 0.2], [2e-4, 1.0]]\n", "run @FILE@",
     "key 'specimen.grading': grading: passing must start at 0 and end at 1"},
    {"grading decreasing diameters", "j.toml", "[specimen]\ngrading = [[2e-4, 0.0], [1e-4, 1.0]]\n", "run @FILE@",
     "key 'specimen.grading': grading: diameters must increase"},
    {"grading NaN passing", "j.toml", "[specimen]\ngrading = [[1e-4, 0.0], [2e-4, nan]]\n", "run @FILE@", "key 'specimen.grading': must be finite (got nan)"},
    // [material], [walls]
    {"Poisson ratio at -1", "j.toml", "[material]\nnu = -1.0\n", "run @FILE@", "key 'material.nu': must be in (-1, 0.5) (got -1.0)"},
    {"negative friction", "j.toml", "[material]\nmu = -0.2\n", "run @FILE@", "key 'material.mu': must be >= 0 (got -0.2)"},
    {"zero density", "j.toml", "[material]\ndensity = 0\n", "run @FILE@", "key 'material.density': must be > 0 (got 0.0)"},
    {"boolean for a number", "j.toml", "[material]\ndensity = true\n", "run @FILE@", "key 'material.density': expected a number"},
    {"negative wall modulus", "j.toml", "[walls]\nG = -1e9\n", "run @FILE@", "key 'walls.G': must be >= 0 (got -1e9)"},
    {"wall Poisson ratio", "j.toml", "[walls]\nnu = 0.6\n", "run @FILE@", "key 'walls.nu': must be in (-1, 0.5) (got 0.6)"},
    {"negative wall friction", "j.toml", "[walls]\nmu = -1.0\n", "run @FILE@", "key 'walls.mu': must be >= 0 (got -1.0)"},
    {"NaN wall friction", "j.toml", "[walls]\nmu = nan\n", "run @FILE@", "key 'walls.mu': must be finite (got nan)"},
    // [solver], [contact]
    {"negative damping", "j.toml", "[solver]\ndamping = -0.1\n", "run @FILE@", "key 'solver.damping': must be in [0, 1) (got -0.1)"},
    {"unstable time step", "j.toml", "[solver]\ndt_safety = 1.0\n", "run @FILE@", "j.toml: line 2: key 'solver.dt_safety': must be in (0, @DTMAX@] (got 1.0)"},
    {"zero time step", "j.toml", "[solver]\ndt_safety = 0.0\n", "run @FILE@", "key 'solver.dt_safety': must be in (0, @DTMAX@] (got 0.0)"},
    {"density scale beyond use", "j.toml", "[solver]\ndensity_scale = 1e20\n", "run @FILE@", "key 'solver.density_scale': must be at most 1e12 (got 1e20)"},
    {"negative skin", "j.toml", "[solver]\nskin = -1e-5\n", "run @FILE@", "key 'solver.skin': must be >= 0 (got -1e-5)"},
    {"zero servo gain", "j.toml", "[solver]\nservo_alpha = 0\n", "run @FILE@", "key 'solver.servo_alpha': must be > 0 (got 0.0)"},
    {"infinite servo rate", "j.toml", "[solver]\nservo_max_rate = inf\n", "run @FILE@", "key 'solver.servo_max_rate': must be finite (got inf)"},
    {"negative sort interval", "j.toml", "[solver]\nsort_interval = -1\n", "run @FILE@", "key 'solver.sort_interval': must be >= 0 (got -1)"},
    {"contact law as a table", "j.toml", "[contact]\nlaw = { name = \"hertz_mindlin\" }\n", "run @FILE@", "key 'contact.law': expected a string"},
    {"misspelled contact law", "j.toml", "[contact]\nlaw = \"hertz_mindlim\"\n", "run @FILE@", "did you mean 'hertz_mindlin'?"},
    // [confinement]
    {"zero confinement steps", "j.toml", "[confinement]\nmax_steps = 0\n", "run @FILE@", "key 'confinement.max_steps': must be >= 1 (got 0)"},
    {"negative pressure", "j.toml", "[confinement]\npressure = -1e6\n", "run @FILE@", "key 'confinement.pressure': must be > 0 (got -1e6)"},
    {"zero compaction ufr", "j.toml", "[confinement]\ncompaction_ufr = 0\n", "run @FILE@", "key 'confinement.compaction_ufr': must be > 0 (got 0.0)"},
    {"negative hold ufr", "j.toml", "[confinement]\nhold_ufr = -1e-3\n", "run @FILE@", "key 'confinement.hold_ufr': must be > 0 (got -0.001)"},
    {"zero approach", "j.toml", "[confinement]\napproach = 0\n", "run @FILE@", "key 'confinement.approach': must be in (0, 1] (got 0.0)"},
    {"fractional ramp", "j.toml", "[confinement]\nramp_steps = 1e3\n", "run @FILE@", "key 'confinement.ramp_steps': expected an integer (got 1000.0)"},
    {"NaN stress tolerance", "j.toml", "[confinement]\nstress_tol = nan\n", "run @FILE@", "key 'confinement.stress_tol': must be finite (got nan)"},
    {"zero compaction rate", "j.toml", "[confinement]\nmax_rate = 0\n", "run @FILE@", "key 'confinement.max_rate': must be > 0 (got 0.0)"},
    // [crushing]
    {"zero reference diameter", "j.toml", "[crushing]\nd0 = 0\n", "run @FILE@", "key 'crushing.d0': must be > 0 (got 0.0)"},
    {"reference diameter of a metre", "j.toml", "[crushing]\nd0 = 5.0\n", "run @FILE@", "key 'crushing.d0': must be at most 1 (got 5.0)"},
    {"negative size modulus", "j.toml", "[crushing]\nm = -1\n", "run @FILE@", "key 'crushing.m': must be > 0 (got -1.0)"},
    {"negative variation", "j.toml", "[crushing]\nvar = -0.1\n", "run @FILE@", "key 'crushing.var': must be >= 0 (got -0.1)"},
    {"negative comminution limit", "j.toml", "[crushing]\nmin_diameter = -1e-5\n", "run @FILE@", "key 'crushing.min_diameter': must be >= 0 (got -1e-5)"},
    {"split as a number", "j.toml", "[crushing]\nsplit = 14\n", "run @FILE@", "key 'crushing.split': expected a string: 14, 57 or delete"},
    {"misspelled orientation", "j.toml", "[crushing]\norientation = \"randm\"\n", "run @FILE@",
     "key 'crushing.orientation': must be one of global or random (got 'randm'); did you mean 'random'?"},
    {"zero crushing check interval", "j.toml", "[crushing]\ncheck_interval = 0\n", "run @FILE@", "key 'crushing.check_interval': must be >= 1 (got 0)"},
    {"wall crushing as a number", "j.toml", "[crushing]\nwalls_crush = 1\n", "run @FILE@", "key 'crushing.walls_crush': expected true or false"},
    {"fractal dimension 3", "j.toml", "[crushing]\nfractal_D = 3.0\n", "run @FILE@", "key 'crushing.fractal_D': must be in (0, 3) (got 3.0)"},
    {"infinite grading top size", "j.toml", "[crushing]\ngrading_d_max = inf\n", "run @FILE@", "key 'crushing.grading_d_max': must be finite (got inf)"},
    {"negative grading lower bound", "j.toml", "[crushing]\ngrading_d_min = -1e-4\n", "run @FILE@", "key 'crushing.grading_d_min': must be >= 0 (got -0.0001)"},
    {"grading bounds crossed", "j.toml", "[crushing]\ngrading_d_max = 2e-4\ngrading_d_min = 3e-4\n", "run @FILE@",
     "j.toml: line 3: key 'crushing.grading_d_min': must be < crushing.grading_d_max (0.0002, line 2; got 0.0003)"},
    {"grading lower bound above the default top", "j.toml", "[crushing]\ngrading_d_min = 1e-3\n", "run @FILE@",
     "key 'crushing.grading_d_min': must be < crushing.grading_d_max (0.0004, its default; got 0.001)"},
    {"zero strength", "j.toml", "[crushing]\nsigma_lim0 = 0\n", "run @FILE@", "key 'crushing.sigma_lim0': must be > 0 (got 0.0)"},
    {"crushable triaxial without crushing", "j.toml", "[job]\nkind = \"triaxial\"\n[triaxial]\ncrushable = true\n", "run @FILE@",
     "j.toml: line 4: key 'triaxial.crushable': needs a [crushing] section"},
    // [oedometer]
    {"zero oedometric rate", "j.toml", "[job]\nkind = \"oedometer\"\n[oedometer]\nrate = 0\n", "run @FILE@", "key 'oedometer.rate': must be > 0 (got 0.0)"},
    {"avalanche factor 1", "j.toml", "[job]\nkind = \"oedometer\"\n[oedometer]\navalanche_factor = 1.0\n", "run @FILE@",
     "key 'oedometer.avalanche_factor': must be > 1 (got 1.0)"},
    {"negative quiet steps", "j.toml", "[job]\nkind = \"oedometer\"\n[oedometer]\nquiet_steps = -5\n", "run @FILE@", "key 'oedometer.quiet_steps': must be >= 0 (got -5)"},
    {"fractional leg limit", "j.toml", "[job]\nkind = \"oedometer\"\n[oedometer]\nmax_steps = 2.0\n", "run @FILE@",
     "key 'oedometer.max_steps': expected an integer (got 2.0)"},
    {"NaN oedometric point", "j.toml", "[job]\nkind = \"oedometer\"\n[oedometer]\npoints = [3e7, nan]\n", "run @FILE@", "key 'oedometer.points': must be finite (got nan)"},
    {"points not a list", "j.toml", "[job]\nkind = \"oedometer\"\n[oedometer]\npoints = 3e7\n", "run @FILE@", "key 'oedometer.points': expected an array of numbers"},
    {"zero hold tolerance", "j.toml", "[job]\nkind = \"oedometer\"\n[oedometer]\nhold_stress_tol = 0\n", "run @FILE@",
     "key 'oedometer.hold_stress_tol': must be > 0 (got 0.0)"},
    {"27 oedometric points", "j.toml",
     "[job]\nkind = \"oedometer\"\n[oedometer]\npoints = [1e6, 2e6, 3e6, 4e6, 5e6, 6e6, 7e6, 8e6, 9e6, 1e7, 1.1e7, 1.2e7, 1.3e7, 1.4e7, 1.5e7, 1.6e7, 1.7e7, "
     "1.8e7, 1.9e7, 2e7, 2.1e7, 2.2e7, 2.3e7, 2.4e7, 2.5e7, 2.6e7, 2.7e7]\n",
     "run @FILE@", "j.toml: line 4: key 'oedometer.points': at most 26 points, named A..Z (got 27)"},
    // [triaxial]
    {"zero cell pressure", "j.toml", "[job]\nkind = \"triaxial\"\n[triaxial]\ncell_pressure = 0\n", "run @FILE@", "key 'triaxial.cell_pressure': must be > 0 (got 0.0)"},
    {"axial strain of 60 %", "j.toml", "[job]\nkind = \"triaxial\"\n[triaxial]\naxial_strain = 0.6\n", "run @FILE@",
     "key 'triaxial.axial_strain': must be in (0, 0.5) (got 0.6)"},
    {"relative density 1", "j.toml", "[job]\nkind = \"triaxial\"\n[triaxial]\nrelative_density = 1.0\n", "run @FILE@",
     "key 'triaxial.relative_density': must be in (0, 1) (got 1.0)"},
    {"zero bisections", "j.toml", "[job]\nkind = \"triaxial\"\n[triaxial]\nmax_bisections = 0\n", "run @FILE@", "key 'triaxial.max_bisections': must be >= 1 (got 0)"},
    {"negative triaxial rate", "j.toml", "[job]\nkind = \"triaxial\"\n[triaxial]\nrate = -1.0\n", "run @FILE@", "key 'triaxial.rate': must be > 0 (got -1.0)"},
    {"zero density tolerance", "j.toml", "[job]\nkind = \"triaxial\"\n[triaxial]\ndr_tol = 0\n", "run @FILE@", "key 'triaxial.dr_tol': must be > 0 (got 0.0)"},
    {"triaxial from a checkpoint", "j.toml", "[job]\nkind = \"triaxial\"\ncheckpoint = \"@DIR@/good.h5\"\n", "run @FILE@",
     "j.toml: line 3: key 'job.checkpoint': a triaxial job packs its own specimen"},
    // [envelope], [probe]
    {"NaN extra direction", "j.toml", "[job]\nkind = \"envelope\"\n[envelope]\nextra_deg = [125.26, nan]\n", "run @FILE@", "key 'envelope.extra_deg': must be finite (got nan)"},
    {"zero directions", "j.toml", "[job]\nkind = \"envelope\"\n[envelope]\ndirections = 0\n", "run @FILE@", "key 'envelope.directions': must be >= 1 (got 0)"},
    {"unknown envelope plane", "j.toml", "[job]\nkind = \"envelope\"\n[envelope]\nplane = \"deviatorc\"\n", "run @FILE@",
     "j.toml: line 4: key 'envelope.plane': must be one of rendulic or deviatoric (got 'deviatorc'); did you mean 'deviatoric'?"},
    {"envelope plane not a string", "j.toml", "[job]\nkind = \"envelope\"\n[envelope]\nplane = 1\n", "run @FILE@", "key 'envelope.plane': expected"},
    {"Rendulic convention in the deviatoric plane", "j.toml", "[job]\nkind = \"envelope\"\n[envelope]\nplane = \"deviatoric\"\n[probe]\nconvention = \"xz\"\n",
     "run @FILE@", "j.toml: line 6: key 'probe.convention': applies to the Rendulic plane only: envelope.plane = \"deviatoric\" (line 4)"},
    {"zero probe", "j.toml", "[job]\nkind = \"envelope\"\n[probe]\nmagnitude = 0\n", "run @FILE@", "key 'probe.magnitude': must be > 0 (got 0.0)"},
    {"probe of the whole stress", "j.toml", "[job]\nkind = \"envelope\"\n[probe]\nmagnitude = 1.5\n", "run @FILE@",
     "j.toml: line 4: key 'probe.magnitude': must be < 1 with probe.magnitude_of = \"sigma1\" (its default)"},
    {"probe of the whole mean stress", "j.toml", "[job]\nkind = \"envelope\"\n[probe]\nmagnitude_of = \"p\"\nmagnitude = 1.0\n", "run @FILE@",
     "key 'probe.magnitude': must be < 1 with probe.magnitude_of = \"p\" (line 4)"},
    {"absolute probe beyond any solid", "j.toml", "[job]\nkind = \"envelope\"\n[probe]\nmagnitude_of = \"absolute\"\nmagnitude = 1e15\n", "run @FILE@",
     "key 'probe.magnitude': must be at most 1e11 (got 1e15)"},
    {"unknown magnitude reference", "j.toml", "[job]\nkind = \"envelope\"\n[probe]\nmagnitude_of = \"q\"\n", "run @FILE@",
     "key 'probe.magnitude_of': must be one of absolute, p or sigma1 (got 'q')"},
    {"unknown convention", "j.toml", "[job]\nkind = \"envelope\"\n[probe]\nconvention = \"xy\"\n", "run @FILE@", "did you mean 'xz'?"},
    {"zero hold limit", "j.toml", "[job]\nkind = \"envelope\"\n[probe]\nmax_hold_steps = 0\n", "run @FILE@", "key 'probe.max_hold_steps': must be >= 1 (got 0)"},
    {"negative probe tolerance", "j.toml", "[job]\nkind = \"envelope\"\n[probe]\nstress_tol = -0.1\n", "run @FILE@", "key 'probe.stress_tol': must be > 0 (got -0.1)"},
    {"zero probe ufr", "j.toml", "[job]\nkind = \"envelope\"\n[probe]\nufr_tol = 0\n", "run @FILE@", "key 'probe.ufr_tol': must be > 0 (got 0.0)"},
    {"NaN strain rate tolerance", "j.toml", "[job]\nkind = \"envelope\"\n[probe]\nstrain_rate_tol = nan\n", "run @FILE@",
     "key 'probe.strain_rate_tol': must be finite (got nan)"},
    // [output]
    {"negative frame interval", "j.toml", "[output]\nparticle_interval = -1\n", "run @FILE@", "key 'output.particle_interval': must be >= 0 (got -1)"},
    {"fractional contact frames", "j.toml", "[output]\ncontact_interval = 1.5\n", "run @FILE@", "key 'output.contact_interval': expected an integer (got 1.5)"},
    {"NaN heartbeat", "j.toml", "[output]\nheartbeat_s = nan\n", "run @FILE@", "key 'output.heartbeat_s': must be finite (got nan)"},
    {"format as a string", "j.toml", "[output]\nvtu = \"no\"\n", "run @FILE@", "key 'output.vtu': expected true or false"},
    {"frames with no format", "j.toml", "[output]\nvtu = false\nlammps = false\nparticle_interval = 100\n", "run @FILE@",
     "j.toml: line 4: key 'output.particle_interval': frames need a format: output.vtu and output.lammps are both false (lines 2, 3)"},
    // Run-time refusals before anything is written.
    {"output under a regular file", "j.toml", "[job]\noutput = \"@DIR@/plain_file/out\"\nkind = \"prepare\"\n[specimen]\npreset = \"custom\"\ngrains = 20\n",
     "run @FILE@", "j.toml: line 2: key 'job.output': cannot create directory '@DIR@/plain_file/out'"},
    // Checkpoints: not checkpoints, and checkpoints with one broken field (validated on read).
    {"checkpoint: a text file", "", "", "table2 @DIR@/text.h5", "@DIR@/text.h5: cannot read checkpoint: not an HDF5 file"},
    {"checkpoint: HDF5 but not a checkpoint", "", "", "table2 @DIR@/other.h5", "@DIR@/other.h5: cannot read checkpoint: not a crushprobe checkpoint"},
    {"checkpoint: truncated", "", "", "table2 @DIR@/truncated.h5", "@DIR@/truncated.h5: cannot read checkpoint:"},
    {"checkpoint: a directory", "", "", "table2 @DIR@/folder.h5", "@DIR@/folder.h5: cannot read checkpoint: is a directory"},
    {"checkpoint: missing", "", "", "table2 @DIR@/none.h5", "@DIR@/none.h5: cannot read checkpoint: No such file or directory"},
    {"checkpoint: newer format", "", "", "table2 @DIR@/newer.h5", "@DIR@/newer.h5: cannot read checkpoint: format version 99 is newer than this build reads (1)"},
    {"checkpoint: a dataset missing", "", "", "table2 @DIR@/no_r.h5", "@DIR@/no_r.h5: cannot read checkpoint: missing dataset r"},
    {"checkpoint: NaN position", "", "", "table2 @DIR@/nan_x.h5", "@DIR@/nan_x.h5: cannot read checkpoint: particles/x: not finite at row 3"},
    {"checkpoint: infinite velocity", "", "", "table2 @DIR@/inf_v.h5", "cannot read checkpoint: particles/v: not finite at row 4"},
    {"checkpoint: NaN spin", "", "", "table2 @DIR@/nan_w.h5", "cannot read checkpoint: particles/w: not finite at row 5"},
    {"checkpoint: negative radius", "", "", "table2 @DIR@/neg_r.h5", "@DIR@/neg_r.h5: cannot read checkpoint: particles/r: must be finite and > 0 at row 6"},
    {"checkpoint: duplicate ids", "", "", "table2 @DIR@/dup_id.h5", "cannot read checkpoint: particles/id: id 2 appears twice (rows 2 and 3)"},  // written in id order: the two rows are adjacent
    {"checkpoint: material index", "", "", "table2 @DIR@/bad_mat.h5", "cannot read checkpoint: particles/mat: index 5 at row 8"},
    {"checkpoint: negative strength", "", "", "table2 @DIR@/neg_strength.h5", "cannot read checkpoint: particles/strength: must be finite and >= 0 at row 9"},
    {"checkpoint: negative modulus", "", "", "table2 @DIR@/neg_G.h5", "cannot read checkpoint: materials/G: must be finite and > 0 (material 0) (got -3000000000)"},
    {"checkpoint: walls crossed", "", "", "table2 @DIR@/crossed.h5", "cannot read checkpoint: state/wall_pos: the walls of axis z are crossed"},
    {"checkpoint: NaN wall", "", "", "table2 @DIR@/nan_wall.h5", "cannot read checkpoint: state/wall_pos: must be finite (wall 1) (got nan)"},
    {"checkpoint: time step x 200", "", "", "table2 @DIR@/big_dt.h5", "cannot read checkpoint: state/dt:"},
    {"checkpoint: unstable dt_safety", "", "", "table2 @DIR@/dt_safety.h5", "cannot read checkpoint: solver/dt_safety: must be in (0, @DTMAX@], the stable range (got 1)"},
    {"checkpoint: pair of an unknown grain", "", "", "table2 @DIR@/ghost_pair.h5",
     "cannot read checkpoint: contacts/pair_id_hi: row 0 names grain id 999999, which is not in the state"},
    {"checkpoint: NaN shear history", "", "", "table2 @DIR@/nan_shear.h5", "cannot read checkpoint: contacts/pair_shear: not finite at row 0"},
    {"checkpoint: wall history of an unknown grain", "", "", "table2 @DIR@/ghost_wall.h5",
     "cannot read checkpoint: contacts/wall_id: row 0 names grain id 999999, which is not in the state"},
    {"run from a NaN checkpoint", "j.toml", "[job]\noutput = \"@OUT@\"\ncheckpoint = \"@DIR@/nan_x.h5\"\n", "run @FILE@",
     "j.toml: line 3: key 'job.checkpoint': @DIR@/nan_x.h5: cannot read checkpoint: particles/x: not finite"},
    {"run from a folder", "j.toml", "[job]\noutput = \"@OUT@\"\ncheckpoint = \"@DIR@/folder.h5\"\n", "run @FILE@",
     "j.toml: line 3: key 'job.checkpoint': @DIR@/folder.h5: cannot read checkpoint: is a directory"},
    {"campaign from a checkpoint with crossed walls", "c.toml",
     "[campaign]\nname = \"h\"\noutput = \"@OUT@\"\n[[state]]\nname = \"A\"\ncheckpoint = \"@DIR@/crossed.h5\"\n[probe]\ndirections = 1\n",
     "campaign @FILE@", "c.toml: line 6: key 'state[0].checkpoint': @DIR@/crossed.h5: cannot read checkpoint: state/wall_pos"},
    {"proximity of duplicate ids", "", "", "proximity @DIR@/dup_id.h5", "@DIR@/dup_id.h5: cannot read checkpoint: particles/id"},
    {"proximity of a text file", "", "", "proximity @DIR@/text.h5", "@DIR@/text.h5: cannot read checkpoint: not an HDF5 file"},
    {"bench from a bad checkpoint", "", "", "bench --steps 1 --checkpoint @DIR@/neg_r.h5", "--checkpoint: @DIR@/neg_r.h5: cannot read checkpoint: particles/r"},
    // Command lines (CLI11's errors on one line, like every refusal).
    {"fractional thread count", "", "", "run --threads 1.5", "Could not convert: --threads = 1.5"},
    {"thread count beyond int", "", "", "run --threads 99999999999", "Could not convert: --threads = 99999999999"},
    {"thread count beyond any node", "", "", "run --threads 5000", "--threads: must be at most 1024 (got 5000)"},
    {"empty output option", "", "", "run --output ''", "--output: must not be empty"},
    {"unknown option", "", "", "run --thread 2", "The following argument was not expected: --thread"},
    {"unknown subcommand", "", "", "runn x.toml", "runn: unknown subcommand; did you mean 'run'?"},
    {"no subcommand", "", "", "", "A subcommand is required"},
    {"table2 without files", "", "", "table2", "checkpoints is required"},
    {"bench unknown preset", "", "", "bench --preset huge", "--preset: must be one of tiny, small, mid or large (got 'huge')"},
    {"bench NaN pressure", "", "", "bench --pressure nan", "--pressure: must be > 0 [Pa] (got nan)"},
    {"bench pressure beyond any solid", "", "", "bench --pressure 1e30", "--pressure: must be at most 1e11 [Pa]"},
    {"bench empty thread list", "", "", "bench --threads ''", "--threads: expected comma-separated counts >= 1 (got '')"},
    {"bench zero threads", "", "", "bench --threads 1,0", "--threads: expected comma-separated counts >= 1 (got '1,0')"},
    {"bench fractional steps", "", "", "bench --steps 2.5", "Could not convert: --steps = 2.5"},
    {"campaign fractional max tasks", "c.toml", kCampaign, "campaign @FILE@ --max-tasks 1.5", "Could not convert: --max-tasks = 1.5"},
    {"campaign threads beyond any node", "c.toml", kCampaign, "campaign @FILE@ --threads 100000", "--threads: must be at most 1024 (got 100000)"},
    {"default-config extra argument", "", "", "default-config job campaign", "The following argument was not expected: campaign"},
    {"calibrate --events -5", "j.toml", "[job]\nkind = \"oedometer\"\n", "calibrate @FILE@ --events -5", "not expected: -5 --events"},
    {"calibrate --max-iter 0", "j.toml", "[job]\nkind = \"oedometer\"\n", "calibrate @FILE@ --max-iter 0", "not expected: 0 --max-iter"},
    // Campaign files.
    {"campaign TOML syntax", "c.toml", "[campaign]\nname = \"h\"\n[[state]\nname = \"A\"\n", "campaign @FILE@", "c.toml: line 3:"},
    {"campaign directory", "", "", "campaign @DIR@", "is a directory, not a campaign file"},
    {"campaign missing file", "", "", "campaign @DIR@/none.toml", "none.toml: cannot open campaign file"},
    {"campaign comments only", "c.toml", "# a campaign, some day\n", "campaign @FILE@", "c.toml: no keys (an empty or comments-only file)"},
    {"campaign name with a slash", "c.toml", "[campaign]\nname = \"a/b\"\n[[state]]\nname = \"A\"\ncheckpoint = \"a.h5\"\n[probe]\n", "campaign @FILE@",
     "c.toml: line 2: key 'campaign.name': letters, digits, '-', '_' and '.' only"},
    {"campaign zero threads", "c.toml", "[campaign]\nname = \"h\"\nthreads = 0\n[[state]]\nname = \"A\"\ncheckpoint = \"a.h5\"\n[probe]\n", "campaign @FILE@",
     "c.toml: line 3: key 'campaign.threads': must be >= 1 (got 0)"},
    {"campaign state without checkpoint", "c.toml", "[campaign]\nname = \"h\"\n[[state]]\nname = \"A\"\n[probe]\n", "campaign @FILE@",
     "key 'state[0].checkpoint': required"},
    {"campaign state without name", "c.toml", "[campaign]\nname = \"h\"\n[[state]]\ncheckpoint = \"a.h5\"\n[probe]\n", "campaign @FILE@",
     "key 'state[0].name': required"},
    {"campaign one grain", "c.toml", kCampaign.substr(0, kCampaign.find("grains")) + "grains = 1\n[probe]\n", "campaign @FILE@",
     "c.toml: line 8: key 'state[0].prepare.grains': must be >= 2 (got 1)"},
    {"campaign radial path without a stop", "c.toml", kCampaign.substr(0, kCampaign.find("grains")) + "eta = 0.5\n[probe]\n", "campaign @FILE@",
     "key 'state[0].prepare.eta': a radial path needs p_stop or ig_stop"},
    {"campaign eta 3", "c.toml", kCampaign.substr(0, kCampaign.find("grains")) + "eta = 3.0\np_stop = 1e7\n[probe]\n", "campaign @FILE@",
     "key 'state[0].prepare.eta': must be in [0, 3) (got 3.0)"},
    {"campaign infinite stop pressure", "c.toml", kCampaign.substr(0, kCampaign.find("grains")) + "eta = 0.5\np_stop = inf\n[probe]\n", "campaign @FILE@",
     "key 'state[0].prepare.p_stop': must be finite (got inf)"},
    {"campaign zero increments", "c.toml", kCampaign.substr(0, kCampaign.find("grains")) + "eta = 0.5\nig_stop = 0.1\ndp_fraction = 0\n[probe]\n",
     "campaign @FILE@", "key 'state[0].prepare.dp_fraction': must be in (0, 1] (got 0.0)"},
    {"campaign negative seed", "c.toml", kCampaign.substr(0, kCampaign.find("grains")) + "seed = -3\n[probe]\n", "campaign @FILE@",
     "key 'state[0].prepare.seed': must be >= 0 (got -3)"},
    {"campaign no models", "c.toml", kCampaign + "models = []\n", "campaign @FILE@", "c.toml: line 11: key 'probe.models': expected a non-empty array of strings"},
    {"campaign model twice", "c.toml", kCampaign + "models = [\"reference\", \"elastic\", \"reference\"]\n", "campaign @FILE@",
     "key 'probe.models': 'reference' appears twice"},
    {"campaign pure crushing without crushing", "c.toml", kCampaign + "models = [\"pure_crushing\"]\n", "campaign @FILE@",
     "key 'probe.models': pure_crushing needs a [crushing] section"},
    {"campaign split study without crushing", "c.toml", kCampaign + "[study]\nsplit = [\"14\", \"57\"]\n", "campaign @FILE@",
     "c.toml: line 12: key 'study.split': needs a [crushing] section"},
    {"campaign damping study of 1", "c.toml", kCampaign + "[study]\ndamping = [0.2, 1.0]\n", "campaign @FILE@", "key 'study.damping': must be in [0, 1) (got 1.0)"},
    {"campaign damping listed twice", "c.toml", kCampaign + "[study]\ndamping = [0.2, 0.5, 0.2]\n", "campaign @FILE@",
     "c.toml: line 12: key 'study.damping': 0.2 appears twice"},
    {"campaign job section", "c.toml", kCampaign + "[job]\nkind = \"envelope\"\n", "campaign @FILE@", "c.toml: line 11: key 'job': unknown section"},
    {"campaign zero directions", "c.toml", replaced(kCampaign, "directions = 2", "directions = 0"), "campaign @FILE@", "key 'probe.directions': must be >= 1 (got 0)"},
    {"campaign unstable time step", "c.toml", kCampaign + "[solver]\ndt_safety = 0.9\n", "campaign @FILE@",
     "c.toml: line 12: key 'solver.dt_safety': must be in (0, @DTMAX@] (got 0.9)"},
    {"campaign probe of the whole stress", "c.toml", kCampaign + "magnitude = 2.0\n", "campaign @FILE@",
     "c.toml: line 11: key 'probe.magnitude': must be < 1 with probe.magnitude_of = \"sigma1\""},
    {"campaign infinite modulus", "c.toml", kCampaign + "[material]\nG = inf\n", "campaign @FILE@", "c.toml: line 12: key 'material.G': must be finite (got inf)"},
    // Calibration job files and targets files.
    {"calibration zero trials", "j.toml",
     "[job]\nkind = \"oedometer\"\noutput = \"@OUT@\"\n[crushing]\n[oedometer]\n[calibration]\ntargets = \"t.toml\"\nmax_trials = 0\n"
     "parameters = [ { key = \"material.mu\", lo = 0.1, hi = 0.5 } ]\n",
     "calibrate @FILE@", "j.toml: line 8: key 'calibration.max_trials': must be >= 1 (got 0)"},
    {"calibration fractional trials", "j.toml",
     "[job]\nkind = \"oedometer\"\n[crushing]\n[oedometer]\n[calibration]\ntargets = \"t.toml\"\nmax_trials = 2.5\n"
     "parameters = [ { key = \"material.mu\", lo = 0.1, hi = 0.5 } ]\n",
     "calibrate @FILE@", "key 'calibration.max_trials': expected an integer (got 2.5)"},
    {"calibration negative parallel", "j.toml",
     "[job]\nkind = \"oedometer\"\n[crushing]\n[oedometer]\n[calibration]\ntargets = \"t.toml\"\nparallel = -5\n"
     "parameters = [ { key = \"material.mu\", lo = 0.1, hi = 0.5 } ]\n",
     "calibrate @FILE@", "key 'calibration.parallel': must be >= 1 (got -5)"},
    {"calibration min distance", "j.toml",
     "[job]\nkind = \"oedometer\"\n[crushing]\n[oedometer]\n[calibration]\ntargets = \"t.toml\"\nmin_distance = 0.7\n"
     "parameters = [ { key = \"material.mu\", lo = 0.1, hi = 0.5 } ]\n",
     "calibrate @FILE@", "key 'calibration.min_distance': must be in (0, 0.5) (got 0.7)"},
    {"calibration no parameters", "j.toml", "[job]\nkind = \"oedometer\"\n[crushing]\n[oedometer]\n[calibration]\ntargets = \"t.toml\"\nparameters = []\n",
     "calibrate @FILE@", "j.toml: line 7: key 'calibration.parameters'"},
    {"calibration box reversed", "j.toml",
     "[job]\nkind = \"oedometer\"\n[crushing]\n[oedometer]\n[calibration]\ntargets = \"t.toml\"\nparameters = [ { key = \"material.mu\", lo = 0.5, hi = 0.1 } ]\n",
     "calibrate @FILE@", "key 'calibration.parameters[0].hi': must be > lo (0.5)"},
    {"calibration log box through zero", "j.toml",
     "[job]\nkind = \"oedometer\"\n[crushing]\n[oedometer]\n[calibration]\ntargets = \"t.toml\"\n"
     "parameters = [ { key = \"crushing.var\", lo = 0.0, hi = 0.5, log = true } ]\n",
     "calibrate @FILE@", "key 'calibration.parameters[0].lo': a log-scaled parameter needs lo > 0"},
    {"calibration NaN bound", "j.toml",
     "[job]\nkind = \"oedometer\"\n[crushing]\n[oedometer]\n[calibration]\ntargets = \"t.toml\"\nparameters = [ { key = \"material.mu\", lo = nan, hi = 0.5 } ]\n",
     "calibrate @FILE@", "key 'calibration.parameters[0].lo': must be finite (got nan)"},
    {"calibration box beyond the key's range", "j.toml",
     "[job]\nkind = \"oedometer\"\n[crushing]\n[oedometer]\n[calibration]\ntargets = \"t.toml\"\nparameters = [ { key = \"material.G\", lo = 1e9, hi = 1e300 } ]\n",
     "calibrate @FILE@", "key 'calibration.parameters[0].hi': must be at most 1e13, the range of material.G (got 1e300)"},
    {"calibration parameter twice", "j.toml",
     "[job]\nkind = \"oedometer\"\n[crushing]\n[oedometer]\n[calibration]\ntargets = \"t.toml\"\n"
     "parameters = [ { key = \"material.mu\", lo = 0.1, hi = 0.5 },\n  { key = \"material.mu\", lo = 0.2, hi = 0.4 } ]\n",
     "calibrate @FILE@", "j.toml: line 8: key 'calibration.parameters[1].key': 'material.mu' appears twice (parameters[0], line 7)"},
    {"calibration parameter without bounds", "j.toml",
     "[job]\nkind = \"oedometer\"\n[crushing]\n[oedometer]\n[calibration]\ntargets = \"t.toml\"\nparameters = [ { key = \"material.mu\", lo = 0.1 } ]\n",
     "calibrate @FILE@", "key 'calibration.parameters[0]': needs hi"},
    {"calibration from a checkpoint", "j.toml",
     "[job]\nkind = \"oedometer\"\ncheckpoint = \"@DIR@/good.h5\"\n[crushing]\n[oedometer]\n[calibration]\ntargets = \"t.toml\"\n"
     "parameters = [ { key = \"material.mu\", lo = 0.1, hi = 0.5 } ]\n",
     "calibrate @FILE@", "j.toml: line 3: key 'job.checkpoint': a calibration prepares its own compacted specimen"},
    {"calibration without oedometer", "j.toml",
     "[job]\nkind = \"oedometer\"\n[crushing]\n[calibration]\ntargets = \"t.toml\"\nparameters = [ { key = \"material.mu\", lo = 0.1, hi = 0.5 } ]\n",
     "calibrate @FILE@", "key 'calibration': needs an [oedometer] section"},
    {"calibrate a job without calibration", "j.toml", "[job]\nkind = \"oedometer\"\n[oedometer]\n", "calibrate @FILE@",
     "j.toml: key 'calibration': missing section"},
    {"calibration output under a regular file", "j.toml",
     "[job]\nkind = \"oedometer\"\noutput = \"@DIR@/plain_file/calib\"\n[crushing]\n[oedometer]\n[calibration]\ntargets = \"@DIR@/targets.toml\"\n"
     "parameters = [ { key = \"material.mu\", lo = 0.1, hi = 0.5 } ]\n",
     "calibrate @FILE@", "j.toml: line 3: key 'job.output': cannot create directory '@DIR@/plain_file/calib'"},
    {"targets: unknown quantity", "t.toml", "[[target]]\nname = \"A.evnts\"\nvalue = 100.0\ntol = 0.1\n", "calibrate @DIR@/calib.toml",
     "t.toml: line 2: key 'target[0].name': unknown quantity 'evnts'"},
    {"targets: no point", "t.toml", "[[target]]\nname = \"events\"\nvalue = 100.0\ntol = 0.1\n", "calibrate @DIR@/calib.toml",
     "t.toml: line 2: key 'target[0].name': must be \"<point>.<quantity>\" with a point A..Z (got 'events')"},
    {"targets: point not on the path", "t.toml", "[[target]]\nname = \"D.events\"\nvalue = 100.0\ntol = 0.1\n", "calibrate @DIR@/calib.toml",
     "t.toml: line 2: key 'target[0].name': point D is not on the path of @DIR@/calib.toml (oedometer.points: A..C)"},
    {"targets: zero tolerance", "t.toml", "[[target]]\nname = \"A.events\"\nvalue = 100.0\ntol = 0\n", "calibrate @DIR@/calib.toml",
     "t.toml: line 4: key 'target[0].tol': must be > 0 (got 0.0)"},
    {"targets: negative weight", "t.toml", "[[target]]\nname = \"A.events\"\nvalue = 100.0\ntol = 0.1\nweight = -1.0\n", "calibrate @DIR@/calib.toml",
     "key 'target[0].weight': must be >= 0 (got -1.0)"},
    {"targets: NaN value", "t.toml", "[[target]]\nname = \"A.events\"\nvalue = nan\ntol = 0.1\n", "calibrate @DIR@/calib.toml",
     "t.toml: line 3: key 'target[0].value': must be finite (got nan)"},
    {"targets: value missing", "t.toml", "[[target]]\nname = \"A.events\"\ntol = 0.1\n", "calibrate @DIR@/calib.toml", "key 'target[0].value': required"},
    {"targets: same target twice", "t.toml", "[[target]]\nname = \"A.N\"\nvalue = 1.0\ntol = 0.1\n[[target]]\nname = \"A.N\"\nvalue = 2.0\ntol = 0.1\n",
     "calibrate @DIR@/calib.toml", "t.toml: line 6: key 'target[1].name': 'A.N' appears twice (target[0], line 2)"},
    {"targets: unknown key", "t.toml", "[[target]]\nname = \"A.N\"\nvalue = 1.0\ntol = 0.1\nweigth = 2.0\n", "calibrate @DIR@/calib.toml",
     "t.toml: line 5: key 'target[0].weigth': unknown key; did you mean 'target[].weight'?"},
    {"targets: relative as a number", "t.toml", "[[target]]\nname = \"A.N\"\nvalue = 1.0\ntol = 0.1\nrelative = 1\n", "calibrate @DIR@/calib.toml",
     "key 'target[0].relative': expected true or false"},
    {"targets: comments only", "t.toml", "# to do\n", "calibrate @DIR@/calib.toml", "t.toml: no keys (an empty or comments-only file)"},
    {"targets: no target tables", "t.toml", "target = 3\n", "calibrate @DIR@/calib.toml", "t.toml: line 1: key 'target'"},
};

}  // namespace

TEST(HostileInput, EveryCaseIsRefusedWithOneLineAndNothingWritten) {
  const fs::path dir = fs::temp_directory_path() / ("crushprobe_hostile_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "out");
  std::ofstream(dir / "out" / "history.csv") << "precious\n";
  make_checkpoints(dir);
  size_t n = 0;
  for (const Case& c : kCases) {
    std::ostringstream dtmax;
    dtmax << cp::kDtSafetyMax;
    const std::map<std::string, std::string> m = {{"@DIR@", dir.string()}, {"@OUT@", (dir / "out" / "new").string()},
                                                  {"@FILE@", (dir / c.file).string()}, {"@DTMAX@", dtmax.str()}};
    if (!c.file.empty()) std::ofstream(dir / c.file, std::ios::binary) << subst(c.text, m);
    const auto before = snapshot(dir);
    const fs::path err = fs::temp_directory_path() / ("crushprobe_hostile_err_" + std::to_string(::getpid()));
    const std::string cmd = std::string("cd '") + dir.string() + "' && '" + CRUSHPROBE_EXE + "' " + subst(c.args, m) + " > /dev/null 2> '" +
                            err.string() + "'";
    const int rc = std::system(cmd.c_str());
    const std::string msg = slurp(err);
    fs::remove(err);
    EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 2) << c.name << ": exit status " << rc << "\n" << msg;
    EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 1) << c.name << ": not one line:\n" << msg;
    EXPECT_NE(msg.find(subst(c.expect, m)), std::string::npos) << c.name << "\nexpected: " << subst(c.expect, m) << "\ngot:      " << msg;
    EXPECT_EQ(snapshot(dir), before) << c.name << ": a file was created or changed";
    EXPECT_FALSE(fs::exists(dir / "out" / "new")) << c.name << ": the output folder was created";
    if (!c.file.empty()) fs::remove(dir / c.file);
    ++n;
  }
  EXPECT_GE(n, 150u);
  fs::remove_all(dir);
}
