// Probe campaigns (issue 5): initial states x studies x probe directions x models, read from a TOML file
// (probes/campaigns/*.toml), expanded to a flat list of tasks with stable keys, run concurrently (OpenMP
// threads within a process, tasks k -> rank k mod size across MPI ranks; every probe single-threaded, so
// results do not depend on either), one atomic result file per task (a killed campaign resumes where it
// stopped), gathered into one table per state and study with the decomposition columns (eqs 13, 15, 16).
#pragma once
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "probes/methods.hpp"
#include "probes/paths.hpp"
#include "solver/io/results_table.hpp"
#include "solver/specimen.hpp"

namespace cp {

// Preparation of a state that has no checkpoint yet: a generated specimen of `grains` confined by the campaign's
// [confinement] (solver/specimen.hpp confine(), with the campaign's [material] and [solver]), then optionally a
// radial path at eta = q/p to an I_G level or a mean stress (paper §5, Table 4), crushing with [crushing].
struct StatePreparation {
  size_t grains = 300;
  uint64_t seed = 7;
  bool radial = false;   // a radial path follows the confinement
  RadialPathSpec path;   // keys eta, p_stop, ig_stop, dp_fraction
};

struct CampaignState {
  std::string name;
  std::string checkpoint;        // absolute (resolved against the campaign file's folder)
  bool prepare = false;          // a preparation is given: used only when the checkpoint is missing
  StatePreparation preparation;
};

struct CampaignStudy {
  std::string name;         // e.g. "damping0.6_split14": stable, file-name safe
  double damping = -1;      // < 0: the state's own
  std::string split;        // empty: [crushing].split
};

// Models of one direction: the parallel probes (eqs 12-16), the load-unload probes (§3.2) and the
// pure-crushing run (§4.3; its task also runs the reference probe to know which grains broke).
enum class TaskModel { Reference, NonCrushable, Elastic, LoadUnloadReference, LoadUnloadNonCrushable, PureCrushing };
const char* to_string(TaskModel m);      // "reference", "noncrushable", "elastic", "load_unload_reference", ...
const char* short_tag(TaskModel m);      // "ref", "ep", "e", "lu_ref", "lu_ep", "pure"

struct CampaignTask {
  std::string key;          // "<state>/<study>/a<NN>/<tag>"
  size_t state = 0, study = 0;
  int direction = 0;
  double alpha_deg = 0;
  TaskModel model = TaskModel::Reference;
  std::string file_stem() const;  // key with '/' -> "__"
};

// A campaign as data (app/campaign_file.cpp reads it from a campaign file).
struct Campaign {
  std::string source;       // the campaign file
  std::string name = "campaign";
  std::string output;       // absolute
  int threads = 1;
  std::vector<CampaignState> states;
  std::vector<CampaignStudy> studies;
  ProbeSpec probe;
  int directions = 8;
  double first_deg = 0;
  std::vector<TaskModel> models;
  CrushingSpec crushing;
  // What prepared states are made of and with.
  Material material;
  WallMaterial walls;
  SolverParams solver;
  ConfinementSpec confinement;
  // Opens a state's checkpoint for the probes (the state handover of the campaign file: app/handover.hpp);
  // empty: the checkpoint as it is.
  std::function<Simulation(const std::string& checkpoint)> open_state;
  std::string settings;     // the file's settings over its states' own, recorded in every table ("" if none)
  std::vector<CampaignTask> tasks() const;  // state-major, then study, direction, model: stable order
  std::string result_path(const CampaignTask& t) const;  // output/results/<stem>.csv
};

// One task's numbers, as written to its file ("name,value" lines, %.17g, then "end,<count>").
struct TaskResult {
  std::string key;
  std::vector<std::pair<std::string, double>> values;
  double get(const std::string& name) const;  // throws InputError when absent
};
TaskResult run_task(const Campaign& c, const CampaignTask& t, const Simulation& state);
void write_task_result(const std::string& path, const TaskResult& r);
// nullopt when the file is missing, truncated, for another key or otherwise unparseable.
std::optional<TaskResult> read_task_result(const std::string& path, const std::string& key);

// Makes the missing checkpoints that have a preparation block (call on one rank only, before run).
void prepare_states(const Campaign& c);

struct CampaignRunOptions {
  int threads = 0;        // 0: the campaign's
  int rank = 0, size = 1; // task k runs on rank k mod size
  long max_tasks = -1;    // >= 0: stop after computing this many tasks on this rank (tests, partial runs)
  bool progress = true;   // probes done / total and ETA on stderr
};
struct CampaignRunStats {
  size_t total = 0;       // tasks of this rank
  size_t skipped = 0;     // already done (complete result file)
  size_t computed = 0;
  size_t remaining = 0;   // left undone (max_tasks)
};
CampaignRunStats run_campaign(const Campaign& c, const CampaignRunOptions& o);

// Reads every task file and writes output/tables/<state>__<study>.csv/.h5 (one row per direction).
// Returns the number of tables; throws InputError when a task file is missing or incomplete.
size_t gather_campaign(const Campaign& c);
ResultsTable campaign_table(const Campaign& c, size_t state, size_t study);

}  // namespace cp
