#include <chrono>
#include <fmt/core.h>
#include "solver/specimen.hpp"
using namespace cp;
int main(int argc, char** argv) {
  Simulation sim;
  SpecimenSpec spec; spec.n_grains = argc > 1 ? std::stoul(argv[1]) : 4389;
  generate_specimen(sim, spec);
  sim.prm.threads = argc > 2 ? std::stoi(argv[2]) : 1;
  sim.init();
  fmt::print("N={} L={} dt={}\n", sim.p.size(), sim.length(0), sim.dt);
  auto st = isotropic_stage(1e6, 0.0, 400000); st.max_rate = argc>3? std::stod(argv[3]):200;
  st.check_interval = 2000;
  auto t0 = std::chrono::steady_clock::now();
  auto r = sim.run_stage(st, [&](const Simulation& s, const State& m) {
    double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    fmt::print("step {} s=({:.3g},{:.3g},{:.3g}) n={:.4f} Z={:.2f} ufr={:.2e} nb={} rb={} {:.2e} p-steps/s\n", m.step, m.stress[0], m.stress[1], m.stress[2], m.porosity, m.coordination, m.ufr, s.neighbour_pairs(), s.rebuilds(), m.step * (double)s.p.size() / el);
  });
  fmt::print("{} {}\n", r.steps, r.reason);
}
