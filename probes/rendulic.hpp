// The Rendulic plane of axisymmetric states (paper eqs 8-10): a vector (x, y, z) of stresses or strains, with
// x and y the lateral components, has the coordinates r = sqrt(2)/2 (x + y) (= sqrt(2) x when x = y) and z.
// The one place this transform is written (probes, envelopes, campaign tables, verification).
#pragma once
#include <array>
#include <cmath>

#include "solver/types.hpp"

namespace cp {

// atan2(y, x) in degrees, mapped to [0, 360).
inline double angle_deg(double y, double x) {
  double a = std::atan2(y, x) * 180.0 / kPi;
  if (a < 0) a += 360.0;
  return a;
}

struct Rendulic {
  double r = 0, z = 0;
  static Rendulic of(const std::array<double, 3>& v) { return {std::sqrt(2.0) * 0.5 * (v[0] + v[1]), v[2]}; }
  // The axisymmetric (x, x, z) vector of these coordinates: x = r / sqrt(2).
  std::array<double, 3> xyz() const { return {r / std::sqrt(2.0), r / std::sqrt(2.0), z}; }
  double norm() const { return std::hypot(r, z); }
  double angle_deg() const { return cp::angle_deg(z, r); }  // eq 10, [0, 360)
};

}  // namespace cp
