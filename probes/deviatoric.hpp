// The deviatoric plane (the plane through the origin normal to the hydrostatic axis n = (1,1,1)/sqrt(3)) of
// principal stresses or strains (x, y, z), compression positive: true-triaxial probes at fixed p and their strain
// responses (issue 17). A vector v = d1 e1 + d2 e2 + (vol / 3) (1, 1, 1), with
//   e1 = (-1, -1, 2) / sqrt(6)   theta = 0: axial (z) compression at fixed p, the triaxial-compression direction
//                                (in the Rendulic plane alpha = 180 - atan(sqrt(2)) = 125.26 deg, DC)
//   e2 = n x e1 = (1, -1, 0) / sqrt(2)
// so theta = atan2(d2, d1) turns counter-clockwise seen from the hydrostatic axis: 120 deg is x compression,
// 240 deg y compression, 180 deg axial (z) extension, 60 deg y extension. vol = x + y + z (the volumetric strain of
// a strain increment). The one place this transform is written (probes, envelopes, tests).
#pragma once
#include <array>
#include <cmath>

#include "probes/rendulic.hpp"

namespace cp {

struct Deviatoric {
  double d1 = 0, d2 = 0, vol = 0;
  static constexpr double kS6 = 2.449489742783178098;  // sqrt(6)
  static constexpr double kS2 = 1.414213562373095049;  // sqrt(2)
  static constexpr std::array<double, 3> e1{-1 / kS6, -1 / kS6, 2 / kS6};
  static constexpr std::array<double, 3> e2{1 / kS2, -1 / kS2, 0.0};
  // The tables' angle_convention attribute of deviatoric-plane envelopes and campaigns.
  static constexpr const char* kConvention =
      "deviatoric: theta = atan2(v.e2, v.e1), e1 = (-1,-1,2)/sqrt(6), e2 = (1,-1,0)/sqrt(2), strains compression positive; "
      "theta 0: axial (z) compression at fixed p (Rendulic alpha 125.26), 120: x compression, 240: y compression, "
      "180: axial extension; vol = x + y + z";
  static Deviatoric of(const std::array<double, 3>& v) {
    return {e1[0] * v[0] + e1[1] * v[1] + e1[2] * v[2], e2[0] * v[0] + e2[1] * v[1], v[0] + v[1] + v[2]};
  }
  // The unit vector of Lode angle theta in the deviatoric plane: cos(theta) e1 + sin(theta) e2.
  static std::array<double, 3> unit(double theta_deg) {
    const double c = std::cos(theta_deg * kPi / 180.0), s = std::sin(theta_deg * kPi / 180.0);
    return {c * e1[0] + s * e2[0], c * e1[1] + s * e2[1], c * e1[2]};
  }
  double norm() const { return std::hypot(d1, d2); }                 // of the projection on the plane
  double angle_deg() const { return cp::angle_deg(d2, d1); }         // theta, [0, 360)
};

}  // namespace cp
