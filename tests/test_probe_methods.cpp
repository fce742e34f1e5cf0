// Alternative strain decompositions (paper §4.3): load–unload (§3.2, Fig. 8) and pure crushing (Fig. 9,
// eq 15), on a 300-grain specimen at 1 MPa whose grains start breaking near 1.5 MPa.
#include <gtest/gtest.h>

#include <cstdio>

#include "probes/methods.hpp"
#include "tests/test_util.hpp"

using namespace cp;

namespace {
const Simulation& specimen() {
  static const Simulation s = cp::testing::confined_specimen(300, 1e6, 31);
  return s;
}
// sigma_lim0 = 5e8 Pa (tests/test_crushing.cpp uses 6e8 for first events near 1.5 MPa): no grain is over its
// limit at 1 MPa, 5-10 break when sigma_z rises by 0.5 MPa (alpha = 90 deg, |ds| = 0.5 p).
CrushParams crush() { return cp::testing::test_crush_params(5e8); }
ProbeSpec spec(double alpha, double mag) {
  ProbeSpec p;
  p.alpha_deg = alpha;
  p.magnitude = mag;
  p.ramp_steps = 2000;
  p.max_hold_steps = 60000;
  return p;
}
void print(const char* what, const Strain3& e) {
  std::printf("%-28s de_r %+.4e  de_z %+.4e\n", what, Rendulic::of(e).r, e[2]);
}
}  // namespace

TEST(LoadUnload, ElasticModelRecoversEverything) {
  const LoadUnloadResult r = run_load_unload(specimen(), spec(90, 0.05), ModelMode::Elastic);
  EXPECT_TRUE(r.load.equilibrated && r.unload.equilibrated);
  EXPECT_EQ(r.load.sliding_contacts_max, 0u);
  print("elastic load", r.load.dstrain);
  print("elastic residual", r.residual);
  // No sliding and no crushing: the residual is only the servo's stop error (stress_tol = 2 % of |ds| on the
  // way back, i.e. up to ~2 % of |de|) plus contacts opened and re-closed at another overlap.
  EXPECT_LT(Rendulic::of(r.residual).norm(), 0.05 * Rendulic::of(r.load.dstrain).norm());
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(r.recovered()[a] + r.residual[a], r.load.dstrain[a], 1e-18);
}

TEST(LoadUnload, DecompositionWithCrushing) {
  const CrushModel hook(crush());
  const LoadUnloadDecomposition d = run_load_unload_decomposition(specimen(), spec(90, 0.5), &hook);
  std::printf("events: load %llu unload %llu; noncrushable %llu\n", (unsigned long long)d.ref.load.crush_events,
              (unsigned long long)d.ref.unload.crush_events, (unsigned long long)d.ep.load.crush_events);
  print("de (load, ref)", d.ref.load.dstrain);
  print("de_p (residual, ref)", d.de_p());
  print("de_pu (residual, noncrush)", d.de_pu());
  print("de_pc = de_p - de_pu", d.de_pc());
  EXPECT_GT(d.ref.load.crush_events, 0u);
  EXPECT_EQ(d.ep.load.crush_events + d.ep.unload.crush_events, 0u);
  EXPECT_TRUE(d.ref.load.equilibrated && d.ep.load.equilibrated);
  EXPECT_TRUE(d.ref.unload.equilibrated && d.ep.unload.equilibrated);
  // eq 13 closes by construction; crushing adds compressive (irrecoverable) axial strain.
  for (int a = 0; a < 3; ++a) EXPECT_EQ(d.de_pc()[a], d.de_p()[a] - d.de_pu()[a]);
  EXPECT_GT(d.de_p()[2], d.de_pu()[2]);
  EXPECT_GT(Rendulic::of(d.de_p()).norm(), 0.0);
}

