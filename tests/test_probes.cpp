// Stress probes (paper §3): the elastic envelope is centred and symmetric and linear in |ds|; the elastic model
// neither slides nor crushes; the parallel decomposition (eqs 12-16) closes.
#include <gtest/gtest.h>

#include "probes/envelope.hpp"
#include "probes/probe_store.hpp"
#include "tests/test_util.hpp"

using namespace cp;

namespace {
const Simulation& specimen() {
  static const Simulation s = cp::testing::confined_specimen(300, 1e6, 31);
  return s;
}
ProbeSpec spec(double alpha, double mag) {
  ProbeSpec p;
  p.alpha_deg = alpha;
  p.magnitude = mag;
  p.ramp_steps = 2000;
  p.max_hold_steps = 30000;
  return p;
}
}  // namespace

TEST(Probe, ElasticEnvelopeIsCentredSymmetricAndLinear) {
  for (double a : {0.0, 90.0, 225.0}) {
    const ProbeResult r = run_probe(specimen(), spec(a, 0.01), ModelMode::Elastic);
    const ProbeResult o = run_probe(specimen(), spec(a + 180.0, 0.01), ModelMode::Elastic);
    const ProbeResult h = run_probe(specimen(), spec(a, 0.005), ModelMode::Elastic);
    EXPECT_TRUE(r.equilibrated && o.equilibrated && h.equilibrated);
    EXPECT_EQ(r.sliding_contacts_max, 0u);
    const double n = std::hypot(r.der(), r.dez());
    // Tolerance 10 % of |de|: Hertz contacts are non-linear (stiffness ~ F^{1/3}: +-1 % stress changes the
    // stiffness by ~0.3 %) and the servo stops within stress_tol = 2 % of |ds|; contact gain/loss adds scatter.
    EXPECT_NEAR(r.der(), -o.der(), 0.1 * n) << a;
    EXPECT_NEAR(r.dez(), -o.dez(), 0.1 * n) << a;
    EXPECT_NEAR(h.der(), 0.5 * r.der(), 0.1 * n) << a;
    EXPECT_NEAR(h.dez(), 0.5 * r.dez(), 0.1 * n) << a;
  }
}

TEST(Probe, DirectionFollowsTheStressIncrement) {
  // An isotropic compression probe (alpha = atan(1/sqrt(2)) in the Rendulic plane, ds_x = ds_z) on an
  // isotropic packing gives a nearly volumetric strain: alpha_de close to the same angle.
  const double iso = std::atan(1.0 / std::sqrt(2.0)) * 180.0 / kPi;
  const ProbeResult r = run_probe(specimen(), spec(iso, 0.01), ModelMode::Elastic);
  EXPECT_NEAR(r.dsigma[0], r.dsigma[2], 1e-9 * std::abs(r.dsigma[2]));
  EXPECT_NEAR(r.alpha_strain_rendulic(), iso, 15.0);  // fabric anisotropy of a 300-grain packing
}

TEST(Probe, ParallelDecompositionCloses) {
  EnvelopeSpec es;
  es.directions = 4;
  es.first_deg = 45;
  es.probe = spec(0, 0.01);
  es.threads = 2;
  const Envelope env = run_envelope(specimen(), es, nullptr);
  for (const auto& p : env.probes) {
    const auto e = p.de_e(), pu = p.de_pu(), pc = p.de_pc(), t = p.de();
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(e[c] + pu[c] + pc[c], t[c], 1e-15);  // eqs 12-16, round-off
    // Without a crushing model the reference and non-crushable probes are the same run: bit-identical.
    for (int c = 0; c < 3; ++c) EXPECT_EQ(p.ref.dstrain[c], p.ep.dstrain[c]);
    EXPECT_EQ(p.el.sliding_contacts_max, 0u);
  }
  const ResultsTable t = env.table();
  ASSERT_EQ(t.cols[0].size(), 5u);  // 4 regular directions + DC (the default extra direction), ascending
  const std::vector<double> want = {45, 125.26, 135, 225, 315};
  for (size_t k = 0; k < want.size(); ++k) EXPECT_NEAR(t.cols[0][k], want[k], 1e-12);
}

