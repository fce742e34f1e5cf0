// Probe campaigns (issue 5): initial states x studies x probe directions x models, read from a TOML file
// (probes/campaigns/*.toml), expanded to a flat list of tasks with stable keys, run concurrently (worker threads
// within a process, MPI ranks across processes; every probe single-threaded, so results do not depend on
// either), one atomic result file per task (a killed campaign resumes where it stopped), gathered into one table
// per state and study with the decomposition columns (eqs 13, 15, 16) and a campaign summary of fits and flow
// directions. Tasks are handed out dynamically (issue 11): one dispatcher (rank 0) gives the next unfinished
// task, longest first by an estimate of its cost, to whichever worker of whichever rank asks; the measured
// durations are kept in <output>/task_durations.csv and order the tasks of a resumed campaign.
#pragma once
#include <chrono>
#include <functional>
#include <map>
#include <mutex>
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
// With `from`, the state is a later point of an earlier state's radial path (paper §5: the three I_G levels of
// Table 4 lie on one path per eta): its path goes on from that state's checkpoint, and its grains, seed and eta are
// that state's.
struct StatePreparation {
  size_t grains = 300;
  uint64_t seed = 7;
  bool radial = false;   // a radial path follows the confinement
  RadialPathSpec path;   // keys eta, p_stop, ig_stop, dp_fraction
  std::string from;      // name of the earlier state whose path this one continues ("" : from the confinement)
  long from_index = -1;  // its index in Campaign::states (resolved by the file reader)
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
enum class TaskModel { Reference, NonCrushable, Elastic, LoadUnloadReference, LoadUnloadNonCrushable, PureCrushing, PureCrushingProbed };
const char* to_string(TaskModel m);      // "reference", "noncrushable", "elastic", "load_unload_reference", ...
const char* short_tag(TaskModel m);      // "ref", "ep", "e", "lu_ref", "lu_ep", "pure", "pure_probed"

struct CampaignTask {
  std::string key;          // "<state>/<study>/a<NN>/<tag>" (Rendulic alpha), "<state>/<study>/t<NN>/<tag>" (Lode angle)
  size_t state = 0, study = 0;
  int direction = 0;
  double alpha_deg = 0;
  TaskModel model = TaskModel::Reference;
  std::string file_stem() const;  // key with '/' -> "__"
};

// A campaign as data (app/campaign_file.cpp reads it from a campaign file).
struct Campaign {
  std::string source;       // the campaign file
  std::string command;      // the command line that runs it, recorded in the checkpoints of prepared states
  std::string name = "campaign";
  std::string output;       // absolute
  int threads = 1;
  // A state's preparation writes <checkpoint>.partial.h5 at the first increment of its radial path this many seconds
  // after the last one (0: after every increment); a campaign run again goes on from it instead of from the start.
  double prepare_checkpoint_s = 600;
  std::vector<CampaignState> states;
  std::vector<CampaignStudy> studies;
  ProbeSpec probe;
  // "rendulic": directions are alpha in the Rendulic plane (probe.convention); "deviatoric": Lode angles theta of
  // true-triaxial probes at fixed p (probes/deviatoric.hpp), the tables those of a deviatoric envelope.
  std::string plane = "rendulic";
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
  // report: print the settings applied to it (one rank of an MPI run prints them).
  std::function<Simulation(const std::string& checkpoint, bool report)> open_state;
  std::string settings;     // the file's settings over its states' own, recorded in every table ("" if none)
  std::vector<CampaignTask> tasks() const;  // state-major, then study, direction, model: stable order
  std::string result_path(const CampaignTask& t) const;  // output/results/<stem>.csv
};

// One task's numbers, as written to its file ("name,value" lines, %.17g, then "end,<count>").
// A faulted task (its probe stopped with a RunFault: a diagnosed blow-up, escape or collapse) is a result too: its
// file has "faulted,1", "fault_step", "fault_grain" and a "diagnosis,<text>" line; a rerun does not repeat it (the
// same inputs fail the same way) unless asked to (CampaignRunOptions::retry_faulted).
struct TaskResult {
  std::string key;
  std::vector<std::pair<std::string, double>> values;
  std::string diagnosis;  // faulted: the RunFault's message
  bool faulted() const;
  // Throws InputError when absent, except in a faulted task: NaN (the probe has no value; tables show NaN there).
  double get(const std::string& name) const;
  const double* find(const std::string& name) const;  // nullptr when absent
};
TaskResult run_task(const Campaign& c, const CampaignTask& t, const Simulation& state);
void write_task_result(const std::string& path, const TaskResult& r);
// nullopt when the file is missing, truncated, for another key or otherwise unparseable.
std::optional<TaskResult> read_task_result(const std::string& path, const std::string& key);

// Makes the missing checkpoints that have a preparation block, with each prepared state's path table
// (<output>/paths/<state>.csv: every increment from the confinement on, a continued path's rows after its
// predecessor's) and grain size distribution (<output>/paths/gsd_<state>.csv). The states form chains (a state and
// those continuing it); rank r of `ranks` prepares the chains r, r + ranks, ...: every rank calls it, and the
// checkpoints do not depend on how many ranks made them.
void prepare_states(const Campaign& c, int rank = 0, int ranks = 1);
// The initial states as a table (paper Table 4): <output>/tables/states.csv with eta, I_G, p, q, |ds|, grains per
// generation, events, porosity. Reads every state's checkpoint; call on one rank after prepare_states.
void write_states_table(const Campaign& c);

// ------------------------------------------------------------------------------------ task assignment
// A priori relative cost of a task: the probes it runs, weighted by model (measured: a crushing reference probe
// costs more than a non-crushable one, which costs more than an elastic one; a load-unload task is two probes, a
// pure-crushing task a reference probe plus the crushing run; crushing tasks cost more with more fragments per
// split, `fragments` = 14, 57, 0 for delete), times the grains of its state. The weights: campaign.cpp.
double prior_task_cost(TaskModel m, bool crushing, size_t grains, int fragments = 14);
// Estimated cost of every task of `tasks`: with no measured durations, the prior cost; with measured durations
// (seconds, by task key, of finished tasks), the prior cost times the ratio measured / prior of the finished
// tasks of the most specific group that has one: same state, study and model; same state and model; same
// model; all. Then every estimate is in seconds.
std::vector<double> estimate_task_costs(const std::vector<CampaignTask>& tasks, const std::vector<double>& prior,
                                        const std::map<std::string, double>& measured);
// The order tasks are handed out: the indices of `todo`, longest estimate first; equal estimates in canonical
// (task list) order, so every rank and every run computes the same order.
std::vector<size_t> longest_first(const std::vector<double>& estimate, const std::vector<size_t>& todo);
// Measured durations of <output>/task_durations.csv ("key,seconds,rank" lines; the last line of a key wins; a
// torn or malformed line is ignored). Missing file: empty.
std::map<std::string, double> read_task_durations(const std::string& path);

// Dynamic: one queue, longest first, for every worker of every rank. Static: task k on rank k mod ranks, in
// canonical order (the assignment before issue 11; kept for comparisons).
enum class Schedule { Dynamic, Static };

// What a worker tells the dispatcher when it asks for a task: the task it has just finished, if any.
struct TaskReport {
  enum Outcome { Done = 0, Failed = 1, Interrupted = 2 };
  int rank = 0;
  long task = -1;        // index into Campaign::tasks() of the task just finished; -1: none (first request)
  double seconds = 0;    // its duration
  int outcome = Done;    // Failed or Interrupted: no result file; hand out nothing more
  bool faulted = false;  // Done, with a faulted result (TaskResult::faulted): counted, the campaign goes on
  bool stop = false;     // the worker saw a signal: hand out nothing more
};

// Hands out the unfinished tasks (thread-safe). Stops (answers -1) when its queues are empty, after max_tasks
// grants, after a report of a failure, an interruption or a stop, or once a signal was requested in this process.
class TaskDispatcher {
 public:
  TaskDispatcher(std::vector<CampaignTask> tasks, const std::vector<size_t>& order, std::vector<double> estimate, Schedule schedule,
                 int ranks, int workers, size_t done_before, long max_tasks);
  long next(const TaskReport& r);  // records r; the next task for r.rank, or -1: stop
  // Called (under the dispatcher's lock) for every finished task: the duration log.
  std::function<void(const CampaignTask&, double seconds, int rank)> on_done;
  // "tasks 12/48 (6 before), 2 running, 0 failed, elapsed 35 s, ETA 80 s (rank 0: 5, rank 1: 7)"; with faulted tasks
  // in this run "..., 0 failed, 1 faulted, ...".
  // The ETA: the estimates of the tasks not finished, scaled by measured / estimated of the tasks finished in
  // this run, spread over the workers, and no less than the longest remainder of a running task. A running task
  // past its scaled estimate has an unknown remainder: the ETA is then a lower bound, said as "ETA >= 40 s (1
  // running past its estimate, by up to 300 s)" rather than a confident number that reaches 0 while work remains.
  std::string progress_line() const;
  double eta_seconds() const;  // < 0: not known yet (no task finished in this run)
  size_t overrunning() const;  // running tasks past their scaled estimate (the ETA is a lower bound while > 0)
  size_t finished() const;     // in this run
  size_t remaining() const;    // not finished: queued or running
  bool stopped() const;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();

