// Time steps of a confined tiny/small specimen (particle-steps per second as a counter), 1 and 2 threads.
// The whole-specimen benchmark with LAMMPS side by side is bench/lammps_compare.sh; `crushprobe bench` too.
#include <benchmark/benchmark.h>

#include "tests/test_util.hpp"

static void BM_Step(benchmark::State& state) {
  static cp::Simulation base = cp::testing::confined_specimen(2000, 3e6, 5);
  cp::Simulation s = base;
  s.set_threads((int)state.range(0));
  s.control[0].mode = s.control[1].mode = s.control[2].mode = cp::AxisControl::Mode::Stress;
  for (auto& c : s.control) c.target = 3e6;
  for (auto _ : state) s.step();
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(double(state.iterations()) * s.p.size(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Step)->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK_MAIN();
