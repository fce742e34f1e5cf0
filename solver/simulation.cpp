// The Simulation core: model modes and pair-kernel instruction sets by name, threads, masses, the time step,
// init() and the step. The other rooms of the solver: neighbours.cpp (lists, spatial order, histories by id),
// topology.cpp (replace_particles), forces.cpp (the force evaluation and the leapfrog), walls.cpp (wall
// constants, servo), stages.cpp (run_stage), measure.cpp (measure).
#include "solver/simulation.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <numeric>

#include "solver/parallel.hpp"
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

// The default kernel is chosen by measurement, once per process: each supported instruction set runs the
// default law's pair kernel (and its wall loop) on a synthetic packing, three interleaved rounds, and the
// fastest minimum wins. Every variant gives the same bits, so the choice changes speed only. On the Xeon
// (Sapphire Rapids class) the 512-bit copy ran about 10 % slower than the 256-bit one, on the AMD EPYC 7 %
// faster: neither order is right everywhere. CRUSHPROBE_KERNEL=baseline|avx2|avx512 skips the measurement.
namespace {
KernelCalibration calibrate() {
  KernelCalibration cal;
  if (const char* env = std::getenv("CRUSHPROBE_KERNEL")) {
    for (KernelIsa isa : {KernelIsa::Baseline, KernelIsa::Avx2, KernelIsa::Avx512})
      if (std::string(env) == to_string(isa) && kernel_isa_supported(isa)) {
        cal.chosen = isa;
        cal.source = "CRUSHPROBE_KERNEL";
        return cal;
      }
  }
  // 10^3 grains on a jittered cubic lattice, each with its +x, +y, +z and one diagonal neighbour (the
  // diagonal ones out of contact, as the skin's share of a real list).
  const int m = 10;
  const size_t ng = (size_t)m * m * m;
  const double r0 = 1e-4, a0 = 1.96e-4;
  std::vector<double> X(3 * ng), V(3 * ng), W(3 * ng), R(ng);
  std::vector<int32_t> mat(ng, 0);
  uint64_t st = 0x9E3779B97F4A7C15ull;
  auto rnd = [&] {  // in [-1, 1)
    st = st * 6364136223846793005ull + 1442695040888963407ull;
    return double(st >> 11) / double(1ull << 52) - 1.0;
  };
  for (int z = 0; z < m; ++z)
    for (int y = 0; y < m; ++y)
      for (int x = 0; x < m; ++x) {
        const size_t k = (size_t)x + m * ((size_t)y + m * z);
        const int c[3] = {x, y, z};
        for (int d = 0; d < 3; ++d) {
          X[3 * k + d] = a0 * c[d] + 2e-6 * rnd();
          V[3 * k + d] = 1e-3 * rnd();
          W[3 * k + d] = 10.0 * rnd();
        }
        R[k] = r0 * (1 + 0.02 * rnd());
      }
  std::vector<uint32_t> pi, pj;
  for (int z = 0; z < m; ++z)
    for (int y = 0; y < m; ++y)
      for (int x = 0; x < m; ++x) {
        const uint32_t k = (uint32_t)(x + m * (y + m * z));
        if (x + 1 < m) pi.push_back(k), pj.push_back(k + 1);
        if (y + 1 < m) pi.push_back(k), pj.push_back(k + m);
        if (z + 1 < m) pi.push_back(k), pj.push_back(k + m * m);
        if (x + 1 < m && y + 1 < m) pi.push_back(k), pj.push_back(k + 1 + m);
      }
  const size_t np = pi.size();
  std::vector<double> hist(3 * np, 0.0), out(8 * 256);
  const Material mt;
  const ContactLawRow& row = contact_law("hertz_mindlin");
  const LawParams pp = row.params(mt, mt.mu, mt, mt.mu);
  const PairKernelArgs ka{pi.data(), pj.data(), X.data(), V.data(), W.data(), R.data(), mat.data(), &pp, 1, 1e-8, hist.data()};
  std::vector<KernelIsa> isas;
  for (KernelIsa isa : {KernelIsa::Baseline, KernelIsa::Avx2, KernelIsa::Avx512})
    if (kernel_isa_supported(isa)) isas.push_back(isa);
  for (KernelIsa isa : isas) cal.seconds[(int)isa] = std::numeric_limits<double>::infinity();
  for (int round = 0; round < 3; ++round)
    for (KernelIsa isa : isas) {
      const PairKernel kern = row.kernel[(int)isa][1][1];
      const auto t0 = std::chrono::steady_clock::now();
      for (int rep = 0; rep < 8; ++rep)
        for (size_t k0 = 0; k0 < np; k0 += 256) kern(ka, k0, std::min(np, k0 + 256), out.data());
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      cal.seconds[(int)isa] = std::min(cal.seconds[(int)isa], t);
    }
  cal.chosen = isas.front();
  for (KernelIsa isa : isas)
    if (cal.seconds[(int)isa] < cal.seconds[(int)cal.chosen]) cal.chosen = isa;
  cal.source = "measured";
  return cal;
}
}  // namespace

