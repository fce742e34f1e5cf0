// Static branching of a split (issue 11, the 57-ball avalanches of Figs 10-11): break one grain of a state
// alone, evaluate the contact forces once with nothing moved (fragments inherit the mother's overlaps with its
// neighbours: splits.hpp places them tangent to its surface), and count the grains that now fail the criterion
// (eqs 1, 5-7) and did not before. The mean count over the grains closest to failing is the split's immediate
// branching ratio: near or above 1, one event sets off the next before the packing can relax.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "solver/crushing/crushing.hpp"

namespace cp {

struct SplitBranching {
  uint64_t id = 0;              // the grain broken
  double radius = 0;
  double ratio_before = 0;      // its max F/F_lim before (proximity.hpp)
  uint32_t fragments_failing = 0;  // its fragments with F >= F_lim at once
  uint32_t others_failing = 0;     // other grains newly at F >= F_lim (its former neighbours)
  double max_ratio_others = 0;     // largest F/F_lim over the other grains after the split
  // With steps > 0: the same counts over every step of a hold of that many steps after the split (the solver's
  // control as in the state; no crushing): a grain counts once, at whatever step it first reaches F >= F_lim.
  // The crushing hook checks every check_interval steps, so these are what check_interval = 1 would see.
  uint32_t fragments_failing_window = 0, others_failing_window = 0;
  uint32_t others_failing_end = 0;  // other grains newly at F >= F_lim at the hold's last step (check_interval = steps)
};

// The n grains of largest F/F_lim (ties by id) broken one at a time with `crush`'s pattern and orientation.
// `sim` needs forces (compute_forces()) and strengths; it is not changed.
std::vector<SplitBranching> split_branching(const Simulation& sim, const CrushModel& crush, size_t n, uint64_t steps = 0);

}  // namespace cp
