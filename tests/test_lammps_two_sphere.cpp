// Two-body collisions against stored LAMMPS references (lammps_refs/<case>/ref.txt, made by
// lammps_refs/regenerate.sh): crushprobe runs the same case (parameters read from in.<case>), sampled alike.
//
// Tolerances and their reasons:
// - Integrators: crushprobe's leapfrog and LAMMPS velocity Verlet give the same positions when the initial
//   velocity is read as v(-dt/2) in one and v(0) in the other; both cases start out of contact (F = 0), so
//   the trajectories coincide up to round-off while no friction acts (head-on; the normal motion on a flat
//   wall): 1e-9 (measured 6e-15).
// - Friction: LAMMPS takes the contact-point velocity from the full radii (r_i w_i + r_j w_j) x n, crushprobe
//   from the branch lengths r - U/2 (test_lammps_frozen reproduces this gap to round-off). Once spins exist
//   the tangential increments differ by O(U_max/2R) = 8e-4 (oblique) and 6e-4 (wall) of the spin part:
//   tangential series, spins, tangential velocities -> 5e-3 (measured 9e-4 and 1.3e-3); the normal series of
//   two spheres, coupled only through the trajectory -> 1e-6 (measured 1.4e-7).
// - Contact duration: counted in output rows on both sides, so equal to one output interval.
#include <gtest/gtest.h>

#include <cstdio>

#include "verification/two_sphere.hpp"

namespace {

struct CaseRun {
  cpv::Table ref, cp;
  cpv::Impact mr, mc;
  bool wall;
};

CaseRun run_case(const std::string& c) {
  CaseRun r;
  const cpv::CaseParams P = cpv::read_case(c);
  r.wall = cpv::is_wall_case(P);
  r.ref = cpv::read_ref(c);
  r.cp = cpv::run_crushprobe(P);
  r.mr = cpv::impact(r.ref, r.wall);
  r.mc = cpv::impact(r.cp, r.wall);
  EXPECT_EQ(r.ref.rows.size(), r.cp.rows.size());
  EXPECT_EQ(r.ref.cols, r.cp.cols);
  std::printf("[ lammps ] %s: peak Fn %.10g vs %.10g, duration %.6g vs %.6g s, e %.10g vs %.10g\n", c.c_str(),
              r.mc.peak_fn, r.mr.peak_fn, r.mc.duration, r.mr.duration, r.mc.restitution, r.mr.restitution);
  std::printf("[ lammps ] %s: peak Ft %.10g vs %.10g, vt_end %.10g vs %.10g, w1 %.10g vs %.10g, w2 %.10g vs %.10g\n",
              c.c_str(), r.mc.peak_ft, r.mr.peak_ft, r.mc.vt_end, r.mr.vt_end, r.mc.w1_end, r.mr.w1_end, r.mc.w2_end,
              r.mr.w2_end);
  for (const auto& col : r.ref.cols)
    if (col != "Step" && col != "Time")
      std::printf("[ lammps ] %s: series %s rel. error %.3g\n", c.c_str(), col.c_str(), cpv::series_error(r.cp, r.ref, col));
  return r;
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

}  // namespace

TEST(LammpsTwoSphere, HeadOnHertz) {
  const CaseRun r = run_case("hertz_mindlin_headon");
  EXPECT_LT(rel(r.mc.peak_fn, r.mr.peak_fn), 1e-9);
  EXPECT_LT(rel(r.mc.restitution, r.mr.restitution), 1e-9);
  EXPECT_NEAR(r.mc.duration, r.mr.duration, 1.01e-8);  // one output interval (10 steps of 1 ns)
  EXPECT_LT(cpv::series_error(r.cp, r.ref, "v_fx1"), 1e-9);
  EXPECT_LT(cpv::series_error(r.cp, r.ref, "v_x1"), 1e-9);
}

TEST(LammpsTwoSphere, ObliqueWithFriction) {
  const CaseRun r = run_case("hertz_mindlin_oblique");
  EXPECT_LT(rel(r.mc.peak_fn, r.mr.peak_fn), 1e-6);
  EXPECT_LT(rel(r.mc.restitution, r.mr.restitution), 1e-6);
  EXPECT_NEAR(r.mc.duration, r.mr.duration, 1.01e-8);
  EXPECT_LT(cpv::series_error(r.cp, r.ref, "v_fx1"), 1e-6);
  EXPECT_LT(cpv::series_error(r.cp, r.ref, "v_fz1"), 5e-3);
  EXPECT_LT(rel(r.mc.peak_ft, r.mr.peak_ft), 5e-3);
  EXPECT_LT(rel(r.mc.w1_end, r.mr.w1_end), 5e-3);
  EXPECT_LT(rel(r.mc.w2_end, r.mr.w2_end), 5e-3);
  EXPECT_LT(rel(r.mc.vt_end, r.mr.vt_end), 5e-3);
}

TEST(LammpsTwoSphere, SphereOnPlanarWall) {
  const CaseRun r = run_case("hertz_mindlin_wall");
  EXPECT_LT(rel(r.mc.peak_fn, r.mr.peak_fn), 1e-9);
  EXPECT_LT(rel(r.mc.restitution, r.mr.restitution), 1e-9);
  EXPECT_NEAR(r.mc.duration, r.mr.duration, 1.01e-8);
  EXPECT_LT(cpv::series_error(r.cp, r.ref, "v_fz1"), 1e-9);
  EXPECT_LT(cpv::series_error(r.cp, r.ref, "v_fx1"), 5e-3);
  EXPECT_LT(rel(r.mc.peak_ft, r.mr.peak_ft), 5e-3);
  EXPECT_LT(rel(r.mc.w1_end, r.mr.w1_end), 5e-3);
  EXPECT_LT(rel(r.mc.vt_end, r.mr.vt_end), 5e-3);
}
