// True-triaxial probes and deviatoric-plane envelopes (issue 17, probes/deviatoric.hpp): the basis is orthonormal and
// normal to the hydrostatic axis, a deviatoric probe leaves p unchanged, theta = 0 is the Rendulic triaxial-compression
// direction at fixed p (alpha = 125.26 deg, DC), an elastic isotropic packing answers a deviatoric probe with a nearly
// deviatoric strain along it, and the envelope's deviatoric columns are the projections of its strains.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "probes/deviatoric.hpp"
#include "probes/envelope.hpp"
#include "tests/test_util.hpp"

using namespace cp;

namespace {
using V = std::array<double, 3>;
double dot(const V& a, const V& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V cross(const V& a, const V& b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double circ_diff(double a, double b) { return std::abs(std::remainder(a - b, 360.0)); }
State state_at(double sx, double sy, double sz) {
  State s;
  s.stress = {sx, sy, sz};
  return s;
}
ProbeSpec deviatoric(double theta, double mag) {
  ProbeSpec p;
  p.convention = "deviatoric";
  p.alpha_deg = theta;
  p.magnitude = mag;
  p.ramp_steps = 2000;
  p.max_hold_steps = 30000;
  return p;
}
const Simulation& specimen() {
  static const Simulation s = cp::testing::confined_specimen(300, 1e6, 31);
  return s;
}
}  // namespace

TEST(EnvelopeDeviatoric, BasisIsOrthonormalAndNormalToTheHydrostaticAxis) {
  const V e1 = Deviatoric::e1, e2 = Deviatoric::e2, n = {1, 1, 1};
  EXPECT_NEAR(dot(e1, e1), 1.0, 1e-15);
  EXPECT_NEAR(dot(e2, e2), 1.0, 1e-15);
  EXPECT_NEAR(dot(e1, e2), 0.0, 1e-15);
  EXPECT_NEAR(dot(e1, n), 0.0, 1e-15);
  EXPECT_NEAR(dot(e2, n), 0.0, 1e-15);
  // Right-handed about the hydrostatic axis: e2 = n x e1 (theta counter-clockwise seen from (1,1,1)).
  const V c = cross({1 / std::sqrt(3.0), 1 / std::sqrt(3.0), 1 / std::sqrt(3.0)}, e1);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], e2[k], 1e-15);
  // The documented landmarks: 120 deg x compression, 240 deg y compression, 180 deg axial extension.
  const double s6 = std::sqrt(6.0);
  const V x = Deviatoric::unit(120), y = Deviatoric::unit(240), ext = Deviatoric::unit(180);
  const V xw = {2 / s6, -1 / s6, -1 / s6}, yw = {-1 / s6, 2 / s6, -1 / s6};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(x[k], xw[k], 1e-15);
    EXPECT_NEAR(y[k], yw[k], 1e-15);
    EXPECT_NEAR(ext[k], -e1[k], 1e-15);
  }
  // Any vector is d1 e1 + d2 e2 + vol/3 (1,1,1); unit(theta) projects back to theta, norm 1, vol 0.
  const V v = {3.1e-4, -1.7e-4, 0.6e-4};
  const Deviatoric d = Deviatoric::of(v);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(d.d1 * e1[k] + d.d2 * e2[k] + d.vol / 3, v[k], 1e-19);
  for (double th = 0; th < 360; th += 7.5) {
    const Deviatoric u = Deviatoric::of(Deviatoric::unit(th));
    EXPECT_NEAR(u.norm(), 1.0, 1e-15) << th;
    EXPECT_NEAR(u.vol, 0.0, 1e-15) << th;
    EXPECT_LT(circ_diff(u.angle_deg(), th), 1e-12) << th;
  }
}

TEST(EnvelopeDeviatoric, ProbeLeavesMeanStressUnchanged) {
  const State s = state_at(11.2e6, 11.2e6, 31.5e6);  // an oedometric (K0) state, as point A
  for (const char* of : {"absolute", "p", "sigma1"})
    for (double th = 0; th < 360; th += 15) {
      ProbeSpec p = deviatoric(th, std::string(of) == "absolute" ? 3e5 : 0.01);
      p.magnitude_of = of;
      const V ds = probe_increment(p, s);
      const double mag = probe_magnitude(p, s);
      EXPECT_NEAR(std::sqrt(dot(ds, ds)), mag, 1e-15 * mag) << of << " " << th;
      // Round-off of three products of |ds| with the basis: a few ulp of |ds|.
      EXPECT_LE(std::abs(ds[0] + ds[1] + ds[2]), 4e-16 * mag) << of << " " << th;
    }
}

