// crushprobe: a DEM laboratory for the incremental response of crushable granular soils
// (Ciantia, Arroyo, Calvetti & Gens, IJNAG 2016). Subcommands: run, default-config, bench.
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <iostream>

#include "app/jobs.hpp"

int main(int argc, char** argv) {
  CLI::App app{"crushprobe: incremental stress-strain response of crushable granular soils by DEM"};
  app.require_subcommand(1);

  std::string file;
  int threads = 0;
  std::string output;
  auto* run = app.add_subcommand("run", "run the job described by a TOML file (no file: the embedded default)");
  run->add_option("file", file, "job file (.toml)");
  run->add_option("-t,--threads", threads, "override [job].threads");
  run->add_option("-o,--output", output, "override [job].output");

  auto* defcfg = app.add_subcommand("default-config", "print the embedded default job file");

  std::string preset = "mid", thr = "1,2", ckpt;
  double pressure = 3e6;
  uint64_t steps = 3000;
  auto* bench = app.add_subcommand("bench", "particle-steps per second on a packed specimen, 1 and 2 threads");
  bench->add_option("--preset", preset, "tiny | small | mid | large");
  bench->add_option("--pressure", pressure, "confinement [Pa]");
  bench->add_option("--steps", steps, "timed steps per thread count");
  bench->add_option("--threads", thr, "comma-separated thread counts");
  bench->add_option("--checkpoint", ckpt, "use this packed specimen instead of preparing one");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    if (defcfg->parsed()) {
      std::cout << cp::default_config_text();
      return 0;
    }
    if (bench->parsed()) return cp::run_bench(preset, pressure, steps, thr, ckpt);
    cp::JobConfig c = file.empty() ? cp::parse_config(cp::default_config_text(), "<embedded default>") : cp::load_config(file);
    if (threads > 0) c.threads = c.solver.threads = threads;
    if (!output.empty()) c.output = output;
    return cp::run_job(c);
  } catch (const cp::InputError& e) {
    fmt::print(stderr, "crushprobe: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "crushprobe: internal error: {}\n", e.what());
    return 1;
  }
}
