// The energy ledger (issue 17): where the work done on a specimen goes, step by step, as data. It only observes:
// a run is bit-identical with it on or off (the force loops it needs are separate instantiations, picked outside
// the loops, and every sum it makes is its own, serial, in id order, so it is the same for any thread count).
//
// Per step n (forces at x_n, leapfrog to v_{n+1/2}, x_{n+1}: Simulation::step()):
//   boundary work  W  += sum_walls F_w,n s_w (d_{n-1/2} + d_{n+1/2}) / 2     d: the wall's move over a step, s_w = +1
//                        for a low wall, -1 for a high one (inward); F_w = wall_force (grains on the wall), the
//                        tangential wall forces do no work on the walls' normal motion. The midpoint of the two
//                        moves is the grains' rule: dK = h (F + F_d) . (v_{n-1/2} + v_{n+1/2}) / 2 exactly.
//   kinetic        K   = sum 1/2 m v_{n+1/2}^2 + 1/2 I w_{n+1/2}^2 (the masses the integration uses, scaled)
//   damping        D_d += -h sum F_d . (v_{n-1/2} + v_{n+1/2}) / 2 (+ torques), F_d = -delta |F| sign(v_{n-1/2})
//                        per component (Cundall local damping, solver/damping.hpp): the work the term removes.
//   elastic        E   = sum 2/5 F_n U (Hertz) + |F_t|^2 / (2 k_t) (the law's tangential spring), pairs + walls
//   friction       D_f += sum over sliding contacts of mu F_n x slip, slip = (|F_tr| - mu F_n) / k_t: what the
//                        Coulomb cap removes when it scales the trial force F_tr back to mu F_n (the slider's work;
//                        the spring energy between F_tr and the cap is k_t slip^2 / 2 more, never worked for)
//   tangential history term S += sum (|F_t,old rotated|^2 / (2 k_t,new)) - E_t,n-1: the incremental law is not
//                        hyperelastic: when k_t changes with the overlap (k_t = 8 G* a), or a contact opens with
//                        a shear force, the stored spring energy changes with no work (a source, either sign).
//   body work      W_b += h sum m g . v_bar (gravity; 0 by default). An external_force is not accounted.
//   crushing       D_c += for each broken grain: its contacts' stored energy + its kinetic energy - the fragments'
//                        kinetic energy - the normal elastic energy of the fragments' contacts at their first
//                        evaluation (fragments are placed overlapping); a deleted grain's energy leaves with it.
// Balance: W + W_b + S = dE + dK + D_f + D_d + D_c; closure = the left side minus the right (EnergyBalance).
// The first step after the ledger is switched on only takes the state (E, K, the walls' move): flows count
// from the second step, so every term refers to the same interval.
#pragma once
#include <cstdint>

namespace cp {

struct EnergyTotals {
  // cumulative since the ledger started [J]
  double boundary_work = 0, body_work = 0, tangential_history = 0;
  double friction = 0, damping = 0, crushing = 0;
  // state at the last step [J]
  double elastic_normal = 0, elastic_tangential = 0, kinetic_translational = 0, kinetic_rotational = 0;
  uint64_t steps = 0;  // steps accounted (after the first)
  double elastic() const { return elastic_normal + elastic_tangential; }
  double kinetic() const { return kinetic_translational + kinetic_rotational; }
};

// The balance over an interval: b minus a (a, b: totals of one ledger at two times).
struct EnergyBalance {
  double work = 0, body_work = 0, tangential_history = 0;
  double d_elastic = 0, d_kinetic = 0, friction = 0, damping = 0, crushing = 0;
  uint64_t steps = 0;
  double dissipated() const { return friction + damping + crushing; }
  // W + W_b + S - (dE + dK + D_f + D_d + D_c) [J]
  double closure() const { return work + body_work + tangential_history - (d_elastic + d_kinetic + dissipated()); }
  // closure relative to |W| (NaN when no work was done)
  double closure_relative() const;
};

EnergyBalance energy_balance(const EnergyTotals& a, const EnergyTotals& b);

// The balance's values in one order, by name: what a record of a balance writes and reads (probe records,
// campaign task files), with `steps` after them.
struct EnergyField {
  const char* name;
  double EnergyBalance::*value;
};
inline constexpr EnergyField kEnergyFields[] = {
    {"work", &EnergyBalance::work},           {"body_work", &EnergyBalance::body_work},
    {"tangential_history", &EnergyBalance::tangential_history}, {"d_elastic", &EnergyBalance::d_elastic},
    {"d_kinetic", &EnergyBalance::d_kinetic}, {"friction", &EnergyBalance::friction},
    {"damping", &EnergyBalance::damping},     {"crushing", &EnergyBalance::crushing}};

}  // namespace cp