TEST(EnvelopeDeviatoric, ThetaZeroIsTheRendulicTriaxialCompressionDirection) {
  const State s = state_at(11.2e6, 11.2e6, 31.5e6);
  ProbeSpec r;  // Rendulic: alpha = atan(dsz / dsr) of dsz = -2 dsx, i.e. 180 - atan(sqrt(2)) (DC, 125.26 deg)
  r.alpha_deg = 180.0 - std::atan(std::sqrt(2.0)) * 180.0 / kPi;
  r.magnitude = 0.01;
  const ProbeSpec d = deviatoric(0.0, 0.01);
  const V a = probe_increment(r, s), b = probe_increment(d, s);
  const double mag = probe_magnitude(d, s);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], b[k], 1e-15 * mag) << k;
  EXPECT_EQ(b[0], b[1]);  // axisymmetric
  EXPECT_GT(b[2], 0.0);   // axial compression
  // and 180 deg is the triaxial extension at fixed p (alpha = 305.26 deg)
  r.alpha_deg += 180.0;
  const V c = probe_increment(r, s), e = probe_increment(deviatoric(180.0, 0.01), s);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], e[k], 1e-15 * mag) << k;
}

TEST(EnvelopeDeviatoric, VectorDirectionIsNormalisedAndAZeroVectorRefused) {
  const State s = state_at(1e6, 2e6, 3e6);
  ProbeSpec p;
  p.convention = "vector";
  p.direction = {1, -2, 0.5};
  p.magnitude = 0.02;
  const V ds = probe_increment(p, s);
  const double mag = probe_magnitude(p, s), n = std::sqrt(dot(p.direction, p.direction));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(ds[k], mag * p.direction[k] / n, 1e-15 * mag);
  p.direction = {0, 0, 0};
  EXPECT_THROW(probe_increment(p, s), InputError);
}

// The elastic model on an isotropically confined 300-grain packing: a deviatoric stress increment gives a strain
// whose volumetric part is small beside its deviatoric part, pointing near the stress direction (isotropic
// elasticity: exactly zero and exactly along). Tolerances from the DEM packing, not from round-off: a 300-grain
// packing has a fabric anisotropy of a few per cent, which couples shear and volume and turns the strain off the
// stress direction, and Hertz contacts are non-linear (stiffness ~ F^{1/3}), so a deviatoric increment of 1 % of
// sigma_1 changes the contact stiffnesses unevenly (second order in |ds|/p). Measured on this packing (seed 31):
// |de_vol| / |de_dev| <= 0.0096 and the direction within 2.2 deg of theta. The bounds, 0.05 and 6 deg (5x and 3x),
// admit another packing's fabric (seed, compiler); a probe leaking 5 % of its strain into volume fails.
TEST(EnvelopeDeviatoric, ElasticIsotropicPackingAnswersWithANearlyDeviatoricStrain) {
  for (double th : {0.0, 60.0, 120.0, 210.0, 300.0}) {
    const ProbeResult r = run_probe(specimen(), deviatoric(th, 0.01), ModelMode::Elastic);
    EXPECT_TRUE(r.equilibrated) << th;
    EXPECT_EQ(r.sliding_contacts_max, 0u) << th;
    const Deviatoric e = Deviatoric::of(r.dstrain);
    std::printf("theta %5.1f: de_vol / |de_dev| = %+.4f, strain direction %.2f deg\n", th, e.vol / e.norm(), e.angle_deg());
    EXPECT_LT(std::abs(e.vol), 0.05 * e.norm()) << th << ": vol " << e.vol << " dev " << e.norm();
    EXPECT_LT(circ_diff(e.angle_deg(), th), 6.0) << th << ": strain direction " << e.angle_deg();
  }
}

