// Run-time guards (issue 15): a state that is no longer physics stops the run with a diagnosis instead of
// running on and writing NaN, and a signal stops it cleanly. run_stage() checks the state at every completion
// check (check_physical) and the interrupt flag after every step; both throw, and the caller (app/jobs.cpp)
// writes the last good state and marks the outputs.
#pragma once
#include <atomic>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace cp {

class Simulation;
struct State;

struct GuardLimits {
  bool enabled = true;
  // Pair or wall overlap / radius of the smaller grain. Hertz theory (paper eq 3) assumes U << R, but crushing
  // runs legitimately go far past it: fines below the comminution limit cannot break and are squeezed between
  // large grains, and the fragments of a split under load are pressed into each other. Measured maxima (issue 15):
  // 0.53 on the golden tiny crushing run to 45 MPa (two fragments of one 1->14 split), 0.46 on the small specimen
  // along A-B-C (50 MPa). At 1.0 the smaller grain's centre has reached the other's surface: a collapse, not a
  // soft contact (interpenetration of soft grains under 500 MPa passes it within a few thousand steps).
  double max_overlap = 1.0;
  // Wall stress above which the specimen has collapsed [Pa]: 100 GPa, the order of the grains' own modulus.
  double max_stress = 1e11;
  // A must_reach stage that ends at max_steps with a stress axis off its target by more than this fraction
  // (stage tolerances are 0.05-2 %: 5 % is a servo that has lost its target, not a slow one).
  double servo_tol = 0.05;
  // A copy of the state is kept at a passed check at most every snapshot_steps steps, as the last good state
  // (0: never; the solver alone does not need it, a job that writes it on a fault does).
  uint64_t snapshot_steps = 0;
};

// A state outside physics: the step, the grain (UINT64_MAX: none) and the quantity, and, when the stage kept
// one, the last state that passed the guards (with its hook's saved state, e.g. the crushing counters).
struct RunFault : std::runtime_error {
  RunFault(const std::string& what, uint64_t step_, uint64_t grain_, std::string quantity_)
      : std::runtime_error(what), step(step_), grain(grain_), quantity(std::move(quantity_)) {}
  uint64_t step;
  uint64_t grain;
  std::string quantity;
  std::shared_ptr<const Simulation> last_good;
  std::vector<double> last_good_hook;
};

// SIGINT / SIGTERM: the handler only sets the flag; the step in progress finishes and run_stage throws.
struct Interrupted : std::runtime_error {
  Interrupted(const std::string& what, int sig) : std::runtime_error(what), signal(sig) {}
  int signal;
};

// The signal number asked for (0: none). request_interrupt is async-signal-safe (a lock-free atomic store).
void request_interrupt(int sig);
int interrupt_requested();
void clear_interrupt();  // tests
// Install the SIGINT/SIGTERM handlers (a second signal of either kind then kills at once, the default action).
void install_interrupt_handlers();

// Throws RunFault when a value is not finite (positions, velocities, spins, forces, walls, stresses), a grain
// has left the box (its centre more than its radius beyond an acting wall), an overlap exceeds max_overlap, a
// wall stress exceeds max_stress, the box has inverted or the porosity is outside (0, 1).
void check_physical(const Simulation& sim, const State& s);

}  // namespace cp
