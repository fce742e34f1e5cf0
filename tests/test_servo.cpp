// Boundary program: servo-controlled isotropic confinement and strain-controlled walls.
#include <gtest/gtest.h>

#include "tests/test_util.hpp"

using namespace cp;

TEST(Servo, ReachesIsotropicTargetWithinOnePercent) {
  Simulation s = cp::testing::confined_specimen(300, 2e6, 21);
  Stage hold = isotropic_stage(2e6, -1, 40000);
  const auto r = s.run_stage(hold);
  EXPECT_TRUE(r.converged) << r.reason;
  const State m = s.measure();
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(m.stress[a] / 2e6, 1.0, 0.01);
  EXPECT_GT(m.coordination, 4.0);  // a mechanically stable packing, not a gas
  EXPECT_LT(m.porosity, 0.45);
}

TEST(Servo, StrainControlMovesWallsAsPrescribed) {
  Simulation s = cp::testing::confined_specimen(300, 1e6, 22);
  const double Lz0 = s.length(2), Lx0 = s.length(0);
  Stage st;
  st.axis[2].mode = AxisControl::Mode::Strain;
  st.axis[2].rate = 5.0;  // 1/s, compression
  st.max_steps = 2000;
  st.min_steps = 2000;
  s.run_stage(st);
  // dL/dt = -rate L  =>  L = L0 (1 - rate dt)^n  (explicit update of the wall positions each step)
  const double expect = Lz0 * std::pow(1 - 5.0 * s.dt, 2000);
  EXPECT_NEAR(s.length(2) / expect, 1.0, 1e-12);  // round-off of 2000 position updates
  EXPECT_EQ(s.length(0), Lx0);                     // fixed axes do not move
  EXPECT_GT(s.wall_stress(2), 1e6);                // and the specimen resists
}
