// The Simulation core: model modes and pair-kernel instruction sets by name, threads, masses, the time step,
// init() and the step. The other rooms of the solver: neighbours.cpp (lists, spatial order, histories by id),
// topology.cpp (replace_particles), forces.cpp (the force evaluation and the leapfrog), walls.cpp (wall
// constants, servo), stages.cpp (run_stage), measure.cpp (measure).
#include "solver/simulation.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#ifdef _OPENMP
#include <omp.h>
#endif

namespace cp {

const char* to_string(ModelMode m) {
  switch (m) {
    case ModelMode::Reference: return "reference";
    case ModelMode::NonCrushable: return "noncrushable";
    case ModelMode::Elastic: return "elastic";
  }
  return "?";
}

ModelMode model_mode_from_string(const std::string& s) {
  if (s == "reference") return ModelMode::Reference;
  if (s == "noncrushable") return ModelMode::NonCrushable;
  if (s == "elastic") return ModelMode::Elastic;
  throw InputError("model must be one of reference, noncrushable, elastic (got '" + s + "')");
}

bool kernel_isa_supported(KernelIsa isa) {
  __builtin_cpu_init();
  switch (isa) {
    case KernelIsa::Avx512: return __builtin_cpu_supports("avx512f");
    case KernelIsa::Avx2: return __builtin_cpu_supports("avx2");
    default: return true;
  }
}

// AVX2 first: on the Xeon (Sapphire Rapids class) this was measured on, the 512-bit copy ran about 10 %
// slower than the 256-bit one (bench/lammps_compare.sh prints both); AVX-512 stays selectable.
KernelIsa best_kernel_isa() {
  if (kernel_isa_supported(KernelIsa::Avx2)) return KernelIsa::Avx2;
  if (kernel_isa_supported(KernelIsa::Avx512)) return KernelIsa::Avx512;
  return KernelIsa::Baseline;
}

const char* to_string(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::Avx512: return "avx512";
    case KernelIsa::Avx2: return "avx2";
    case KernelIsa::Baseline: return "baseline";
  }
  return "?";
}

void Simulation::set_kernel_isa(KernelIsa isa) {
  if (!kernel_isa_supported(isa)) throw InputError(std::string("pair kernel ") + to_string(isa) + " not supported by this CPU");
  kernel_isa_ = isa;
}

void Simulation::set_threads(int n) {
  prm.threads = std::max(1, n);
#ifdef _OPENMP
  omp_set_num_threads(prm.threads);
#endif
}

double Simulation::grain_mass(size_t k) const {
  if (k < p.rho.size() && p.rho[k] > 0) return p.rho[k] * 4.0 / 3.0 * kPi * p.r[k] * p.r[k] * p.r[k];
  const double r = p.r[k], f = r < prm.mass_floor_radius ? (prm.mass_floor_radius / r) * (prm.mass_floor_radius / r) : 1.0;
  return materials[p.mat[k]].density * prm.density_scale * f * 4.0 / 3.0 * kPi * r * r * r;
}

double Simulation::rayleigh_time() const {
  // Rayleigh time dt_R = pi r sqrt(rho/G) / (0.1631 nu + 0.8766) of the smallest grain
  // (model-parameters.md §6), with the density scaling factor applied to rho.
  double best = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < p.size(); ++k) {
    const Material& m = materials[p.mat[k]];
    if (k < p.rho.size() && p.rho[k] > 0) {  // the grain's own density
      best = std::min(best, kPi * p.r[k] * std::sqrt(p.rho[k] / m.G) / (0.1631 * m.nu + 0.8766));
      continue;
    }
    // With selective mass scaling, rho r^2 of a small grain equals that of the floor radius.
    const double r = std::max(p.r[k], prm.mass_floor_radius);
    const double t = kPi * r * std::sqrt(m.density * prm.density_scale / m.G) / (0.1631 * m.nu + 0.8766);
    best = std::min(best, t);
  }
  return best;
}

void Simulation::update_time_step() { dt = prm.dt_safety * rayleigh_time(); }

void Simulation::init() {
  if (p.size() == 0) throw InputError("specimen has no particles");
  if (p.rho.size() != p.size()) p.rho.resize(p.size(), 0.0);
  law_ = &contact_law(prm.contact_law);  // InputError for an unknown key
  for (const Material& m : materials) {
    if (!(m.G > 0)) throw InputError("material " + m.name + ": G must be > 0");
    if (!(m.nu > -1 && m.nu < 0.5)) throw InputError("material " + m.name + ": nu must be in (-1, 0.5)");
    if (!(m.mu >= 0)) throw InputError("material " + m.name + ": mu must be >= 0");
    if (!(m.density > 0)) throw InputError("material " + m.name + ": density must be > 0");
  }
  for (size_t k = 0; k < p.size(); ++k) {
    if (!(p.r[k] > 0)) throw InputError("particle " + std::to_string(p.id[k]) + ": radius must be > 0");
    if (k < p.rho.size() && !(p.rho[k] >= 0)) throw InputError("particle " + std::to_string(p.id[k]) + ": density must be >= 0");
    if (p.mat[k] < 0 || p.mat[k] >= (int)materials.size()) throw InputError("particle material index out of range");
    next_id = std::max(next_id, p.id[k] + 1);
  }
  mass_.resize(p.size());
  inertia_.resize(p.size());
  double rmin = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < p.size(); ++k) {
    const double m = grain_mass(k);
    mass_[k] = m;
    inertia_[k] = 0.4 * m * p.r[k] * p.r[k];
    rmin = std::min(rmin, p.r[k]);
  }
  skin_ = prm.skin > 0 ? prm.skin : 0.2 * rmin;
  for (auto& ws : wall_shear) ws.resize(p.size(), Vec3::Zero());
  if (dt <= 0) update_time_step();
  if (ref_length[0] <= 0) reset_reference_lengths();
  set_threads(prm.threads);
  need_rebuild_ = true;
}

void Simulation::reset_reference_lengths() {
  for (int a = 0; a < 3; ++a) ref_length[a] = length(a);
}

void Simulation::step() {
  forces_and_integrate(true);  // (the energy ledger takes the state before the step in there, after any rebuild)
  servo_and_move_walls();
  if (energy_on_) energy_after_step();
  ++step_count;
  time += dt;
  if (hook) hook->after_step(*this);
  if (observer) observer(*this);
}

}  // namespace cp
