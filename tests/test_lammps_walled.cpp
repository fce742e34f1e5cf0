// Walled compression against stored LAMMPS runs (lammps_refs/walled_compression/ref.txt, made by
// lammps_refs/regenerate.sh; setup in verification/walled.hpp and in.walled_compression): 1000 grains prepared
// by crushprobe (frictionless isotropic servo to 0.5 MPa, n = 0.392), written to LAMMPS, then compressed
// oedometrically in both codes from that same state: z at a true strain rate of 20/s to 1 % (inertial number
// ~3e-4), x and y walls fixed, grain friction 0.35, frictionless rigid walls, no damping in either code.
// Each code runs kSeeds seeds; a seed adds a uniform random velocity of at most 1e-6 m/s per component.
//
// What is compared, and the tolerances:
// - The initial state is regenerated here and must be the one LAMMPS read (checksum in ref.txt): positions
//   to 1e-12 of the box (same arithmetic; -ffp-contract=off). A mismatch means another build or a changed
//   generator: rerun regenerate.sh rather than loosen this.
// - Step 0 (same state, zero histories, forces only): wall stresses to 1e-11 relative (sums in another
//   order; measured 2e-13), coordination exactly.
// - Strain and porosity at every output step are kinematic (prescribed wall motion, constant solid volume):
//   crushprobe shrinks L by (1 - rate dt) per step, LAMMPS's u(t) uses exp(-rate t): the gap is n (rate dt)^2
//   / 2 <= 3.3e-9 at the end -> 2e-8 absolute.
// - Both codes report the forces of the current positions (crushprobe: a copy is evaluated at each output
//   step, as LAMMPS's thermo does; without it crushprobe lags one step, ~115 Pa in sigma_z early on).
// - Wall stresses and coordination along the path, where the trajectories have diverged chaotically: seed
//   means of the two codes, |m_cp - m_lmp| <= k sqrt(s_cp^2/n + s_lmp^2/n) + gap |m_lmp| (+ two contacts, 4/N,
//   for the coordination, a count), with s the seed-to-seed standard deviations, n = kSeeds = 8, k = 4
//   (two-sided t quantile ~1e-3 at ~14 degrees of freedom: 40 correlated comparisons stay at a few % false
//   alarms at worst) and gap = 5e-4, the model gap: LAMMPS takes the contact-point velocity from the full
//   radii, crushprobe from r - U/2 (test_lammps_frozen), which changes the spin part of every tangential
//   increment by U/2R (a few 1e-3 at these stresses); the codes also integrate differently (leapfrog vs
//   velocity Verlet, same positions only without forces).
//   Measured (Dec 2026): seed scatter 0.1 Pa at 0.1 % strain (trajectories not yet diverged) growing to
//   ~100 Pa (1e-4) at 1 %; |m_cp - m_lmp| <= 6e-5 relative up to 0.3 % strain, where it is deterministic
//   (20-400 scatter units: the model gap itself), <= 2.2e-4 (sigma_y at 0.8 %) after; Z within 2 contacts.
//   The pure scatter test (gap 0) fails early; gap 5e-4 is ~2x the largest measured offset.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "verification/walled.hpp"

using cpw::field;
const auto kName = [](int q) { return cpw::field_name(q); };