const KernelCalibration& kernel_calibration() {
  static const KernelCalibration cal = calibrate();  // once per process (thread-safe initialisation)
  return cal;
}

KernelIsa best_kernel_isa() { return kernel_calibration().chosen; }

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
  ++mass_stamp_;
  double rmin = std::numeric_limits<double>::infinity(), rmin0 = rmin;
  for (size_t k = 0; k < p.size(); ++k) {
    const double m = grain_mass(k);
    mass_[k] = m;
    inertia_[k] = 0.4 * m * p.r[k] * p.r[k];
    rmin = std::min(rmin, p.r[k]);
    if (k < p.gen.size() && p.gen[k] == 0) rmin0 = std::min(rmin0, p.r[k]);
  }
  // The automatic skin: a fifth of the smallest original grain's radius (generation 0), the skin of a run from the
  // start. Fragments do not shrink it: from a crushed checkpoint a fifth of the smallest fragment (1.2 um at the
  // Table-4 state C075) rebuilt the list every 1-8 steps; 10 um made a crushing path 2.3x faster (B075) and a
  // quiet hold 1.4x (C075), 6 % slower on a hold at A (bench/README.md). The skin changes no bit
  // (tests/test_crushing.cpp VerletSkinChangesNothing): only which non-contacts are listed, and when.
  skin_ = prm.skin > 0 ? prm.skin : 0.2 * (std::isfinite(rmin0) ? rmin0 : rmin);
  for (auto& ws : wall_shear) ws.resize(p.size(), Vec3::Zero());
  if (dt <= 0) update_time_step();
  if (ref_length[0] <= 0) reset_reference_lengths();
  set_threads(prm.threads);
  need_rebuild_ = true;
  extend_ok_ = false;
}

void Simulation::reset_reference_lengths() {
  for (int a = 0; a < 3; ++a) ref_length[a] = length(a);
}

void Simulation::step() {
  if (profile) {  // the same step, timed by phase (benchmarks)
    StepProfile& pr = *profile;
    pr.threads = prm.threads;
    const double t0 = par::wtime();
    forces_and_integrate(true);
    const double t1 = par::wtime();
    servo_and_move_walls();
    if (energy_on_) energy_after_step();  // (counted with the servo)
    ++step_count;
    time += dt;
    const double t2 = par::wtime();
    if (hook) hook->after_step(*this);
    const double t3 = par::wtime();
    if (observer) observer(*this);
    const double t4 = par::wtime();
    pr.servo += t2 - t1;
    pr.hook += t3 - t2;
    pr.observer += t4 - t3;
    pr.total += t4 - t0;
    pr.steps++;
    return;
  }
  forces_and_integrate(true);  // (the energy ledger takes the state before the step in there, after any rebuild)
  servo_and_move_walls();
  if (energy_on_) energy_after_step();
  ++step_count;
  time += dt;
  if (hook) hook->after_step(*this);
  if (observer) observer(*this);
}

}  // namespace cp
