// Elastic and frictional material of grains and walls.
#pragma once
#include <string>

namespace cp {

struct Material {
  std::string name = "quartz";
  double G = 3.0e9;        // shear modulus [Pa]    (model-parameters.md §1: a guess the calibration kept)
  double nu = 0.3;         // Poisson ratio [-]
  double mu = 0.525;       // Coulomb friction coefficient [-] (calibrated: verification/calibration/README.md)
  double density = 2650;   // [kg/m3]
  double E() const { return 2.0 * G * (1.0 + nu); }
};

// Walls are rigid by default (infinite modulus), smooth (mu = 0), as in the paper §4.1.
struct WallMaterial {
  double G = 0;            // 0 means rigid (infinite stiffness)
  double nu = 0.3;
  double mu = 0.0;
  bool rigid() const { return G <= 0; }
  double E() const { return 2.0 * G * (1.0 + nu); }
};

// 1/E' of a grain against a wall: the two-body Hertz sum (paper eq 7); a rigid wall adds nothing. The contact
// law (Simulation::wall_params) and the crushing criterion (CrushCriterion::e_prime_wall) both use it.
inline double inverse_e_prime_wall(const Material& a, const WallMaterial& w) {
  double inv = (1 - a.nu * a.nu) / a.E();
  if (!w.rigid()) inv += (1 - w.nu * w.nu) / w.E();
  return inv;
}

}  // namespace cp