 private:
  struct Eta {
    double seconds = -1;   // < 0: not known yet
    size_t overrun = 0;    // running tasks past their scaled estimate
    double overrun_s = 0;  // the largest time past it
  };
  Eta eta_locked(std::chrono::steady_clock::time_point now) const;
  mutable std::mutex m_;
  std::vector<CampaignTask> tasks_;
  std::vector<double> est_;
  std::vector<std::vector<size_t>> queues_;  // one (dynamic) or one per rank (static), front = back of vector
  std::map<long, std::chrono::steady_clock::time_point> running_;
  std::vector<size_t> per_rank_;
  int workers_;
  size_t before_, total_, granted_ = 0, finished_ = 0, failed_ = 0, faulted_ = 0;
  long max_tasks_;
  bool stop_ = false;
  double measured_s_ = 0, measured_est_ = 0;
};

// The MPI side of a distributed run (app/campaign_cmd.cpp): probes/ has no MPI. Every call is made by the
// thread that called execute_campaign_run (MPI_THREAD_FUNNELED suffices).
struct CampaignTransport {
  // Rank 0: a waiting request of another rank, if any (non-blocking), and the answer to it.
  std::function<bool(TaskReport& r)> poll;
  std::function<void(int rank, long task)> answer;
  // Another rank: send the report to rank 0 and wait for its answer.
  std::function<long(const TaskReport& r)> ask;
  int remote_workers = 0;  // rank 0: the worker threads of all other ranks
};

struct CampaignRunOptions {
  int threads = 0;        // worker threads of this process; 0: the campaign's
  int rank = 0, size = 1;
  Schedule schedule = Schedule::Dynamic;
  long max_tasks = -1;    // >= 0: compute at most this many tasks in this run, all ranks together (tests, partial runs)
  bool progress = true;   // rank 0: a progress line with the ETA on stderr at most every progress_s, at least every quiet_s
  double progress_s = 10, quiet_s = 60;
  bool report = true;     // print the settings applied to the states (one rank of several)
  bool retry_faulted = false;  // compute the faulted tasks again (after a fix); else they count as done
  const CampaignTransport* transport = nullptr;  // required when size > 1
};
struct CampaignRunStats {
  size_t total = 0;       // tasks of the campaign
  size_t skipped = 0;     // already done when the run started (complete result file)
  size_t faulted = 0;     // of this process's computed tasks, those that faulted (recorded, not repeated)
  size_t computed = 0;    // by this process
  size_t remaining = 0;   // rank 0: left undone at the end (max_tasks, a failure, a signal)
  double busy_s = 0;      // this process's workers, summed
  double finish_s = 0;    // when this process's last worker stopped, from the start of execute_campaign_run
};

// A run prepared: the unfinished tasks, the opened states, the order. Reading the result files and opening
// the states is all that can fail on bad input: every rank of an MPI run prepares, and all agree before work.
struct CampaignRun {
  std::vector<CampaignTask> tasks;
  std::vector<size_t> todo;          // unfinished, canonical order
  std::vector<size_t> order;         // the order they are handed out
  std::vector<double> estimate;      // per task
  bool measured = false;             // estimates from measured durations (seconds)
  std::vector<Simulation> states;    // opened where a task needs them
  size_t skipped = 0;
};
CampaignRun prepare_campaign_run(const Campaign& c, const CampaignRunOptions& o);
CampaignRunStats execute_campaign_run(const Campaign& c, CampaignRun& run, const CampaignRunOptions& o);
// Both, in one process (tests, a run without MPI).
CampaignRunStats run_campaign(const Campaign& c, const CampaignRunOptions& o);

// Reads every task file and writes output/tables/<state>__<study>.csv/.h5 (one row per direction; in the deviatoric
// plane the columns of a deviatoric envelope.csv, probes/decomposition.hpp parallel_table()).
// Returns the number of tables; throws InputError when a task file is missing or incomplete.
// Also writes output/tables/campaign_summary.csv/.json/.h5 (campaign_summary()), and, when any task faulted,
// output/tables/faulted_tasks.csv/.json/.h5 (faulted_tasks(): key, step, grain, diagnosis).
// A faulted task's row has NaN for what its probe did not measure and faulted_<tag> = 1; fits and flow directions
// leave it out.
// complete_only: the states x studies whose tasks are all done (the others skipped, not an error), and the summary
// over them: a long campaign's finished states while the rest runs (crushprobe campaign --gather-only).
size_t gather_campaign(const Campaign& c, bool complete_only = false);
// Every task of state s and study u has a complete result file.
bool study_complete(const Campaign& c, size_t state, size_t study);
ResultsTable campaign_table(const Campaign& c, size_t state, size_t study);
// One row per state x study x strain component: the truncated-cosine fit of the component's magnitude over the
// directions and its plastic flow direction (probes/envelope.hpp summary_rows(), as envelope_summary.csv; in the
// deviatoric plane those of the projections, and flow_vol_ratio).
// Components (codes of `component`): total (ref), elastic (e), plastic_uncrushable (ep - e), plastic_crushing
// (ref - ep), plastic (ref - e), plastic_crushing_load_unload (residual lu_ref - lu_ep), pure_crushing (pure),
// pure_crushing_probed (pure_probed),
// each where the campaign has its models; state and study are indices, their names in the attributes.
ResultsTable campaign_summary(const Campaign& c, bool complete_only = false);
// The faulted tasks of the campaign (every task file read; missing ones skipped): state, study, direction index,
// model code (the TaskModel value), fault step and grain (-1: none) and the key and diagnosis as text. Empty: none.
ResultsTable faulted_tasks(const Campaign& c);

}  // namespace cp
