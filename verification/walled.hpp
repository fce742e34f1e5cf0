// Walled compression against LAMMPS (lammps_refs/walled_compression/): crushprobe's side. One specimen,
// regenerated deterministically (generate_specimen + frictionless isotropic servo, mass-scaled and damped),
// then written to LAMMPS (packing.data) and compressed in both codes from that same state: oedometric,
// z at a constant true strain rate, x and y walls fixed, friction 0.35 between grains, frictionless rigid
// walls, no damping at all (crushprobe damping 0; LAMMPS granular damping coefficients 0), real masses.
// Each seed adds a tiny random velocity (uniform in +-kPerturb per component) to the grains, so that the
// chaotic trajectories of one code scatter; the codes are compared through the seed means and scatters.
#pragma once
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "solver/io/lammps_io.hpp"
#include "solver/specimen.hpp"

namespace cpw {

constexpr size_t kGrains = 1000;
constexpr uint64_t kSpecimenSeed = 1000;
constexpr double kPressure = 0.5e6;     // isotropic confinement of the prepared specimen [Pa]
constexpr double kRate = 20.0;          // true strain rate of z [1/s]: inertial number ~3e-4 at 0.5 MPa
constexpr double kPerturb = 1e-6;       // velocity perturbation [m/s]
constexpr double kMu = 0.35;
constexpr int kLevels = 10;             // output rows (besides step 0)
constexpr double kStrain = 0.01;        // final true strain of z
constexpr int kSeeds = 8;

inline std::string ref_dir() { return std::string(CRUSHPROBE_SOURCE_DIR) + "/lammps_refs/walled_compression"; }

// The prepared specimen, at rest, no histories, real masses, damping 0, friction kMu (not yet active in any
// contact: the packing was frictionless, so the state is in equilibrium without tangential forces).
inline cp::Simulation prepare() {
  cp::SpecimenSpec spec;
  spec.n_grains = kGrains;
  spec.seed = kSpecimenSeed;
  cp::Material grains;
  grains.mu = kMu;
  cp::SolverParams prm;
  prm.density_scale = 1e4;  // quick packing: masses x 1e4 (dt x 100); real masses for the compression
  cp::Simulation s = cp::generated_specimen(spec, grains, {}, prm);
  cp::compact(s, cp::packing_spec(kPressure, 0.0, 40000, 1e-3, 0.01), 100);
  for (auto& v : s.p.v) v.setZero();
  for (auto& w : s.p.w) w.setZero();
  s.import_pair_histories({});
  for (auto& ws : s.wall_shear) std::fill(ws.begin(), ws.end(), cp::Vec3::Zero());
  s.friction_override = -1;
  s.max_rate_override = -1;
  s.prm.density_scale = 1.0;
  s.prm.damping = 0.0;
  s.dt = 0;
  s.step_count = 0;
  s.time = 0;
  s.wall_vel.fill(0);
  s.init();  // real masses, dt from the Rayleigh time
  s.reset_reference_lengths();
  for (auto& c : s.control) c = cp::AxisControl{};
  return s;
}

inline uint64_t steps_total(const cp::Simulation& s) {
  return (uint64_t)std::llround(kStrain / (kRate * s.dt));
}

// One compression row: step, true strain of z, sigma_z, sigma_x, sigma_y [Pa], porosity, coordination
// (2 x grain-grain contacts / grains).
struct Row {
  double step, strain, sz, sx, sy, porosity, z;
};
inline const char* kCols = "seed step strain sz sx sy porosity Z";

inline std::vector<Row> compress(cp::Simulation s, int seed) {
  std::mt19937_64 g(1000003ull * (uint64_t)seed + 17);
  std::uniform_real_distribution<double> u(-kPerturb, kPerturb);
  for (auto& v : s.p.v)
    for (int a = 0; a < 3; ++a) v[a] += u(g);
  s.control[2].mode = cp::AxisControl::Mode::Strain;
  s.control[2].rate = kRate;
  const double lz0 = s.length(2);
  const uint64_t n = steps_total(s), every = n / kLevels;
  std::vector<Row> out;
  // Measure on a copy with the forces of the current positions (the next step's force evaluation, which is
  // what LAMMPS reports at this step; s itself holds those of the step before, and a second evaluation on s
  // would add a tangential increment).
  auto rec = [&] {
    cp::Simulation t = s;
    t.compute_forces();
    const cp::State st = t.measure();
    out.push_back({double(s.step_count), std::log(lz0 / s.length(2)), st.stress[2], st.stress[0], st.stress[1],
                   st.porosity, st.coordination});
  };
  rec();
  for (uint64_t k = 1; k <= every * kLevels; ++k) {
    s.step();
    if (k % every == 0) rec();
  }
  return out;
}

// ref.txt: '#' lines "key value..." (packing checksum, parameters), then a header (kCols) and rows.
struct Ref {
  std::map<std::string, std::vector<double>> meta;
  std::map<int, std::vector<Row>> seeds;
};
inline Ref read_ref() {
  Ref r;
  std::ifstream f(ref_dir() + "/ref.txt");
  if (!f) throw std::runtime_error("cannot read " + ref_dir() + "/ref.txt (run lammps_refs/regenerate.sh)");
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty()) continue;
    std::istringstream is(line);
    if (line[0] == '#') {
      std::string hash, key;
      is >> hash >> key;
      double v;
      while (is >> v) r.meta[key].push_back(v);
      continue;
    }
    if (line.rfind("seed", 0) == 0) continue;
    double sd;
    Row w;
    if (is >> sd >> w.step >> w.strain >> w.sz >> w.sx >> w.sy >> w.porosity >> w.z) r.seeds[(int)sd].push_back(w);
  }
  return r;
}

