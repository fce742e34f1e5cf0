// crushprobe_campaign: runs a probe campaign file (probes/campaigns/*.toml).
//   crushprobe_campaign CAMPAIGN.toml [--threads N] [--max-tasks K] [--no-gather]
//   mpirun -np R crushprobe_campaign CAMPAIGN.toml --threads N
// Task k runs on rank k mod R, on N OpenMP threads; finished tasks (complete result files) are skipped, so a
// stopped campaign resumes by running the same command. Rank 0 prepares missing states and gathers the tables.
#include <fmt/core.h>

#include <cstdlib>
#include <cstring>
#include <string>

#include "probes/campaign.hpp"
#ifdef CRUSHPROBE_HAVE_MPI
#include <mpi.h>
#endif

namespace {
int usage() {
  fmt::print(stderr, "usage: crushprobe_campaign CAMPAIGN.toml [--threads N] [--max-tasks K] [--no-gather]\n");
  return 2;
}
}  // namespace

int main(int argc, char** argv) {
  int rank = 0, size = 1;
#ifdef CRUSHPROBE_HAVE_MPI
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  auto barrier = [] { MPI_Barrier(MPI_COMM_WORLD); };
  auto finish = [](int rc) {
    if (rc != 0) MPI_Abort(MPI_COMM_WORLD, rc);
    MPI_Finalize();
    return rc;
  };
#else
  auto barrier = [] {};
  auto finish = [](int rc) { return rc; };
#endif
  std::string file;
  cp::CampaignRunOptions o;
  bool gather = true;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if ((a == "--threads" || a == "--max-tasks") && k + 1 < argc) {
      char* end = nullptr;
      const long v = std::strtol(argv[++k], &end, 10);
      if (*end || v < 0) return finish(usage());
      if (a == "--threads") o.threads = (int)v;
      else o.max_tasks = v;
    } else if (a == "--no-gather") {
      gather = false;
    } else if (file.empty() && a[0] != '-') {
      file = a;
    } else {
      return finish(usage());
    }
  }
  if (file.empty()) return finish(usage());
  o.rank = rank;
  o.size = size;
  try {
    const cp::Campaign c = cp::load_campaign(file);
    if (rank == 0) cp::prepare_states(c);
    barrier();
    const cp::CampaignRunStats st = cp::run_campaign(c, o);
    fmt::print(stderr, "[campaign rank {}] {} tasks: {} computed, {} already done, {} left\n", rank, st.total,
               st.computed, st.skipped, st.remaining);
    barrier();
    if (rank == 0 && gather) {
      size_t missing = 0;
      for (const cp::CampaignTask& t : c.tasks()) missing += !cp::read_task_result(c.result_path(t), t.key);
      if (missing) {
        fmt::print("{} task(s) not done yet: run the same command again to resume\n", missing);
      } else {
        const size_t n = cp::gather_campaign(c);
        fmt::print("wrote {} table(s) under {}/tables\n", n, c.output);
      }
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return finish(1);
  }
  return finish(0);
}
