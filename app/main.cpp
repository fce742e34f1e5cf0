// crushprobe: a DEM laboratory for the incremental response of crushable granular soils
// (Ciantia, Arroyo, Calvetti & Gens, IJNAG 2016). Subcommands: run, campaign, calibrate, proximity, table2, bench,
// default-config, keys. Exit codes: 0 done, 2 bad input (one line naming the file and key, or the option),
// 3 a run stopped with a diagnosis, 1 an internal error.
#include <cstdlib>
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>

#include "app/campaign_file.hpp"
#include "app/jobs.hpp"
#include "app/keys.hpp"
#include "app/output_folder.hpp"
#include "solver/guards.hpp"
#include "app/sections.hpp"
#include "solver/version.hpp"

namespace {
using cp::sections::kMaxThreads;
// Command-line values are checked as strictly as file keys: "--threads: must be >= 1 (got -3)".
void require(bool ok, const std::string& option, const std::string& what) {
  if (!ok) throw cp::InputError(option + ": " + what);
}
// Under mpirun every rank parses the command line alike and refuses it alike (before MPI starts): only the
// launcher's rank 0 prints the line (Open MPI, PMIx and PMI name the rank in the environment).
bool quiet_rank() {
  for (const char* v : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"})
    if (const char* r = std::getenv(v)) return std::atoi(r) > 0;
  return false;
}
template <class... A> void refuse(fmt::format_string<A...> f, A&&... a) {
  if (!quiet_rank()) fmt::print(stderr, f, std::forward<A>(a)...);
}
void print_warnings(const std::vector<std::string>& w) {
  for (const std::string& s : w) fmt::print(stderr, "crushprobe: warning: {}\n", s);
}
}  // namespace

int main(int argc, char** argv) {
  // hwloc (inside Open MPI) prints "failed to find sysfs cpu topology" lines where /sys is absent (containers,
  // chroots): keep an error to crushprobe's one line unless the user asked for hwloc's messages.
  setenv("HWLOC_HIDE_ERRORS", "2", 0);
  CLI::App app{"crushprobe: incremental stress-strain response of crushable granular soils by DEM"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("crushprobe ") + cp::version_string());

  std::string file;
  int threads = 0;
  std::string output;
  auto* run = app.add_subcommand("run", "run the job described by a TOML file (no file: the embedded default)");
  run->add_option("file", file, "job file (.toml)");
  auto* run_threads = run->add_option("-t,--threads", threads, "override [job].threads (>= 1)");
  auto* run_output = run->add_option("-o,--output", output, "override [job].output");
  std::string resume_dir;
  auto* run_resume = run->add_option("--resume", resume_dir,
                                     "continue the run job in this output folder (its job.toml) from its last completed phase");
  run_resume->excludes(run_output);

  std::string kind = "job";
  auto* defcfg = app.add_subcommand("default-config", "print a file with every key, its default and unit (the default job)");
  defcfg->add_option("kind", kind, "job (the embedded default job) | campaign | targets");

  auto* keys = app.add_subcommand("keys", "print the key reference of every file kind (docs/keys.md)");

  std::string preset = "mid", thr = "1,2", ckpt;
  double pressure = 3e6;
  long steps = 3000;
  auto* bench = app.add_subcommand("bench", "particle-steps per second on a packed specimen, 1 and 2 threads");
  bench->add_option("--preset", preset, "tiny | small | mid | large");
  bench->add_option("--pressure", pressure, "confinement [Pa]");
  bench->add_option("--steps", steps, "timed steps per thread count");
  bench->add_option("--threads", thr, "comma-separated thread counts");
  bench->add_option("--checkpoint", ckpt, "use this packed specimen instead of preparing one");
  bool bench_profile = false;
  bench->add_flag("--profile", bench_profile, "after each timed run, time the same steps by phase (per thread)");
  bool bench_oedo = false;
  bench->add_flag("--oedometer", bench_oedo, "from --checkpoint, the oedometric path with crushing instead of a hold");
  double bench_skin = -1;
  bench->add_option("--skin", bench_skin, "Verlet skin [m] (0: the solver's automatic skin; default: the checkpoint's setting)");
  std::string bench_halo = "auto";
  bench->add_option("--halo", bench_halo, "how 2+ threads read the other blocks' grains: auto (timed in turn), shared, frames")
      ->check(CLI::IsMember({"auto", "shared", "frames"}));

  std::vector<std::string> t2files;
  auto* table2 = app.add_subcommand("table2", "print the paper's Table-2 row (counts by generation, stresses, porosity) of checkpoints");
  table2->add_option("checkpoints", t2files, "checkpoint files (e.g. out/oedometer/point_A.h5)")->required();
  std::string t2gsd;
  table2->add_option("--gsd", t2gsd, "also write each state's grading (retained grains + fractal complement, Fig. 5d/15a) as DIR/gsd_<checkpoint name>.csv/.h5");

  std::string proxfile, proxstem;
  auto* prox = app.add_subcommand("proximity", "per grain, the force increase that would break it; table + figure (issue 10)");
  prox->add_option("checkpoint", proxfile, "checkpoint of a state reached with crushing (e.g. out/default/point_A.h5)")->required();
  prox->add_option("-o,--output", proxstem, "output stem (default: proximity_<checkpoint name> beside the checkpoint)");
  std::string proxsplit;
  size_t proxgrains = 100;
  prox->add_option("--split-test", proxsplit, "also break each of the --grains grains closest to failing alone with these patterns, each optionally with a fragment_inset (e.g. 14,57,57:0.01,delete) and count the grains that fail at once: <stem>_split_test.csv");
  prox->add_option("--grains", proxgrains, "grains for --split-test (default 100)");
  uint64_t proxsteps = 0;
  prox->add_option("--hold-steps", proxsteps, "--split-test: also hold this many steps after each split and count every grain that fails in them (default 0: the static count only)");

  std::string cfile;
  auto* calib = app.add_subcommand("calibrate", "calibrate model parameters to Table-2 targets (response surfaces, GSL Nelder-Mead)");
  calib->add_option("file", cfile, "oedometer job file with a [calibration] section (see verification/calibration/)")->required();

  std::string campfile;
  int camp_threads = 0;
  long max_tasks = -1;
  bool no_gather = false;
  auto* camp = app.add_subcommand("campaign", "run a probe campaign (resumable; threads, and MPI ranks under mpirun)");
  camp->add_option("file", campfile, "campaign file (see probes/campaigns/)")->required();
  auto* camp_thr = camp->add_option("--threads", camp_threads, "probes at once per rank, and the threads of a state's preparation (>= 1; default: the campaign file's)");
  auto* camp_max = camp->add_option("--max-tasks", max_tasks, "stop after computing this many tasks (all ranks together); rerun to resume");
  camp->add_flag("--no-gather", no_gather, "do not build the tables at the end");
  bool retry_faulted = false, gather_only = false;
  camp->add_flag("--gather-only", gather_only,
                 "compute nothing: the tables of the states whose tasks are all done and their summary (while the rest runs)");
  camp->add_flag("--retry-faulted", retry_faulted,
                 "compute the faulted tasks again (a probe stopped by a diagnosed fault is recorded and not repeated otherwise)");
  std::string schedule = "dynamic";
  camp->add_option("--schedule", schedule,
                   "dynamic: rank 0 hands out the next task, longest first, to whichever worker asks (default); static: task k "
                   "on rank k mod ranks (for comparisons)");

  cp::set_command_line(argc, argv);
  cp::install_interrupt_handlers();  // SIGINT/SIGTERM: the step finishes, outputs are marked, exit 128 + signal
  // A misspelled subcommand: CLI11 would say only "A subcommand is required".
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    for (const CLI::App* sc : app.get_subcommands([](const CLI::App*) { return true; })) names.push_back(sc->get_name());
    if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
      const std::string s = cp::schema::suggestion(argv[1], names);
      refuse("crushprobe: error: {}: unknown subcommand{} (crushprobe --help)\n", argv[1], s.empty() ? "" : "; did you mean '" + s + "'?");
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // One line, as every refusal (CLI11 adds "Run with --help for more information." on a second).
    std::string what = e.what();
    std::replace(what.begin(), what.end(), '\n', ' ');
    refuse("crushprobe: error: {} (crushprobe --help)\n", what);
    return 2;
  }
  try {
    if (defcfg->parsed()) {
      if (kind == "job") std::cout << cp::default_config_text();
      else if (kind == "campaign") std::cout << cp::campaign_template();
      else if (kind == "targets") std::cout << cp::targets_template();
      else throw cp::InputError("default-config: kind must be job, campaign or targets (got '" + kind + "')");
      return 0;
    }
    if (keys->parsed()) {
      std::cout << cp::key_reference();
      return 0;
    }
    if (camp->parsed()) {
      require(!camp_thr->count() || camp_threads >= 1, "--threads", fmt::format("must be >= 1 (got {})", camp_threads));
      require(!camp_thr->count() || camp_threads <= kMaxThreads, "--threads", fmt::format("must be at most {} (got {})", kMaxThreads, camp_threads));
      require(!camp_max->count() || max_tasks >= 0, "--max-tasks", fmt::format("must be >= 0 (got {})", max_tasks));
      return gather_only ? cp::gather_campaign_command(campfile)
                         : cp::run_campaign_command(campfile, camp_threads, max_tasks, !no_gather, schedule, retry_faulted);
    }
    if (calib->parsed()) {
      const cp::JobConfig c = cp::load_job_file(cfile);
      print_warnings(c.warnings);
      return cp::run_calibrate(c);
    }
    if (table2->parsed()) return cp::run_table2(t2files, t2gsd);
    if (prox->parsed()) {
      std::vector<std::string> pats;
      std::stringstream ss(proxsplit);
      for (std::string tok; std::getline(ss, tok, ',');) pats.push_back(tok);
      require(proxsplit.empty() || proxgrains >= 1, "--grains", fmt::format("must be >= 1 (got {})", proxgrains));
      return cp::run_proximity(proxfile, proxstem, pats, proxgrains, proxsteps);
    }
    if (bench->parsed()) {
      require(steps >= 1, "--steps", fmt::format("must be >= 1 (got {})", steps));
      require(std::isfinite(pressure) && pressure > 0, "--pressure", fmt::format("must be > 0 [Pa] (got {})", pressure));
      // The bound of [confinement] pressure (app/sections.cpp).
      require(pressure <= 1e11, "--pressure", fmt::format("must be at most 1e11 [Pa] (got {})", pressure));
      require(preset == "tiny" || preset == "small" || preset == "mid" || preset == "large", "--preset",
              "must be one of tiny, small, mid or large (got '" + preset + "')");
      require(!thr.empty(), "--threads", "expected comma-separated counts >= 1 (got '')");
      std::stringstream ss(thr);
      for (std::string tok; std::getline(ss, tok, ',');) {
        size_t used = 0;
        int n = 0;
        try {
          n = std::stoi(tok, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        require(used == tok.size() && n >= 1, "--threads", "expected comma-separated counts >= 1 (got '" + thr + "')");
        require(n <= kMaxThreads, "--threads", fmt::format("must be at most {} (got {})", kMaxThreads, n));
      }
      return cp::run_bench(preset, pressure, (uint64_t)steps, thr, ckpt, bench_profile, bench_oedo, bench_skin, bench_halo);
    }
    require(!run_threads->count() || threads >= 1, "--threads", fmt::format("must be >= 1 (got {})", threads));
    require(!run_threads->count() || threads <= kMaxThreads, "--threads", fmt::format("must be at most {} (got {})", kMaxThreads, threads));
    require(!run_output->count() || !output.empty(), "--output", "must not be empty");
    if (run_resume->count()) {
      require(file.empty(), "--resume", "takes the job from the folder's job.toml; give no job file");
      require(!resume_dir.empty(), "--resume", "must not be empty");
      // Parsed under its original name: every output records the same job source as an uninterrupted run.
      cp::JobConfig c = cp::parse_job_file(cp::manifest_config(resume_dir), cp::manifest_job_file(resume_dir));
      print_warnings(c.warnings);
      if (run_threads->count()) c.threads = c.solver.threads = c.envelope.threads = threads;
      c.output = resume_dir;
      return cp::run_job(c, true);
    }
    cp::JobConfig c = file.empty() ? cp::parse_job_file(cp::default_config_text(), "<embedded default>") : cp::load_job_file(file);
    print_warnings(c.warnings);
    if (run_threads->count()) c.threads = c.solver.threads = c.envelope.threads = threads;
    if (run_output->count()) c.output = output;
    return cp::run_job(c);
  } catch (const cp::InputError& e) {
    refuse("crushprobe: error: {}\n", e.what());
    return 2;
  } catch (const cp::RunFault& e) {
    refuse("crushprobe: run stopped: {}\n", e.what());
    return 3;
  } catch (const cp::Interrupted& e) {
    refuse("crushprobe: {}; rerun the same command to resume\n", e.what());
    return 128 + e.signal;
  } catch (const std::exception& e) {
    refuse("crushprobe: internal error: {}\n", e.what());
    return 1;
  }
}
