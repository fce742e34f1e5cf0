// crushprobe_lammps_compare: the crushprobe half of bench/lammps_compare.sh. Packs a 4913-grain specimen to
// ~3 MPa (density-scaled for speed), writes it as a LAMMPS data file (real masses), then times crushprobe on
// it with static walls, no damping, dt = 2e-8 s, the given skin and steps, on 1 and 2 threads.
// Usage: crushprobe_lammps_compare <data file> <steps> <skin> [threads[:isa]...] (default 1 2; "pack": none);
// prints "crushprobe <threads> <particle-steps/s>" (wall clock) and, on stderr, the CPU-time rate as well.
// The packing is also kept as <data file>.h5 (a bit-exact checkpoint): a later call with the same data file
// times the same grains without packing again (the script's interleaved repetitions).
#include <chrono>
#include <ctime>
#include <vector>
#include <cstdio>
#include <string>

#include <filesystem>

#include "solver/io/checkpoint.hpp"
#include "solver/io/lammps_io.hpp"
#include "solver/specimen.hpp"

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s <data file> <steps> <skin>\n", argv[0]);
    return 2;
  }
  const std::string data = argv[1];
  const long steps = std::stol(argv[2]);
  const double skin = std::stod(argv[3]);
  const std::string ck = data + ".h5";
  cp::Simulation s;
  if (std::filesystem::exists(ck)) {
    cp::read_checkpoint(s, ck);
    s.init();
  } else {
    cp::SpecimenSpec spec;
    spec.n_grains = 4913;
    spec.seed = 4913;
    cp::SolverParams prm;
    prm.density_scale = 1e4;  // quick packing: masses x 1e4, dt x 100
    s = cp::generated_specimen(spec, {}, {}, prm);
    cp::compact(s, cp::packing_spec(3e6, 0.35, 20000, 5e-2, 0.05), 100);
    const cp::State st = s.measure();
    std::printf("packing %zu grains, p = %.3g MPa, %llu contacts, porosity %.3f\n", s.p.size(), st.mean_stress() / 1e6,
                (unsigned long long)st.contacts, st.porosity);
    for (auto& v : s.p.v) v.setZero();
    for (auto& w : s.p.w) w.setZero();
    s.prm.density_scale = 1.0;
    s.prm.damping = 0.0;
    s.prm.skin = skin;
    s.dt = 2e-8;
    s.init();
    cp::write_lammps_data(s, data);
    cp::write_checkpoint(s, ck, {{"command", "crushprobe_lammps_compare " + data}});
  }
  // Each run: "<threads>" (the CPU's fastest pair kernel) or "<threads>:<isa>" (baseline, avx2, avx512).
  struct Run { int threads; std::string isa; };
  std::vector<Run> tlist;
  for (int a = 4; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "pack") return 0;
    const size_t colon = arg.find(':');
    tlist.push_back({std::stoi(arg.substr(0, colon)), colon == std::string::npos ? "" : arg.substr(colon + 1)});
  }
  if (tlist.empty()) tlist = {{1, ""}, {2, ""}};
  auto cpu_now = [] {
    timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
  };
  for (const Run& run : tlist) {
    const int threads = run.threads;
    cp::Simulation t = s;
    t.set_threads(threads);
    std::string label = "crushprobe";
    if (!run.isa.empty()) {
      const cp::KernelIsa isa = run.isa == "avx512" ? cp::KernelIsa::Avx512
                                : run.isa == "avx2" ? cp::KernelIsa::Avx2 : cp::KernelIsa::Baseline;
      if (!cp::kernel_isa_supported(isa)) continue;
      t.set_kernel_isa(isa);
      label += "_" + std::string(cp::to_string(isa));
    }
    t.step();  // neighbour build outside the timing, as LAMMPS setup
    const uint64_t rb0 = t.rebuilds();
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpu_now();
    for (long k = 0; k < steps; ++k) t.step();
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = cpu_now() - c0;
    std::printf("%s %d %.4g\n", label.c_str(), threads, double(t.p.size()) * steps / sec);
    std::fprintf(stderr, "%s %d threads (%s kernel): %llu neighbour rebuilds in %ld steps, %zu pairs; %.4g particle-steps per CPU-second\n",
                 label.c_str(), threads, cp::to_string(t.kernel_isa()), (unsigned long long)(t.rebuilds() - rb0), steps, t.neighbour_pairs(), double(t.p.size()) * steps / cpu);
  }
  return 0;
}
