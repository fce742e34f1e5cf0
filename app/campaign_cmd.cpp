// `crushprobe campaign FILE.toml [--threads N] [--max-tasks K] [--no-gather]`, also under
// `mpirun -np R crushprobe campaign FILE.toml --threads N`: task k runs on rank k mod R, on N OpenMP threads;
// finished tasks (complete result files) are skipped, so a stopped campaign resumes by running the same
// command. Rank 0 prepares missing states and gathers the tables.
#include <fmt/core.h>

#include "app/jobs.hpp"
#include "app/campaign_file.hpp"
#ifdef CRUSHPROBE_HAVE_MPI
#include <mpi.h>
#endif

namespace cp {

int run_campaign_command(const std::string& file, int threads, long max_tasks, bool gather) {
  // The file is read before MPI starts: every rank reads the same file, so a bad one stops each rank alike with
  // its one-line error (InputError, exit 2), with no abort of the others.
  const Campaign c = load_campaign(file);
  int rank = 0, size = 1;
#ifdef CRUSHPROBE_HAVE_MPI
  int provided = 0, argc = 0;
  char** argv = nullptr;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  auto barrier = [] { MPI_Barrier(MPI_COMM_WORLD); };
  auto finish = [size](int rc) {
    if (rc != 0 && size > 1) MPI_Abort(MPI_COMM_WORLD, rc);  // the other ranks may wait at a barrier
    MPI_Finalize();
    return rc;
  };
#else
  auto barrier = [] {};
  auto finish = [](int rc) { return rc; };
#endif
  CampaignRunOptions o;
  o.threads = threads;
  o.max_tasks = max_tasks;
  o.rank = rank;
  o.size = size;
  try {
    if (rank == 0) prepare_states(c);
    barrier();
    const CampaignRunStats st = run_campaign(c, o);
    fmt::print(stderr, "[campaign rank {}] {} tasks: {} computed, {} already done, {} left\n", rank, st.total, st.computed,
               st.skipped, st.remaining);
    barrier();
    if (rank == 0 && gather) {
      size_t missing = 0;
      for (const CampaignTask& t : c.tasks()) missing += !read_task_result(c.result_path(t), t.key);
      if (missing) {
        fmt::print("{} task(s) not done yet: run the same command again to resume\n", missing);
      } else {
        const size_t n = gather_campaign(c);
        fmt::print("wrote {} table(s) under {}/tables\n", n, c.output);
      }
    }
  } catch (const InputError& e) {
    fmt::print(stderr, "crushprobe: error: {}\n", e.what());
    return finish(2);
  } catch (const std::exception& e) {
    fmt::print(stderr, "crushprobe: internal error: {}\n", e.what());
    return finish(1);
  }
  return finish(0);
}

}  // namespace cp
