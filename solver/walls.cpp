// Walls: the grain-wall contact constants and the friction of a mode, and the servo that moves the walls.
#include "solver/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace cp {

double Simulation::effective_mu(int mat) const {
  if (prm.mode == ModelMode::Elastic) return prm.elastic_mu;
  if (friction_override >= 0) return friction_override;
  return materials[mat].mu;
}

// Ball–wall: the same Hertz–Mindlin law with proper two-body Hertz combination of the grain's and the
// wall's moduli (rigid wall: E* = E/(1-nu^2), G* = G/(2-nu)), R* = R_ball; no mirrored ball
// (model-parameters.md §3; LAMMPS wall/gran uses the same convention).
WallConstants Simulation::wall_params(int mat) const {
  const Material& m = materials[mat];
  const double inv_e = inverse_e_prime_wall(m, wall_material);
  double inv_g = (2 - m.nu) / m.G;
  if (!wall_material.rigid()) inv_g += (2 - wall_material.nu) / wall_material.G;
  double mu = std::min(m.mu, wall_material.mu);
  if (prm.mode == ModelMode::Elastic && wall_material.mu > 0) mu = prm.elastic_mu;
  // Mindlin k_s = 8 G* a with G* of the pair: params stores G* so that 8 G* a is the wall's k_s.
  return {1.0 / inv_e, 1.0 / inv_g, mu};
}

void Simulation::servo_and_move_walls() {
  for (int a = 0; a < 3; ++a) {
    const AxisControl& c = control[a];
    double vin = 0;  // inward speed of each wall of this axis
    if (c.mode == AxisControl::Mode::Strain) {
      vin = 0.5 * c.rate * length(a);
    } else if (c.mode == AxisControl::Mode::Velocity) {
      vin = c.speed;
    } else if (c.mode == AxisControl::Mode::Stress) {
      // PFC servo (model-parameters.md §6): v = g (sigma_target - sigma), g = alpha A / (k_c dt), with k_c the
      // summed contact stiffness of the axis' two walls; the speed is capped.
      const double vmax = 0.5 * (max_rate_override > 0 ? max_rate_override : prm.servo_max_rate) * length(a);
      const double err = c.target - wall_stress(a);
      const double kc = wall_stiff[2 * a] + wall_stiff[2 * a + 1];
      vin = kc > 0 ? prm.servo_alpha * 2.0 * area(a) * err / (kc * dt) : (err > 0 ? vmax : -vmax);
      vin = std::clamp(vin, -vmax, vmax);
    }
    wall_vel[2 * a] = vin;
    wall_vel[2 * a + 1] = -vin;
  }
  for (int wl = 0; wl < 6; ++wl) {
    wall_pos[wl] += wall_vel[wl] * dt;
    if (std::abs(wall_pos[wl] - wall_build_[wl]) > 0.5 * skin_) need_rebuild_ = true;
  }
}

}  // namespace cp