// Checksum of a packing: sum of x+2y+3z over grains and the first grain's position, all relative to nothing
// (metres): the stored values come from the data file LAMMPS read.
inline std::vector<double> checksum(const cp::Simulation& s) {
  double c = 0;
  for (size_t k = 0; k < s.p.size(); ++k) c += s.p.x[k][0] + 2 * s.p.x[k][1] + 3 * s.p.x[k][2];
  return {double(s.p.size()), c, s.p.x[0][0], s.p.x[0][1], s.p.x[0][2], s.dt};
}

struct Stat {
  double mean = 0, sd = 0;
};
inline Stat stat(const std::vector<double>& v) {
  Stat s;
  for (double x : v) s.mean += x;
  s.mean /= v.size();
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(s.sd / (v.size() - 1)) : 0;
  return s;
}

// The statistical comparison of one quantity (0 sigma_z, 1 sigma_x, 2 sigma_y, 3 Z) at one output level:
// |m_cp - m_lmp| <= kK sqrt(s_cp^2/n + s_lmp^2/n) + kGap |m_lmp| (+ two contacts for Z); reasons in
// tests/test_lammps_walled.cpp.
constexpr double kK = 4.0, kGap = 5e-4;
inline double field(const Row& r, int q) { return q == 0 ? r.sz : q == 1 ? r.sx : q == 2 ? r.sy : r.z; }
inline const char* field_name(int q) {
  static const char* n[4] = {"sigma_z", "sigma_x", "sigma_y", "Z"};
  return n[q];
}
struct Check {
  Stat cp, lmp;
  double diff = 0, allowed = 0;
};
inline Check check(const std::vector<std::vector<Row>>& cp, const Ref& ref, size_t level, int q) {
  std::vector<double> a, b;
  for (int s = 1; s <= kSeeds; ++s) {
    a.push_back(field(cp.at(s - 1).at(level), q));
    b.push_back(field(ref.seeds.at(s).at(level), q));
  }
  Check c;
  c.cp = stat(a);
  c.lmp = stat(b);
  const double n = kSeeds;
  c.allowed = kK * std::sqrt(c.cp.sd * c.cp.sd / n + c.lmp.sd * c.lmp.sd / n) + kGap * std::abs(c.lmp.mean) +
              (q == 3 ? 4.0 / kGrains : 0.0);
  c.diff = std::abs(c.cp.mean - c.lmp.mean);
  return c;
}

}  // namespace cpw
