// The jobs the crushprobe program runs (one per [job].kind), shared by the CLI subcommands.
#pragma once
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "app/handover.hpp"
#include "app/job_file.hpp"

namespace cp {

// Prints progress lines (stage, step, simulated time, stress error, ETA bound) at most once per second.
struct Progress {
  std::string stage;
  uint64_t max_steps = 0;
  double t_start = 0, last_print = -1;
  uint64_t steps0 = UINT64_MAX;
  void begin(const std::string& name, uint64_t max_steps);
  void report(const Simulation& sim, const State& s, double target_stress);
};

// The loose specimen of `c` (grading, placement, material, walls, solver), initialised, not yet confined.
Simulation generated_specimen(const JobConfig& c);
// The settings of `c` over a state read from a checkpoint (app/handover.hpp).
FileSettings file_settings(const JobConfig& c);
// Generate the specimen of `c` and confine it isotropically, or read c.checkpoint and hand it over (the applied
// settings, "; "-separated, in *handover); returns the simulation.
Simulation prepare_specimen(const JobConfig& c, class HistoryWriter* hist, std::string* handover = nullptr);

// Runs a job into c.output (locked, with a run.json manifest, app/output_folder.hpp). Exit codes: 0, 3 (a run-time
// fault: a blow-up, or a path stopped by an avalanche), 128 + signal (interrupted; resumable). resume: continue
// the run in c.output from its last completed phase.
// Every error after the run log has opened is reported (report_error) while the log still copies stderr, and
// returned as its exit code: the log's last line is the run's last line.
int run_job(const JobConfig& c, bool resume = false);
// The one line main() prints for an error that ends a command, and its exit code: InputError 2 ("crushprobe:
// error: ..."), RunFault 3, Interrupted 128 + signal, anything else 1 ("crushprobe: internal error: ...").
int report_error(const std::exception& e);
// The Table-2 row label: the preset, or for a job started from a checkpoint the preset whose N0 it has.
std::string specimen_label(const JobConfig& c, uint64_t n0);
int run_calibrate(const JobConfig& c);
// schedule: "dynamic" (longest first, to whichever worker asks) or "static" (task k on rank k mod ranks).
int run_campaign_command(const std::string& file, int threads, long max_tasks, bool gather, const std::string& schedule = "dynamic",
                         bool retry_faulted = false);
// crushprobe campaign FILE --gather-only: no preparation, no task; the tables of the complete states x studies, their
// summary and (when every state's checkpoint exists) the states table. Exit 2 on a bad file.
int gather_campaign_command(const std::string& file);
// gsd_dir (not empty): each checkpoint's grading as gsd_dir/gsd_<checkpoint stem> (probes/paths.hpp write_gsd), e.g. for
// states written before the paths wrote their gradings.
int run_table2(const std::vector<std::string>& checkpoints, const std::string& gsd_dir = "");
// Proximity spectrum of a checkpoint: <stem>.csv/.h5/.png (default stem: proximity_<name> beside it); with
// split patterns, also their static branching (<stem>_split_test.csv, probes/paths.hpp write_split_branching).
// split_test entries: "<pattern>" or "<pattern>:<fragment_inset>", e.g. 57:0.01.
int run_proximity(const std::string& checkpoint, const std::string& stem, const std::vector<std::string>& split_test = {},
                  size_t grains = 100, uint64_t hold_steps = 0);
bool plot_figure(const std::string& script, const std::vector<std::string>& args);
// profile: after each timed run, the same steps again with the phase timers (StepProfile) printed.
// oedometer: from the checkpoint, the oedometric path with crushing instead of an isotropic hold.
// halo: Simulation::Halo of the 2+ thread runs ("auto", "shared", "frames").
int run_bench(const std::string& preset, double pressure, uint64_t steps, const std::string& threads,
              const std::string& checkpoint, bool profile = false, bool oedometer = false, double skin = -1,
              const std::string& halo = "auto");

}  // namespace cp
