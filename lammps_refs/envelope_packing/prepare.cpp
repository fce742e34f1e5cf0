// crushprobe_envelope_packing_prepare <dir>: the shared state of the uncrushable probe and envelope run in both
// codes (verification/lammps_envelope.hpp): 500 grains of the Fontainebleau-like grading, compacted by
// crushprobe's servo to 1 MPa without friction (Cundall damping 0.6, masses x 1e4 for speed), then at rest with
// real masses: a dense packing in equilibrium without tangential forces, so that it is in equilibrium in either
// code with zero contact histories (a data file carries none) and friction switched on. Writes
// <dir>/packing.data (LAMMPS data file, per-atom densities, box = walls) and <dir>/vars.lmp (variables).
#include <cstdio>
#include <string>

#include "solver/io/lammps_io.hpp"
#include "solver/specimen.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s <dir>\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  constexpr double kPressure = 1e6, kMu = 0.35;
  cp::SpecimenSpec spec;
  spec.n_grains = 500;
  spec.seed = 500;
  cp::Material grains;
  grains.mu = kMu;
  cp::SolverParams prm;
  prm.density_scale = 1e4;
  cp::Simulation s = cp::generated_specimen(spec, grains, {}, prm);
  const cp::StageResult r = cp::compact(s, cp::packing_spec(kPressure, 0.0, 80000, 1e-4, 1e-3), 100);
  for (auto& v : s.p.v) v.setZero();
  for (auto& w : s.p.w) w.setZero();
  s.import_pair_histories({});
  for (auto& ws : s.wall_shear) std::fill(ws.begin(), ws.end(), cp::Vec3::Zero());
  s.prm.density_scale = 1.0;
  s.dt = 0;
  s.wall_vel.fill(0);
  s.init();
  cp::write_lammps_data(s, dir + "/packing.data");
  s.compute_forces();
  const cp::State st = s.measure();
  const auto wp = s.wall_params(0);
  const cp::Material& m = s.materials[0];
  FILE* f = std::fopen((dir + "/vars.lmp").c_str(), "w");
  if (!f) return 1;
  std::fprintf(f, "# envelope_packing: written by crushprobe_envelope_packing_prepare (lammps_refs/envelope_packing/prepare.cpp)\n");
  std::fprintf(f, "# prepared (%s after %llu steps): %zu grains, stresses %.6g %.6g %.6g Pa, porosity %.6g, coordination %.6g, ufr %.3g\n",
               r.reason.c_str(), (unsigned long long)r.steps, s.p.size(), st.stress[0], st.stress[1], st.stress[2], st.porosity,
               st.coordination, st.ufr);
  std::fprintf(f, "variable dt equal %.17g\nvariable skin equal %.17g\nvariable E equal %.17g\nvariable nu equal %.17g\n"
               "variable mu equal %.17g\nvariable knw equal %.17g\nvariable ktw equal %.17g\nvariable G equal %.17g\n"
               "variable rho equal %.17g\nvariable p0 equal %.17g\n",
               s.dt, s.skin(), m.E(), m.nu, m.mu, 4.0 / 3.0 * wp.Estar, 8.0 * wp.Gstar, m.G, m.density, kPressure);
  std::fclose(f);
  std::printf("%zu grains, p = %.6g Pa, porosity %.4f, Z %.3f, ufr %.2g, dt %.4g s (%s)\n", s.p.size(), st.mean_stress(),
              st.porosity, st.coordination, st.ufr, s.dt, r.reason.c_str());
  return 0;
}
