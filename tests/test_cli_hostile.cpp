// Hostile input to the crushprobe program (issues 13, 15), one table row per case: the input (a job, campaign or
// targets file, or command-line values), and what must follow: exit code 2, one line on stderr naming the file,
// line and key (or the option), and nothing created or changed in the folder the job would write to.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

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
// Every file under dir with its content, every folder with "<dir>".
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    m[e.path().string()] = e.is_directory() ? "<dir>" : slurp(e.path());
  return m;
}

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
    {"count beyond its type", "j.toml", "[job]\nthreads = 99999999999\n", "run @FILE@", "key 'job.threads': must be at most 2147483647 (got 99999999999)"},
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
    {"threads that would wrap", "j.toml", "[job]\nthreads = 4294967297\n", "run @FILE@", "key 'job.threads': must be at most 2147483647 (got 4294967297)"},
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
};

}  // namespace

TEST(HostileInput, EveryCaseIsRefusedWithOneLineAndNothingWritten) {
  const fs::path dir = fs::temp_directory_path() / ("crushprobe_hostile_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "out");
  std::ofstream(dir / "out" / "history.csv") << "precious\n";
  size_t n = 0;
  for (const Case& c : kCases) {
    const std::map<std::string, std::string> m = {{"@DIR@", dir.string()}, {"@OUT@", (dir / "out" / "new").string()},
                                                  {"@FILE@", (dir / c.file).string()}};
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
    if (!c.file.empty()) fs::remove(dir / c.file);
    ++n;
  }
  EXPECT_GE(n, 50u);
  fs::remove_all(dir);
}
