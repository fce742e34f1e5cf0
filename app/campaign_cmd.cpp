// `crushprobe campaign FILE.toml [--threads N] [--max-tasks K] [--no-gather] [--schedule dynamic|static]
// [--retry-faulted] [--gather-only]`, also
// under `mpirun -np R crushprobe campaign FILE.toml --threads N`: rank 0 hands out the unfinished tasks, longest
// first, to the N worker threads of every rank as they ask (probes/campaign.hpp TaskDispatcher); finished tasks
// (complete result files) are skipped, so a stopped campaign resumes by running the same command. Rank 0
// prepares missing states, prints the progress line and gathers the tables.
//
// Errors (issue 15): every phase (reading the file, preparing states, opening them, the tasks, the tables) ends
// with an agreement of all ranks: when any failed, the lowest failing rank prints its one line and every rank
// finalizes MPI and exits with that rank's code (2 bad input, 3 a run-time fault, 128 + signal, 1 internal) — no
// MPI_Abort. Open MPI's mpirun then reports on its own that a process exited non-zero, in a framed banner after
// the line, unless it runs with -q (`mpirun -q`, or OMPI_MCA_orte_execute_quiet=1): the program cannot silence it.
#include "app/output_folder.hpp"
#include <fmt/core.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "app/campaign_file.hpp"
#include "app/jobs.hpp"
#include "solver/guards.hpp"
#ifdef CRUSHPROBE_HAVE_MPI
#include <mpi.h>
#endif