TEST(PureCrushing, IdentityOfEquation15) {
  // Eq 15 holds for the paper's model only approximately (§4.3: "crushing events are not simultaneous"): the
  // grains break in the initial state instead of at the stress where they failed, fragments that broke again
  // in the probe are not re-broken, and with 5-10 events in 300 grains each collapse is a large share of the
  // response. The error of one realization is therefore chaotic: over seeds 31-36 it was 0.13-0.47 (mean 0.25)
  // before the solver's summation order changed and 0.26-0.41 (mean 0.33) after. So the test asserts what must
  // hold in every realization (adding de_pc moves de_ep towards de) and bounds the mean of four seeds at 0.45
  // (the largest single value seen), which a wrong set of broken grains or a wrong strain would exceed.
  auto norm = [](const Strain3& e) { return Rendulic::of(e).norm(); };
  double mean = 0;
  const int seeds[] = {31, 32, 33, 34};
  for (int seed : seeds) {
    const Simulation s = cp::testing::confined_specimen(300, 1e6, seed);
    const PureCrushingResult r = run_pure_crushing(s, spec(90, 0.5), crush());
    Strain3 miss;
    for (int a = 0; a < 3; ++a) miss[a] = r.ref.dstrain[a] - r.ep.dstrain[a];
    const double without = norm(miss) / norm(r.ref.dstrain);
    std::printf("seed %d: ref events %llu, broken at once %zu, re-broken fragments skipped %zu, error %.3f (without de_pc %.3f)\n",
                seed, (unsigned long long)r.ref.crush_events, r.broken.size(), r.not_in_state, r.error(), without);
    print("de (ref)", r.ref.dstrain);
    print("de_ep + de_pc", r.sum());
    ASSERT_GT(r.broken.size(), 0u);
    EXPECT_EQ(r.pc.crush_events, r.broken.size());
    EXPECT_TRUE(r.ref.equilibrated && r.ep.equilibrated && r.pc.equilibrated);
    EXPECT_LT(r.error(), without) << "seed " << seed;
    mean += r.error() / std::size(seeds);
  }
  EXPECT_LT(mean, 0.45);
}

TEST(PureCrushing, ProbedVariantBreaksAtTheEndOfTheNonCrushableProbe) {
  // The variant of probes/methods.hpp: the grains of the reference probe broken at sigma + ds, after the
  // non-crushable probe. Its first part must be that probe exactly (same bits as run_probe), and its crushing
  // strain must, like the initial-state variant's, move de_ep towards de in every realization. And it must close
  // eq 15 better than the initial-state variant: the grains break under the stress at which they failed in the
  // reference probe (measured, seeds 31 / 32: error 0.09 / 0.01 against 0.35 / 0.41; the paper does not say at
  // which stress it broke them, its Fig. 9c adds the crushing paths to the elasto-plastic envelope's tips).
  auto norm = [](const Strain3& e) { return Rendulic::of(e).norm(); };
  for (int seed : {31, 32}) {
    const Simulation s = cp::testing::confined_specimen(300, 1e6, seed);
    const PureCrushingResult r = run_pure_crushing(s, spec(90, 0.5), crush());
    ProbeResult ep;
    size_t missing = 0;
    const ProbeResult pc = run_crushing_after_probe(s, spec(90, 0.5), crush(), r.ref, &missing, &ep);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(ep.dstrain[a], r.ep.dstrain[a]) << "seed " << seed << " axis " << a;
    EXPECT_EQ(ep.steps, r.ep.steps);
    EXPECT_EQ(missing, r.not_in_state);
    EXPECT_EQ(pc.crushed_ids, r.broken);
    EXPECT_TRUE(pc.equilibrated);
    Strain3 miss, left;
    for (int a = 0; a < 3; ++a) miss[a] = r.ref.dstrain[a] - r.ep.dstrain[a], left[a] = miss[a] - pc.dstrain[a];
    const double without = norm(miss) / norm(r.ref.dstrain), err = norm(left) / norm(r.ref.dstrain);
    std::printf("seed %d: %zu broken; eq-15 error, broken in the initial state %.3f, at sigma + ds %.3f (without de_pc %.3f); "
                "|de_pc| initial %.3e, probed %.3e, ref - ep %.3e\n",
                seed, r.broken.size(), r.error(), err, without, norm(r.pc.dstrain), norm(pc.dstrain), norm(miss));
    EXPECT_LT(err, without) << "seed " << seed;
    EXPECT_LT(err, r.error()) << "seed " << seed;
  }
}