// (ctest runs every TEST in its own process: the cheap checks of the initial state are kept apart from the
// compression runs, ~25 s, so that they run once.)
TEST(LammpsWalled, SameInitialStateAsLammps) {
  const cpw::Ref ref = cpw::read_ref();
  cp::Simulation s = cpw::prepare();
  const auto cs = cpw::checksum(s);
  const auto& rc = ref.meta.at("checksum");
  ASSERT_EQ(rc.size(), cs.size());
  EXPECT_EQ(rc[0], cs[0]) << "grain count";
  const double L = 2e-3;  // box size scale [m]
  EXPECT_NEAR(cs[1], rc[1], 6e-12 * L * rc[0]) << "position checksum: the regenerated specimen is not the one "
                                                   "LAMMPS read; rerun lammps_refs/regenerate.sh";
  for (int a = 2; a < 5; ++a) EXPECT_NEAR(cs[a], rc[a], 1e-12 * L) << "first grain, axis " << a - 2;
  EXPECT_NEAR(cs[5], rc[5], 1e-14 * rc[5]) << "time step";
  ASSERT_EQ((int)ref.seeds.size(), cpw::kSeeds);
  // Step 0: the same state, zero histories, one force evaluation in each code.
  s.compute_forces();
  const cp::State st = s.measure();
  const cpw::Row c{0, 0, st.stress[2], st.stress[0], st.stress[1], st.porosity, st.coordination};
  for (const auto& [seed, rows] : ref.seeds) {
    const cpw::Row& l = rows.at(0);
    for (int q = 0; q < 3; ++q) EXPECT_NEAR(field(c, q), field(l, q), 1e-11 * std::abs(field(l, q))) << kName(q);
    EXPECT_EQ(c.z, l.z);
    EXPECT_NEAR(c.porosity, l.porosity, 1e-14);
  }
  std::printf("[ lammps ] step 0: sigma_z %.15g vs %.15g Pa, sigma_x %.15g vs %.15g Pa, Z %.4g vs %.4g\n", c.sz,
              ref.seeds.at(1)[0].sz, c.sx, ref.seeds.at(1)[0].sx, c.z, ref.seeds.at(1)[0].z);
}

TEST(LammpsWalled, CompressionAgreesWithinSeedScatter) {
  struct {
    cpw::Ref ref;
    std::vector<std::vector<cpw::Row>> cp;  // per seed
  } r;
  r.ref = cpw::read_ref();
  ASSERT_EQ((int)r.ref.seeds.size(), cpw::kSeeds);
  {
    const cp::Simulation s = cpw::prepare();
    for (int seed = 1; seed <= cpw::kSeeds; ++seed) r.cp.push_back(cpw::compress(s, seed));
  }
  // Strain and porosity: kinematic.
  double worst = 0;
  for (const auto& [seed, rows] : r.ref.seeds) {
    const auto& c = r.cp.at(seed - 1);
    ASSERT_EQ(rows.size(), c.size());
    for (size_t k = 0; k < rows.size(); ++k) {
      EXPECT_EQ(c[k].step, rows[k].step);
      EXPECT_NEAR(c[k].strain, rows[k].strain, 2e-8);
      EXPECT_NEAR(c[k].porosity, rows[k].porosity, 2e-8);
      worst = std::max({worst, std::abs(c[k].strain - rows[k].strain), std::abs(c[k].porosity - rows[k].porosity)});
    }
  }
  std::printf("[ lammps ] strain/porosity: max |crushprobe - LAMMPS| %.3g (final strain %.6g, porosity %.6g)\n", worst,
              r.cp[0].back().strain, r.cp[0].back().porosity);
  // Stresses and coordination: seed statistics.
  const size_t levels = r.cp[0].size();
  std::printf("[ lammps ] strain  | quantity | crushprobe mean (sd) | LAMMPS mean (sd) | diff / allowed\n");
  for (size_t lv = 1; lv < levels; ++lv) {
    for (int q = 0; q < 4; ++q) {
      const cpw::Check c = cpw::check(r.cp, r.ref, lv, q);
      const double diff = c.diff, allowed = c.allowed;
      std::printf("[ lammps ] %.5f | %-7s | %.8g (%.3g) | %.8g (%.3g) | %.3g / %.3g (rel. %.2g)\n", r.cp[0][lv].strain,
                  kName(q), c.cp.mean, c.cp.sd, c.lmp.mean, c.lmp.sd, diff, allowed, diff / std::abs(c.lmp.mean));
      EXPECT_LE(diff, allowed) << kName(q) << " at strain " << r.cp[0][lv].strain;
    }
  }
}