namespace cp {

namespace {

// The outcome of a phase on this rank: 0, or an exit code and its one line.
struct Outcome {
  int code = 0;
  std::string line;
};

template <class F> Outcome attempt(F&& f) {
  try {
    f();
    return {};
  } catch (const InputError& e) {
    return {2, fmt::format("crushprobe: error: {}", e.what())};
  } catch (const RunFault& e) {
    return {3, fmt::format("crushprobe: run stopped: {}", e.what())};
  } catch (const Interrupted& e) {
    return {128 + e.signal, fmt::format("crushprobe: {}; rerun the same command to resume", e.what())};
  } catch (const std::exception& e) {
    return {1, fmt::format("crushprobe: internal error: {}", e.what())};
  }
}

#ifdef CRUSHPROBE_HAVE_MPI
constexpr int kTagAsk = 1101, kTagAnswer = 1102;

// Completes a non-blocking collective while sleeping between tests: a rank that waits (for rank 0 preparing
// states, for the others' last tasks) leaves its core to the ranks that work (a blocking MPI call spins).
void wait_gently(MPI_Request& req) {
  for (int done = 0;;) {
    MPI_Test(&req, &done, MPI_STATUS_IGNORE);
    if (done) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}
#endif

}  // namespace

int gather_campaign_command(const std::string& file) {
  std::vector<std::string> warnings;
  const Campaign c = load_campaign(file, &warnings);
  for (const std::string& w : warnings) fmt::print(stderr, "crushprobe: warning: {}\n", w);
  bool all_states = true;
  for (const CampaignState& s : c.states) all_states = all_states && std::filesystem::exists(s.checkpoint);
  if (all_states) write_states_table(c);
  std::vector<std::string> missing;
  for (size_t s = 0; s < c.states.size(); ++s)
    for (size_t u = 0; u < c.studies.size(); ++u)
      if (!study_complete(c, s, u)) missing.push_back(c.states[s].name + "__" + c.studies[u].name);
  const size_t n = gather_campaign(c, true);
  fmt::print("wrote {} table(s){} under {}/tables{}\n", n, n ? " and their campaign_summary" : "", c.output,
             all_states ? " (and states.csv)" : "");
  if (!missing.empty()) {
    std::string list;
    for (const std::string& m : missing) list += (list.empty() ? "" : ", ") + m;
    fmt::print("{} not complete yet: {}\n", missing.size(), list);
  }
  const ResultsTable f = faulted_tasks(c);
  if (!f.names.empty()) fmt::print("{} task(s) faulted: {}/tables/faulted_tasks.csv\n", f.rows(), c.output);
  return 0;
}

int run_campaign_command(const std::string& file, int threads, long max_tasks, bool gather, const std::string& schedule, bool retry_faulted) {
  int rank = 0, size = 1;
#ifdef CRUSHPROBE_HAVE_MPI
  int provided = 0, argc = 0;
  char** argv = nullptr;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
#endif
  // Every rank calls agree() after each phase, with its own outcome; it returns the exit code all ranks take.
  auto agree = [&](const Outcome& mine) -> int {
#ifdef CRUSHPROBE_HAVE_MPI
    if (size > 1) {
      int key = mine.code ? rank : size, first = size;
      MPI_Request req;
      MPI_Iallreduce(&key, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD, &req);
      wait_gently(req);
      if (first == size) return 0;
      int code = mine.code;
      MPI_Ibcast(&code, 1, MPI_INT, first, MPI_COMM_WORLD, &req);
      wait_gently(req);
      if (rank == first) fmt::print(stderr, "{}\n", mine.line);
      return code;
    }
#endif
    if (mine.code) fmt::print(stderr, "{}\n", mine.line);
    return mine.code;
  };
  auto finish = [&](int rc) {
#ifdef CRUSHPROBE_HAVE_MPI
    MPI_Finalize();
#endif
    return rc;
  };

  // The file is read by every rank alike: a bad one is refused by all, in one line (rank 0's).
  Campaign c;
  std::vector<std::string> warnings;
  int rc = agree(attempt([&] {
    if (schedule != "dynamic" && schedule != "static")
      throw InputError("--schedule: must be dynamic or static (got '" + schedule + "')");
    c = load_campaign(file, &warnings);
    c.command = command_line();  // recorded in the checkpoints of prepared states
  }));
  if (rc) return finish(rc);
  if (rank == 0)
    for (const std::string& w : warnings) fmt::print(stderr, "crushprobe: warning: {}\n", w);

  CampaignRunOptions o;
  o.threads = threads > 0 ? threads : c.threads;
  c.threads = o.threads;  // --threads also sets the threads of a state's preparation (one simulation per chain)
  o.max_tasks = max_tasks;
  o.rank = rank;
  o.size = size;
  o.schedule = schedule == "static" ? Schedule::Static : Schedule::Dynamic;
  o.progress = rank == 0;
  o.report = rank == 0;
  o.retry_faulted = retry_faulted;

  if ((rc = agree(attempt([&] {
         // before any task is handed out: a temporary of a dead process is a killed run's (issue 15)
         if (rank == 0)
           if (const int n = remove_dead_temporaries(c.output))
             fmt::print(stderr, "[campaign] removed {} temporaries of a killed run\n", n);
       }))))
    return finish(rc);
  // Every rank prepares its share of the missing states (whole chains of continued paths), then rank 0 tabulates them.
  if ((rc = agree(attempt([&] { prepare_states(c, rank, size); })))) return finish(rc);
  CampaignRun run;
  if ((rc = agree(attempt([&] { run = prepare_campaign_run(c, o); })))) return finish(rc);
  // The states as Table 4, once they are known to open (a refused campaign writes nothing).
  if ((rc = agree(attempt([&] {
         if (rank == 0) write_states_table(c);
       }))))
    return finish(rc);

  CampaignTransport tr;
#ifdef CRUSHPROBE_HAVE_MPI
  if (size > 1) {
    // Rank 0 learns how many workers will ask.
    std::vector<int> per(size, 0);
    int mine = o.threads;
    MPI_Request req;
    MPI_Iallgather(&mine, 1, MPI_INT, per.data(), 1, MPI_INT, MPI_COMM_WORLD, &req);
    wait_gently(req);
    for (int r = 1; r < size; ++r) tr.remote_workers += per[r];
    // A report travels as 6 doubles (rank, task, seconds, outcome, stop, faulted): task indices stay far below 2^53.
    tr.poll = [](TaskReport& r) {
      int flag = 0;
      MPI_Status s;
      MPI_Iprobe(MPI_ANY_SOURCE, kTagAsk, MPI_COMM_WORLD, &flag, &s);
      if (!flag) return false;
      double b[6];
      MPI_Recv(b, 6, MPI_DOUBLE, s.MPI_SOURCE, kTagAsk, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      r.rank = s.MPI_SOURCE;
      r.task = (long)b[1];
      r.seconds = b[2];
      r.outcome = (int)b[3];
      r.stop = b[4] != 0;
      r.faulted = b[5] != 0;
      return true;
    };
    tr.answer = [](int to, long task) { MPI_Send(&task, 1, MPI_LONG, to, kTagAnswer, MPI_COMM_WORLD); };
    tr.ask = [](const TaskReport& r) {
      const double b[6] = {(double)r.rank, (double)r.task, r.seconds, (double)r.outcome, r.stop ? 1.0 : 0.0, r.faulted ? 1.0 : 0.0};
      MPI_Send(b, 6, MPI_DOUBLE, 0, kTagAsk, MPI_COMM_WORLD);
      long task = -1;
      MPI_Request req;
      MPI_Irecv(&task, 1, MPI_LONG, 0, kTagAnswer, MPI_COMM_WORLD, &req);
      wait_gently(req);
      return task;
    };
    o.transport = &tr;
  }
#endif
  CampaignRunStats st;
  const Outcome ran = attempt([&] { st = execute_campaign_run(c, run, o); });
  // Each rank's own account (the rank-to-rank balance: issue 11), before the agreement prints an error.
  fmt::print(stderr, "[campaign rank {}] {} task(s) computed, busy {:.1f} s, finished at {:.1f} s\n", rank, st.computed, st.busy_s,
             st.finish_s);
  if ((rc = agree(ran))) return finish(rc);
  rc = agree(attempt([&] {
    if (rank != 0) return;
    fmt::print(stderr, "[campaign] {} tasks: {} computed in this run, {} already done, {} left\n", st.total,
               st.total - st.skipped - st.remaining, st.skipped, st.remaining);
    if (!gather) return;
    size_t missing = 0;
    for (const CampaignTask& t : run.tasks) missing += !read_task_result(c.result_path(t), t.key);
    if (missing) {
      fmt::print("{} task(s) not done yet: run the same command again to resume\n", missing);
    } else {
      const size_t n = gather_campaign(c);
      fmt::print("wrote {} table(s) and campaign_summary under {}/tables\n", n, c.output);
      const ResultsTable f = faulted_tasks(c);
      if (!f.names.empty())
        fmt::print("{} task(s) faulted (rows NaN, left out of the fits): {}/tables/faulted_tasks.csv\n", f.rows(), c.output);
    }
  }));
  return finish(rc);
}

}  // namespace cp
