#include "solver/crushing/grading.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace cp {

namespace {

struct Sorted {
  std::vector<std::pair<double, double>> dm;  // (diameter, mass), ascending diameter
  double retained = 0, d_s = 0, d_max = 0;
};

Sorted collect(const Simulation& sim, const GradingParams& gp) {
  if (!(gp.fractal_D >= 0 && gp.fractal_D < 3)) throw InputError("grading.fractal_D must be in [0, 3)");
  if (sim.p.size() == 0) throw InputError("grading: specimen has no particles");
  Sorted s;
  s.dm.reserve(sim.p.size());
  for (size_t k = 0; k < sim.p.size(); ++k) {
    s.dm.emplace_back(2 * sim.p.r[k], sim.true_mass(k));
  }
  std::sort(s.dm.begin(), s.dm.end());
  for (const auto& e : s.dm) s.retained += e.second;
  s.d_s = s.dm.front().first;
  s.d_max = gp.d_max > 0 ? gp.d_max : s.dm.back().first;
  return s;
}

}  // namespace

double passing_at(const Simulation& sim, double lost_mass, double d, const GradingParams& gp) {
  const Sorted s = collect(sim, gp);
  const double beta = 3 - gp.fractal_D;
  double m = lost_mass * (d >= s.d_s ? 1.0 : std::pow(d / s.d_s, beta));
  for (const auto& e : s.dm) {
    if (e.first > d) break;
    m += e.second;
  }
  return m / (s.retained + lost_mass);
}

GradingCurve current_grading(const Simulation& sim, double lost_mass, const GradingParams& gp) {
  const Sorted s = collect(sim, gp);
  const double beta = 3 - gp.fractal_D, M = s.retained + lost_mass;
  GradingCurve c;
  c.retained_mass = s.retained;
  c.lost_mass = lost_mass;
  c.d_split = s.d_s;
  c.d_max = s.d_max;
  if (lost_mass > 0)
    for (int i = 0; i < gp.fine_points; ++i) {
      const double d = s.d_s * std::pow(10.0, -2.0 + 2.0 * i / gp.fine_points);
      c.d.push_back(d);
      c.passing.push_back(lost_mass * std::pow(d / s.d_s, beta) / M);
    }
  double cum = lost_mass;
  for (size_t k = 0; k < s.dm.size(); ++k) {
    cum += s.dm[k].second;
    if (k + 1 < s.dm.size() && s.dm[k + 1].first == s.dm[k].first) continue;
    c.d.push_back(s.dm[k].first);
    c.passing.push_back(cum / M);
  }
  return c;
}

double grading_index(const Simulation& sim, double lost_mass, const GradingParams& gp) {
  const Sorted s = collect(sim, gp);
  const double beta = 3 - gp.fractal_D, M = s.retained + lost_mass;
  const double a = gp.d_min, b = s.d_max, ds = s.d_s;
  const bool lin = gp.axis == GradingParams::Axis::Linear;
  if (!(a >= 0 && a < b)) throw InputError("grading: need 0 <= d_min < d_max");
  if (!lin && !(a > 0)) throw InputError("grading: the log axis needs d_min > 0");
  // Area of a unit step at x over [a, b]: the measure of [max(a, x), b].
  auto step_area = [&](double x) {
    const double lo = std::max(a, x);
    if (lo >= b) return 0.0;
    return lin ? b - lo : std::log(b / lo);
  };
  // Area of min(1, (d/dc)^beta) over [a, b].
  auto power_area = [&](double dc) {
    if (dc <= a) return step_area(a);
    const double hi = std::min(dc, b);
    double ar;
    if (lin) ar = dc / (beta + 1) * (std::pow(hi / dc, beta + 1) - std::pow(a / dc, beta + 1));
    else ar = beta > 0 ? (std::pow(hi / dc, beta) - std::pow(a / dc, beta)) / beta : std::log(hi / a);
    return ar + (dc < b ? step_area(dc) : 0.0);
  };
  double cur = lost_mass * power_area(ds);
  for (const auto& e : s.dm) cur += e.second * step_area(e.first);
  cur /= M;
  return cur / power_area(b);
}

}  // namespace cp
