// crushprobe_poly_packing_prepare <dir>: the shared state of the packing references (lammps_refs/*_shear,
// *_free, run by regenerate.sh): 200 grains of the Fontainebleau-like grading, compacted by crushprobe's servo to
// 1 MPa (frictionless, then held with friction 0.35: a dense packing in equilibrium), histories cleared, real
// masses. Velocities: an affine simple shear v_x = gdot (z - z_c) and spins w = (0, gdot/2, 0) plus a random
// part (uniform in +-gdot per component, fixed seed), so that contacts both roll and slide. Writes
// <dir>/packing.data (LAMMPS data file, per-atom densities, box = walls) and <dir>/vars.lmp (the case variables
// as LAMMPS "variable NAME equal NUMBER" lines, included by the cases' inputs and read by crushprobe).
#include <cstdio>
#include <random>
#include <string>

#include "solver/io/lammps_io.hpp"
#include "solver/specimen.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s <dir>\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  constexpr double kMu = 0.35, kPressure = 1e6, kGdot = 100.0;  // shear rate [1/s]
  cp::SpecimenSpec spec;
  spec.n_grains = 200;
  spec.seed = 2021;
  cp::Material grains;
  grains.mu = kMu;
  cp::SolverParams prm;
  prm.density_scale = 1e4;  // quick packing
  cp::Simulation s = cp::generated_specimen(spec, grains, {}, prm);
  cp::ConfinementSpec conf = cp::packing_spec(kPressure, 0.0, 60000, 5e-3, 0.01);
  conf.ramp_steps = 0;  // then held at the pressure with friction until equilibrium (at most 20000 steps)
  conf.hold_ufr = 1e-3;
  conf.stress_tol = 0.01;
  conf.hold_max_steps = 20000;
  cp::confine(s, conf, 100);
  s.import_pair_histories({});
  for (auto& ws : s.wall_shear) std::fill(ws.begin(), ws.end(), cp::Vec3::Zero());
  s.prm.density_scale = 1.0;
  s.prm.damping = 0.0;
  s.dt = 0;
  s.wall_vel.fill(0);
  s.init();  // real masses, dt = 0.2 x Rayleigh time
  const double zc = 0.5 * (s.wall_pos[4] + s.wall_pos[5]);
  std::mt19937_64 g(12012);
  std::uniform_real_distribution<double> u(-kGdot, kGdot);
  for (size_t k = 0; k < s.p.size(); ++k) {
    s.p.v[k] = cp::Vec3(kGdot * (s.p.x[k][2] - zc), 0, 0);
    s.p.w[k] = cp::Vec3(u(g), 0.5 * kGdot + u(g), u(g));
  }
  cp::write_lammps_data(s, dir + "/packing.data");
  s.compute_forces();
  const cp::State st = s.measure();
  const auto wp = s.wall_params(0);
  const cp::Material& m = s.materials[0];
  FILE* f = std::fopen((dir + "/vars.lmp").c_str(), "w");
  if (!f) return 1;
  std::fprintf(f, "# poly_packing: written by crushprobe_poly_packing_prepare (lammps_refs/poly_packing/prepare.cpp)\n");
  std::fprintf(f, "# prepared: %zu grains, stresses %.6g %.6g %.6g Pa, porosity %.6g, coordination %.6g\n", s.p.size(),
               st.stress[0], st.stress[1], st.stress[2], st.porosity, st.coordination);
  std::fprintf(f, "variable dt equal %.17g\nvariable skin equal %.17g\nvariable E equal %.17g\nvariable nu equal %.17g\n"
               "variable mu equal %.17g\nvariable knw equal %.17g\nvariable ktw equal %.17g\nvariable gdot equal %.17g\n",
               s.dt, s.skin(), m.E(), m.nu, m.mu, 4.0 / 3.0 * wp.Estar, 8.0 * wp.Gstar, kGdot);
  std::fprintf(f, "variable G equal %.17g\nvariable rho equal %.17g\n", m.G, m.density);
  std::fclose(f);
  std::printf("%zu grains, p = %.4g Pa, porosity %.4f, Z %.3f, dt %.4g s\n", s.p.size(), st.mean_stress(), st.porosity,
              st.coordination, s.dt);
  return 0;
}