TEST(Fits, TruncatedCosineRecoversParameters) {
  std::vector<double> a, y;
  for (int k = 0; k < 16; ++k) {
    a.push_back(22.5 * k);
    y.push_back(std::max(0.0, 2.0 * std::cos((22.5 * k - 100.0) * kPi / 180.0) - 0.5));
  }
  const CosineFit f = fit_truncated_cosine(a, y);
  EXPECT_TRUE(f.ok);
  EXPECT_NEAR(f.A, 2.0, 1e-6);
  EXPECT_NEAR(f.a0_deg, 100.0, 1e-4);
  EXPECT_NEAR(f.B, -0.5, 1e-6);
  const FlowDirection fd = flow_direction({std::cos(1.8), 2 * std::cos(1.8)}, {std::sin(1.8), 2 * std::sin(1.8)});
  EXPECT_NEAR(fd.mean_deg, 1.8 * 180 / kPi, 1e-9);
  EXPECT_NEAR(fd.scatter_deg, 0.0, 1e-6);
}

// probe.avalanche_fraction and probe.max_strain (issue 11: the Table-4 probes at the C states ran 64000 steps of a
// crushing runaway, at B1 (above the critical stress ratio) 64000 steps of flow):
// the hold stops once the probe's breakages exceed the fraction of the grains, not equilibrated and marked; a limit
// the probe stays below changes nothing (bit-identical); the mark survives the probe record.
TEST(Probe, AvalancheAndStrainLimitsCutARunawayShort) {
  const Simulation s = cp::testing::confined_specimen(300, 1e6, 7);
  const CrushModel crush(cp::testing::test_crush_params(5e8));
  ProbeSpec p = spec(90, 0.5);
  const ProbeResult off = run_probe(s, p, ModelMode::Reference, &crush);
  ASSERT_GT(off.crush_events, 1u) << "the test needs a probe that breaks more than one grain";
  p.avalanche_fraction = 0.5;  // 150 grains: never reached
  const ProbeResult high = run_probe(s, p, ModelMode::Reference, &crush);
  EXPECT_FALSE(high.avalanche_stopped);
  EXPECT_EQ(high.steps, off.steps);
  EXPECT_EQ(high.crush_events, off.crush_events);
  for (int a = 0; a < 3; ++a) EXPECT_EQ(high.dstrain[a], off.dstrain[a]);
  p.avalanche_fraction = 1.0 / 300;  // more than one event stops the hold at its first check
  const ProbeResult cut = run_probe(s, p, ModelMode::Reference, &crush);
  EXPECT_TRUE(cut.avalanche_stopped);
  EXPECT_FALSE(cut.equilibrated);
  EXPECT_GT(cut.crush_events, 1u);
  EXPECT_EQ(cut.steps, p.ramp_steps + p.check_interval);
  EXPECT_LE(cut.steps, off.steps);
  const std::string path = ::testing::TempDir() + "avalanche_probe.txt";
  save_probe(path, cut);
  ProbeResult back;
  ASSERT_TRUE(load_probe(path, back));
  EXPECT_TRUE(back.avalanche_stopped);
  save_probe(path, off);
  ASSERT_TRUE(load_probe(path, back));
  EXPECT_FALSE(back.avalanche_stopped);
  // probe.max_strain likewise: far above the probe's strain nothing changes; below it the hold stops at its first
  // check, marked.
  p.avalanche_fraction = 0;
  const double e_off = std::sqrt(off.dstrain[0] * off.dstrain[0] + off.dstrain[1] * off.dstrain[1] + off.dstrain[2] * off.dstrain[2]);
  p.max_strain = 10 * e_off;
  const ProbeResult wide = run_probe(s, p, ModelMode::Reference, &crush);
  EXPECT_FALSE(wide.strain_stopped);
  EXPECT_EQ(wide.steps, off.steps);
  for (int a = 0; a < 3; ++a) EXPECT_EQ(wide.dstrain[a], off.dstrain[a]);
  p.max_strain = 0.1 * e_off;
  const ProbeResult flow = run_probe(s, p, ModelMode::Reference, &crush);
  EXPECT_TRUE(flow.strain_stopped);
  EXPECT_FALSE(flow.equilibrated);
  EXPECT_EQ(flow.steps, p.ramp_steps + p.check_interval);
  save_probe(path, flow);
  ASSERT_TRUE(load_probe(path, back));
  EXPECT_TRUE(back.strain_stopped);
  EXPECT_FALSE(back.avalanche_stopped);
  std::remove(path.c_str());
}
