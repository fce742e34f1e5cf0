#include "solver/crushing/splits.hpp"

#include <array>
#include <cmath>
#include <functional>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "solver/rng.hpp"

namespace cp {

namespace {

const double kS2 = std::sqrt(2.0), kS3 = std::sqrt(3.0);

void add_octahedral_axes(std::vector<Fragment>& f, double dist, double r) {
  for (int a = 0; a < 3; ++a)
    for (double s : {1.0, -1.0}) {
      Vec3 c = Vec3::Zero();
      c[a] = s * dist;
      f.push_back({c, r});
    }
}

// Every sign and coordinate permutation of c (the orbit of c under the cube's symmetry group), duplicates removed.
void add_orbit(std::vector<Fragment>& f, const Vec3& c, double r) {
  const std::array<std::array<int, 3>, 6> perms{{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  std::vector<Vec3> seen;
  for (const auto& pm : perms)
    for (int sg = 0; sg < 8; ++sg) {
      Vec3 q;
      for (int k = 0; k < 3; ++k) q[k] = c[pm[k]] * ((sg >> k) & 1 ? -1.0 : 1.0);
      bool dup = false;
      for (const Vec3& s : seen) dup = dup || (s - q).norm() < 1e-12;
      if (dup) continue;
      seen.push_back(q);
      f.push_back({q, r});
    }
}

// 14-ball split (Ciantia et al. 2015; model-parameters.md §4). Six spheres r1 = (sqrt2 - 1) R at
// a = (2 - sqrt2) R on the axes: tangent to the mother (a + r1 = 1) and to their four neighbours
// (sqrt2 a = 2 r1). Eight spheres of radius rho on the diagonals at s = 1 - rho (tangent to the mother),
// tangent to the three nearest axis spheres: (s/sqrt3 - a)^2 + 2 s^2/3 = (r1 + rho)^2, linear in rho:
//   rho = (1 - 2a/sqrt3 + a^2 - r1^2) / (2 (1 + r1 - a/sqrt3)) = 0.2300932 (rounded 0.230093 in the literature).
struct Base14 {
  double a = 2.0 - kS2, r1 = kS2 - 1.0, rho, s;
  Base14() {
    rho = (1 - 2 * a / kS3 + a * a - r1 * r1) / (2 * (1 + r1 - a / kS3));
    s = 1 - rho;
  }
  void add(std::vector<Fragment>& f) const {
    add_octahedral_axes(f, a, r1);
    add_orbit(f, Vec3::Constant(s / kS3), rho);
  }
};

SplitPattern make14() {
  SplitPattern p{"14", {}};
  Base14().add(p.frags);
  return p;
}

// 57-ball split: the 14-ball split plus a fill of its voids with the full cube symmetry (O_h), so that no
// direction is favoured. Every O_h orbit other than the centre has 6, 8, 12, 24 or 48 members and 6-orbits lie
// on the axes, so 57 = 14 + 1 + 6 + 12 + 24 forces a second 6-orbit on the axes, inside the central void:
//  - 12 edge spheres, r = 3 - 2 sqrt2, at 1 - r along (±1, ±1, 0)/sqrt2: tangent to the mother and to two axis
//    spheres (the largest 12-orbit void);
//  - 24 surface spheres, one per (axis sphere, diagonal sphere) pair, in the mirror plane through both: centre
//    (u, u, w) tangent to the mother, the z axis sphere and the (+,+,+) diagonal sphere (solved by Newton below;
//    r = 0.10391, the largest 24-orbit void);
//  - the central void (radius 3 - 2 sqrt2) holds 1 + 6 spheres: six of r = 5 sqrt2 - 7 on the axes, tangent to
//    the big axis sphere and to their four neighbours, around a centre sphere of r = 17 - 12 sqrt2 tangent to all six.
// Retained volume 0.6136 (mass loss 38.6 %; paper §4.4: 37 %). No two spheres overlap; all lie inside the mother.
SplitPattern make57() {
  SplitPattern p{"57", {}};
  const Base14 b;
  b.add(p.frags);
  const double qe = 3 - 2 * kS2;
  add_orbit(p.frags, Vec3((1 - qe) / kS2, (1 - qe) / kS2, 0), qe);
  // Newton on (u, w, q): |c| + q = 1, |c - (0,0,a)| = r1 + q, |c - s(1,1,1)/sqrt3| = rho + q.
  const Vec3 zc(0, 0, b.a), dc = Vec3::Constant(b.s / kS3);
  auto res = [&](const Eigen::Vector3d& v) {
    const Vec3 c(v[0], v[0], v[1]);
    return Eigen::Vector3d(c.norm() + v[2] - 1, (c - zc).norm() - b.r1 - v[2], (c - dc).norm() - b.rho - v[2]);
  };
  Eigen::Vector3d v(0.35, 0.75, 0.10);
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector3d f0 = res(v);
    Eigen::Matrix3d J;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d dv = v;
      dv[k] += 1e-7;
      J.col(k) = (res(dv) - f0) / 1e-7;
    }
    const Eigen::Vector3d step = J.fullPivLu().solve(f0);
    v -= step;
    if (step.norm() < 1e-15) break;
  }
  add_orbit(p.frags, Vec3(v[0], v[0], v[1]), v[2]);
  const double qa = 5 * kS2 - 7, qc = 17 - 12 * kS2;
  add_octahedral_axes(p.frags, qc + qa, qa);
  p.frags.push_back({Vec3::Zero(), qc});
  return p;
}

SplitPattern make_delete() { return SplitPattern{"delete", {}}; }

struct SplitRow {
  const char* name;
  std::function<SplitPattern()> make;
};
const std::vector<SplitRow>& split_table() {
  static const std::vector<SplitRow> rows{{"14", make14}, {"57", make57}, {"delete", make_delete}};
  return rows;
}

}  // namespace

double SplitPattern::retained_volume() const {
  double v = 0;
  for (const Fragment& f : frags) v += f.r * f.r * f.r;
  return v;
}

const SplitPattern& split_pattern(const std::string& name) {
  static const std::vector<SplitPattern> built = [] {
    std::vector<SplitPattern> v;
    for (const SplitRow& r : split_table()) v.push_back(r.make());
    return v;
  }();
  for (const SplitPattern& p : built)
    if (p.name == name) return p;
  std::string list;
  for (const SplitRow& r : split_table()) list += (list.empty() ? "" : ", ") + std::string(r.name);
  throw InputError("crushing.split must be one of " + list + " (got '" + name + "')");
}

std::vector<std::string> split_names() {
  std::vector<std::string> v;
  for (const SplitRow& r : split_table()) v.push_back(r.name);
  return v;
}

SplitOrientation split_orientation_from_string(const std::string& s) {
  if (s == "global") return SplitOrientation::Global;
  if (s == "random") return SplitOrientation::Random;
  throw InputError("crushing.orientation must be one of global, random (got '" + s + "')");
}

const char* to_string(SplitOrientation o) { return o == SplitOrientation::Global ? "global" : "random"; }

Eigen::Quaterniond split_rotation(SplitOrientation o, uint64_t seed, uint64_t mother_id) {
  if (o == SplitOrientation::Global) return Eigen::Quaterniond::Identity();
  // Shoemake (1992), "Uniform random rotations", Graphics Gems III.
  const double u1 = uniform01(seed, kStreamSplitOrientation, 3 * mother_id);
  const double u2 = uniform01(seed, kStreamSplitOrientation, 3 * mother_id + 1);
  const double u3 = uniform01(seed, kStreamSplitOrientation, 3 * mother_id + 2);
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  Eigen::Quaterniond q(b * std::cos(2 * kPi * u3), a * std::sin(2 * kPi * u2), a * std::cos(2 * kPi * u2),
                       b * std::sin(2 * kPi * u3));
  return q.normalized();
}

}  // namespace cp
