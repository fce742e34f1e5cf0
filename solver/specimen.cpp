#include "solver/specimen.hpp"

#include <functional>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include "solver/rng.hpp"

namespace cp {

void Grading::validate() const {
  if (d.size() < 2 || d.size() != passing.size()) throw InputError("grading: need >= 2 (diameter, passing) rows of equal length");
  for (size_t k = 0; k < d.size(); ++k) {
    if (!(d[k] > 0)) throw InputError("grading: diameters must be > 0");
    if (k && !(d[k] > d[k - 1])) throw InputError("grading: diameters must increase");
    if (!(passing[k] >= 0 && passing[k] <= 1)) throw InputError("grading: passing fractions must be in [0, 1]");
    if (k && passing[k] < passing[k - 1]) throw InputError("grading: passing fractions must not decrease");
  }
  if (passing.front() != 0 || passing.back() != 1) throw InputError("grading: passing must start at 0 and end at 1");
}

Grading Grading::fontainebleau() {
  // Diameters [mm] -> fraction passing by mass. Range 0.1–0.4 mm (paper §4.1); d50 ~ 0.2 mm, so that
  // 4389 grains fill the paper's 3 mm cube at n ~ 0.34 (lammps-notes.md, Specimens).
  Grading g;
  g.d = {0.10e-3, 0.14e-3, 0.17e-3, 0.20e-3, 0.23e-3, 0.27e-3, 0.40e-3};
  g.passing = {0.0, 0.05, 0.22, 0.50, 0.78, 0.95, 1.0};
  return g;
}

size_t preset_grains(const std::string& preset) {
  if (preset == "tiny") return 300;
  if (preset == "small") return 4389;
  if (preset == "mid") return 10397;
  if (preset == "large") return 35083;
  throw InputError("specimen.preset must be one of tiny, small, mid, large, custom (got '" + preset + "')");
}

std::vector<double> draw_diameters(const Grading& g, size_t n, uint64_t seed) {
  g.validate();
  // Number weight of interval k: mass fraction / mean grain volume, with d log-uniform in the interval.
  const size_t m = g.d.size() - 1;
  std::vector<double> w(m);
  for (size_t k = 0; k < m; ++k) {
    const double mf = g.passing[k + 1] - g.passing[k];
    const double a = g.d[k], b = g.d[k + 1], L = std::log(b / a);
    const double mean_d3 = (b * b * b - a * a * a) / (3.0 * L);  // E[d^3] for log-uniform d
    w[k] = mf / mean_d3;
  }
  const double W = std::accumulate(w.begin(), w.end(), 0.0);
  std::vector<double> cdf(m);
  double acc = 0;
  for (size_t k = 0; k < m; ++k) cdf[k] = (acc += w[k] / W);
  CounterRng rng{seed, kStreamSizes, 0};
  std::vector<double> out(n);
  for (size_t i = 0; i < n; ++i) {
    const double u = rng.uniform();
    size_t k = std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin();
    k = std::min(k, m - 1);
    const double v = rng.uniform();
    out[i] = g.d[k] * std::pow(g.d[k + 1] / g.d[k], v);
  }
  return out;
}

void generate_specimen(Simulation& sim, const SpecimenSpec& spec) {
  if (spec.n_grains == 0) throw InputError("specimen.grains must be > 0");
  if (!(spec.initial_solid_fraction > 0 && spec.initial_solid_fraction < 0.5))
    throw InputError("specimen.initial_solid_fraction must be in (0, 0.5)");
  std::vector<double> d = draw_diameters(spec.grading, spec.n_grains, spec.seed);
  // Largest first: easier placement.
  std::sort(d.begin(), d.end(), std::greater<double>());
  double vs = 0;
  for (double di : d) vs += kPi / 6.0 * di * di * di;
  const double L = std::cbrt(vs / spec.initial_solid_fraction);
  const double dmax = d.front();
  const int nc = std::max(1, (int)std::floor(L / dmax));
  const double cs = L / nc;
  std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
  auto key = [&](int x, int y, int z) { return ((uint64_t)x * nc + y) * nc + z; };
  sim.p = Particles{};
  CounterRng rng{spec.seed, kStreamPlacement, 0};
  for (size_t i = 0; i < d.size(); ++i) {
    const double r = 0.5 * d[i];
    bool placed = false;
    for (int attempt = 0; attempt < 10000 && !placed; ++attempt) {
      Vec3 x(r + rng.uniform() * (L - 2 * r), r + rng.uniform() * (L - 2 * r), r + rng.uniform() * (L - 2 * r));
      const int cx = std::min(nc - 1, (int)(x[0] / cs)), cy = std::min(nc - 1, (int)(x[1] / cs)),
                cz = std::min(nc - 1, (int)(x[2] / cs));
      bool ok = true;
      for (int dx = -1; dx <= 1 && ok; ++dx)
        for (int dy = -1; dy <= 1 && ok; ++dy)
          for (int dz = -1; dz <= 1 && ok; ++dz) {
            const int X = cx + dx, Y = cy + dy, Z = cz + dz;
            if (X < 0 || Y < 0 || Z < 0 || X >= nc || Y >= nc || Z >= nc) continue;
            auto it = grid.find(key(X, Y, Z));
            if (it == grid.end()) continue;
            for (uint32_t j : it->second) {
              const double rr = r + sim.p.r[j];
              if ((sim.p.x[j] - x).squaredNorm() < rr * rr) { ok = false; break; }
            }
          }
      if (!ok) continue;
      const size_t k = sim.p.add(i, x, r, 0);
      grid[key(cx, cy, cz)].push_back((uint32_t)k);
      placed = true;
    }
    if (!placed) throw InputError("specimen: could not place grain " + std::to_string(i) + " (lower initial_solid_fraction)");
  }
  for (int a = 0; a < 3; ++a) {
    sim.wall_pos[2 * a] = 0.0;
    sim.wall_pos[2 * a + 1] = L;
  }
  sim.next_id = d.size();
  sim.prm.seed = spec.seed;
}

Simulation generated_specimen(const SpecimenSpec& spec, const Material& grains, const WallMaterial& walls, const SolverParams& prm) {
  Simulation sim;
  sim.materials[0] = grains;
  sim.wall_material = walls;
  sim.prm = prm;
  generate_specimen(sim, spec);
  sim.init();
  return sim;
}

Stage isotropic_stage(double pressure, double friction_during, uint64_t max_steps) {
  Stage s;
  s.name = "isotropic";
  for (auto& a : s.axis) {
    a.mode = AxisControl::Mode::Stress;
    a.target = pressure;
    a.start = pressure;
  }
  s.friction_override = friction_during;
  s.max_steps = max_steps;
  s.stress_tol = 0.01;
  s.ufr_tol = 1e-3;
  return s;
}

namespace {
std::function<void(const Simulation&, const State&)> named(const StageCallback& cb, const std::string& name) {
  return [cb, name](const Simulation& s, const State& m) { if (cb) cb(s, m, name); };
}
}  // namespace

StageResult compact(Simulation& sim, const ConfinementSpec& c, uint64_t check_interval, const StageCallback& on_check) {
  Stage comp = isotropic_stage(c.approach * c.pressure, c.friction, c.max_steps);
  comp.name = "compaction";
  comp.max_rate = c.max_rate > 0 ? c.max_rate : -1;
  comp.ufr_tol = c.compaction_ufr;
  comp.stress_tol = c.compaction_stress_tol;
  comp.check_interval = check_interval;
  comp.must_reach = true;
  return sim.run_stage(comp, named(on_check, comp.name));
}

StageResult confinement_hold(Simulation& sim, const ConfinementSpec& c, uint64_t check_interval, const StageCallback& on_check) {
  Stage hold = isotropic_stage(c.pressure, -1, c.hold_max_steps > 0 ? c.hold_max_steps : c.max_steps);
  hold.name = "hold";
  if (c.ramp_steps > 0)
    for (auto& a : hold.axis) a.start = -1;  // ramp from the stress the compaction left (else: the pressure at once)
  hold.ramp_steps = c.ramp_steps;
  hold.min_steps = c.hold_min_steps;
  hold.ufr_tol = c.hold_ufr;
  hold.stress_tol = c.stress_tol;
  hold.check_interval = check_interval;
  hold.must_reach = true;
  return sim.run_stage(hold, named(on_check, hold.name));
}

ConfinementSpec legacy_confinement(double pressure, uint64_t hold_steps) {
  ConfinementSpec c;
  c.pressure = pressure;
  c.friction = 0.0;
  c.max_steps = 60000;
  c.max_rate = 200;
  c.compaction_ufr = 5e-3;
  c.approach = 1.0;
  c.ramp_steps = 0;
  c.hold_ufr = 1e-3;
  c.stress_tol = 0.01;
  c.hold_min_steps = c.hold_max_steps = hold_steps;
  return c;
}

ConfinementSpec packing_spec(double pressure, double friction, uint64_t max_steps, double ufr, double stress_tol) {
  ConfinementSpec c;
  c.pressure = pressure;
  c.friction = friction;
  c.max_steps = max_steps;
  c.max_rate = 0;
  c.compaction_ufr = ufr;
  c.compaction_stress_tol = stress_tol;
  c.approach = 1.0;
  return c;
}

ConfinementResult confine(Simulation& sim, const ConfinementSpec& c, uint64_t check_interval, const StageCallback& on_check) {
  ConfinementResult r;
  r.compaction = compact(sim, c, check_interval, on_check);
  r.hold = confinement_hold(sim, c, check_interval, on_check);
  double peak = 0;
  for (const StageResult* s : {&r.compaction, &r.hold})
    for (double v : s->peak_stress) peak = std::max(peak, v);
  r.overshoot = (peak - c.pressure) / c.pressure;
  return r;
}

}  // namespace cp