TEST(EnvelopeDeviatoric, EnvelopeWritesTheProjectionsOfItsStrains) {
  EnvelopeSpec es;
  es.plane = "deviatoric";
  es.directions = 3;
  es.first_deg = 30;
  es.extra_deg.clear();  // as the job file does for a deviatoric plane without extra_deg
  es.probe = deviatoric(0, 0.01);
  es.probe.convention = "rendulic";  // run_envelope sets "deviatoric" from the plane
  es.threads = 2;
  const Envelope env = run_envelope(specimen(), es, nullptr);
  ASSERT_EQ(env.probes.size(), 3u);
  for (const ParallelProbe& p : env.probes) EXPECT_EQ(p.ref.convention, "deviatoric");
  const ResultsTable t = env.table();
  auto col = [&](const std::string& name) -> const std::vector<double>& {
    const auto it = std::find(t.names.begin(), t.names.end(), name);
    EXPECT_NE(it, t.names.end()) << name;
    static const std::vector<double> none(16, NAN);  // a missing column fails the comparisons, not the test binary
    return it == t.names.end() ? none : t.cols[it - t.names.begin()];
  };
  EXPECT_EQ(std::count(t.names.begin(), t.names.end(), "alpha_sigma_deg"), 0);
  EXPECT_EQ(t.attrs.at("plane"), "deviatoric");
  const double want[3] = {30, 150, 270};
  for (size_t k = 0; k < 3; ++k) {
    const ParallelProbe& p = env.probes[k];
    EXPECT_NEAR(col("theta_sigma_deg")[k], want[k], 1e-12);
    const double ds = std::sqrt(dot(p.ref.dsigma, p.ref.dsigma));
    EXPECT_LE(std::abs(col("dsigma_mean")[k]), 1e-15 * ds);
    EXPECT_EQ(col("dsigma_y")[k], p.ref.dsigma[1]);
    // The stress increment's own direction, projected back, is theta.
    EXPECT_LT(circ_diff(Deviatoric::of(p.ref.dsigma).angle_deg(), want[k]), 1e-9);
    const std::pair<const char*, V> comps[5] = {{"ref", p.de()}, {"ep", p.ep.dstrain}, {"e", p.de_e()}, {"pu", p.de_pu()}, {"pc", p.de_pc()}};
    for (const auto& [tag, v] : comps) {
      const std::string s(tag);
      const Deviatoric d = Deviatoric::of(v);
      EXPECT_EQ(col("de_d1_" + s)[k], d.d1) << s;
      EXPECT_EQ(col("de_d2_" + s)[k], d.d2) << s;
      EXPECT_EQ(col("de_dev_" + s)[k], d.norm()) << s;
      EXPECT_EQ(col("theta_de_" + s + "_deg")[k], d.angle_deg()) << s;
      EXPECT_NEAR(col("de_vol_" + s)[k], v[0] + v[1] + v[2], 1e-18) << s;
    }
    // eq 16 in the deviatoric plane: e + pu + pc = total, to round-off.
    EXPECT_NEAR(col("de_d1_e")[k] + col("de_d1_pu")[k] + col("de_d1_pc")[k], col("de_d1_ref")[k], 1e-15);
    EXPECT_NEAR(col("de_vol_e")[k] + col("de_vol_pu")[k] + col("de_vol_pc")[k], col("de_vol_ref")[k], 1e-15);
  }
  // The summary: fits and flows in deviatoric coordinates; flow_directions as flow_direction() of (d1, d2).
  const ResultsTable sm = env.summary();
  EXPECT_EQ(sm.attrs.at("plane"), "deviatoric");
  ASSERT_EQ(sm.names.back(), "flow_vol_ratio");
  std::vector<double> d1, d2, vol;
  for (const ParallelProbe& p : env.probes) {
    const Deviatoric d = Deviatoric::of(p.de());
    d1.push_back(d.d1), d2.push_back(d.d2), vol.push_back(d.vol);
  }
  const FlowDirection fd = flow_direction(d1, d2);
  EXPECT_EQ(sm.cols[7][0], fd.mean_deg);  // component 0: total
  double sv = 0, sm_ = 0, mx = 0;
  for (size_t k = 0; k < 3; ++k) mx = std::max(mx, std::hypot(d1[k], d2[k]));
  for (size_t k = 0; k < 3; ++k)
    if (std::hypot(d1[k], d2[k]) >= 0.1 * mx) sv += vol[k], sm_ += std::hypot(d1[k], d2[k]);
  EXPECT_NEAR(sm.cols[10][0], sv / sm_, 1e-12 * std::abs(sv / sm_));
}
