// Two-body dynamics against closed forms: Hertz head-on impact (Johnson 1985 §11.4: peak force, contact
// time, restitution 1), oblique sliding impact on a wall (rigid-body impulse theory), energy conservation
// without damping, and local damping never adding energy.
#include <gtest/gtest.h>

#include <cmath>

#include "solver/simulation.hpp"

using namespace cp;

namespace {
const double R = 1e-4, G = 3e9, nu = 0.3, rho = 2650;

// Two equal spheres approaching along x, walls far away.
Simulation two_spheres(double v, double damping, double mu = 0.35) {
  Simulation s;
  s.materials[0] = Material{"grain", G, nu, mu, rho};
  s.p.add(0, Vec3(-1.05 * R, 0, 0), R, 0);
  s.p.add(1, Vec3(1.05 * R, 0, 0), R, 0);
  s.p.v[0] = Vec3(v, 0, 0);
  s.p.v[1] = Vec3(-v, 0, 0);
  for (int a = 0; a < 3; ++a) s.wall_pos[2 * a] = -20 * R, s.wall_pos[2 * a + 1] = 20 * R;
  s.prm.damping = damping;
  s.prm.dt_safety = 0.02;  // resolve the contact with ~ 1e3 steps
  s.init();
  return s;
}

// Total energy at the time t of the last force evaluation: leapfrog stores v(t + dt/2), so v(t) = v - dt/2 F/m
// (undamped); the overlaps of the contact views are those at x(t).
double energy(const Simulation& s) {
  double e = 0;
  for (size_t k = 0; k < s.p.size(); ++k) {
    const Vec3 v = s.p.v[k] - 0.5 * s.dt / s.mass(k) * s.p.f[k];
    const Vec3 w = s.p.w[k] - 0.5 * s.dt / s.inertia(k) * s.p.t[k];
    e += 0.5 * s.mass(k) * v.squaredNorm() + 0.5 * s.inertia(k) * w.squaredNorm();
  }
  // Hertz elastic energy of each contact: (8/15) E* sqrt(R*) U^{5/2}
  const double Es = G / (1 - nu);
  s.for_each_contact([&](const Simulation::ContactView& c) {
    const double Rs = s.p.r[c.i] * s.p.r[c.j] / (s.p.r[c.i] + s.p.r[c.j]);
    e += 8.0 / 15.0 * Es * std::sqrt(Rs) * std::pow(c.overlap, 2.5);
  });
  return e;
}
}  // namespace

TEST(Collision, HertzHeadOnPeakForceContactTimeRestitution) {
  const double v = 0.5;
  Simulation s = two_spheres(v, 0.0);
  const double m = s.mass(0), ms = m / 2, Rs = R / 2, Es = G / (1 - nu), vr = 2 * v;
  // Johnson (1985) eq 11.24-11.26: delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^{2/5}, t_c = 2.9432 delta_max / v
  const double dmax = std::pow(15 * ms * vr * vr / (16 * Es * std::sqrt(Rs)), 0.4);
  const double fmax = 4.0 / 3.0 * Es * std::sqrt(Rs) * std::pow(dmax, 1.5);
  const double tc = 2.9432 * dmax / vr;
  double fpeak = 0, t_in = -1, t_out = -1;
  for (int k = 0; k < 200000 && t_out < 0; ++k) {
    s.step();
    const double f = s.p.f[0].norm();
    fpeak = std::max(fpeak, f);
    if (f > 0 && t_in < 0) t_in = s.time;
    if (f == 0 && t_in > 0) t_out = s.time;
  }
  ASSERT_GT(t_out, 0);
  // Tolerances: the force is sampled at discrete steps (dt ~ t_c / 700): peak within 1e-4, time within 2 dt.
  EXPECT_NEAR(fpeak / fmax, 1.0, 1e-4);
  EXPECT_NEAR(t_out - t_in, tc, 2 * s.dt + 1e-4 * tc);
  const double e = -(s.p.v[0].x() - s.p.v[1].x()) / vr;
  EXPECT_NEAR(e, 1.0, 1e-6);  // leapfrog is symplectic: restitution 1 up to O(dt^2) energy error
}

TEST(Collision, EnergyConservedWithoutDamping) {
  Simulation s = two_spheres(0.8, 0.0);
  const double e0 = energy(s);
  // Leapfrog conserves a shadow energy: the measured energy oscillates by O((omega dt)^2), omega = pi / t_c.
  const double ms = s.mass(0) / 2, Es = G / (1 - nu), vr = 1.6;
  const double tc = 2.9432 * std::pow(15 * ms * vr * vr / (16 * Es * std::sqrt(R / 2)), 0.4) / vr;
  const double tol = std::pow(kPi * s.dt / tc, 2);
  double emax = 0, emin = 1e300;
  for (int k = 0; k < 6000; ++k) {
    s.step();
    const double e = energy(s);
    emax = std::max(emax, e);
    emin = std::min(emin, e);
  }
  EXPECT_LT((emax - emin) / e0, tol);
  EXPECT_NEAR(energy(s) / e0, 1.0, tol);  // after separation: pure kinetic, restored
}

TEST(Collision, LocalDampingNeverAddsEnergy) {
  Simulation s = two_spheres(0.8, 0.6);
  const double e0 = energy(s);
  const double tol = 1e-4;  // >= the (pi dt / t_c)^2 ~ 6e-5 integration oscillation measured undamped above
  double elast = e0;
  for (int k = 0; k < 6000; ++k) {
    s.step();
    elast = energy(s);
    EXPECT_LE(elast, e0 * (1 + tol));  // never a gain beyond the integration error
  }
  EXPECT_LT(elast, 0.9 * e0);  // and it dissipates
}

TEST(Collision, ObliqueSlidingImpactOnWallSpin) {
  // Sphere hits the low-z wall with v_n, v_t = 2 v_n, mu = 0.1: it slides throughout (v_t / v_n > 7 mu).
  // Impulse theory with e = 1: dv_t = -2 mu v_n, d omega = 5 mu v_n / R.
  Simulation s;
  s.materials[0] = Material{"grain", G, nu, 0.1, rho};
  s.wall_material.mu = 0.1;
  s.p.add(0, Vec3(0, 0, 1.01 * R), R, 0);
  const double vn = 0.5;
  s.p.v[0] = Vec3(2 * vn, 0, -vn);
  for (int a = 0; a < 3; ++a) s.wall_pos[2 * a] = (a == 2 ? 0 : -50 * R), s.wall_pos[2 * a + 1] = 50 * R;
  s.prm.damping = 0;
  s.prm.dt_safety = 0.02;
  s.init();
  bool touched = false;
  for (int k = 0; k < 100000; ++k) {
    s.step();
    if (s.wall_force[4] > 0) touched = true;
    if (touched && s.wall_force[4] == 0) break;
  }
  ASSERT_TRUE(touched);
  // Tolerance 2 %: the initial elastic (Mindlin) phase before gross sliding and the r - U/2 lever arm.
  EXPECT_NEAR(s.p.v[0].x(), 2 * vn - 2 * 0.1 * vn, 0.02 * 0.2 * vn);
  EXPECT_NEAR(s.p.w[0].y(), 5 * 0.1 * vn / R, 0.02 * 5 * 0.1 * vn / R);
  EXPECT_NEAR(s.p.v[0].z(), vn, 1e-6 * vn);  // frictionless normal restitution 1
}
