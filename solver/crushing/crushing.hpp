// Grain crushing (Ciantia et al. 2015, 2016 §2.1–2.3) as a step hook of the solver.
// After each step (every check_interval steps) in ModelMode::Reference only, every grain–grain and grain–wall
// contact is tested with the Russell–Muir Wood criterion (criterion.hpp); failed grains are replaced by the
// fragments of a split pattern (splits.hpp). The non-crushable and elastic probe models never crush.
//
// Decisions (model-parameters.md §4 leaves them open):
//  - the force tested is the normal contact force F_n = force . n (eq 5 is the Hertz radius of a normal load);
//  - both grains of one contact may break in the same step; a grain breaks at most once per step;
//  - failed grains are processed in ascending id order (fragment ids, and so all later draws, are then
//    independent of memory order and thread count); with max_breaks_per_step = K, the K most overloaded grains
//    (largest F/F_lim, ties by id) break and the others are tested again next check;
//  - wall contacts count by default (walls_crush), with r' = r_ball and E' of eq 7 with the wall's modulus
//    (a rigid wall gives E' = E/(1 - nu^2));
//  - fragments keep the mother's velocity, spin and material, get generation + 1, fresh ids (sim.next_id++),
//    fresh strength draws, and no contact history (histories are keyed by id); they are placed tangent to the
//    mother's surface (fragment_inset = 0), so they inherit its overlaps with its neighbours;
//  - grains with diameter < min_diameter (comminution limit) never break.
// Cascade note: with the "global" orientation, a grain failing at a wall (or at a contact along a split axis)
// leaves an axis fragment with the mother's overlap; it then carries sqrt(0.414) of the force against ~0.38 of
// the limit (eq 2 with m = 10) and fails on the next check, down to min_diameter. The default "random"
// orientation makes that exact alignment improbable; with "global", set min_diameter.
// Masses here are true masses (material density, no density scaling).
#pragma once
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "solver/crushing/grading.hpp"
#include "solver/crushing/splits.hpp"
#include "solver/io/checkpoint.hpp"
#include "solver/simulation.hpp"

namespace cp {

struct CrushParams {
  // Mean strength at d0 [Pa] (paper eq 2) and the spread: calibrated with mu to the paper's Table 2 (mid
  // specimen; verification/calibration/README.md).
  double sigma_lim0 = 7.6472e8;
  double d0 = 2e-3;            // reference diameter of eq 2 [m]
  double m = 10;               // Weibull-like size-effect modulus of eq 2 [-]
  double var = 0.275;          // coefficient of variation of the (parent) normal law of sigma_lim [-]
  double truncation = 2.0;     // the normal is truncated at |z| <= truncation standard deviations (criterion.hpp)
  std::string split = "14";    // "14" | "57" | "delete"
  // Fragments scaled by (1 - fragment_inset) about the mother's centre [-], in [0, 0.5): they stay tangent to
  // each other but keep a gap fragment_inset R from the mother's surface, so they do not inherit its contact
  // overlaps (delta < fragment_inset R). 0 = the paper's inscribed tangent spheres (§2.3). Why it exists: the
  // 57-ball avalanches of Figs 10-11 (issue 11; split_test.hpp measures the overlaps' effect). Mass loss
  // becomes 1 - retained (1 - inset)^3.
  double fragment_inset = 0;
  SplitOrientation orientation = SplitOrientation::Random;  // see the cascade note above
  // Grains finer than this never break [m]: a comminution limit (Ciantia et al. 2015). Without one, a mother
  // failing in a dense packing hands its overlaps to fragments whose limit force is ~0.75 of its own (size
  // effect x smaller r'), so they fail at once, and so on: a mid trial with var 0.35 ran from 32 000 to 2 million
  // grains in one check. 0.05 mm lets second-generation fragments of grains >= 0.12 mm break (the paper's
  // Table 2 has third-generation grains) but stops the cascade there.
  double min_diameter = 0.05e-3;
  uint64_t check_interval = 1; // steps between criterion checks
  bool walls_crush = true;     // grain–wall contacts can break grains
  uint64_t max_breaks_per_step = std::numeric_limits<uint64_t>::max();
  void validate() const;       // throws InputError
};

struct CrushEvent {
  uint64_t step = 0;
  double time = 0;
  uint64_t id = 0;            // mother id
  int32_t generation = 0;     // mother's generation
  Vec3 x = Vec3::Zero();      // mother centre
  double radius = 0;          // mother radius
  double force = 0;           // normal force that failed it [N] (NaN for forced breaks, break_grains)
  double limit_force = 0;     // F_lim at that contact [N] (NaN for forced breaks)
  double mother_mass = 0;     // [kg]
  double mass_lost = 0;       // mother_mass (1 - retained volume fraction) [kg]
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // orientation of the split
};

class CrushModel : public StepHook {
 public:
  explicit CrushModel(CrushParams prm);
  const CrushParams& params() const { return prm_; }
  const SplitPattern& pattern() const { return *pattern_; }

  // Draw sigma_lim (eq 2) for every grain whose strength is 0. Called by after_step on its first run too.
  void assign_strengths(Simulation& sim) const;
  double draw(const Simulation& sim, uint64_t id, double radius) const;

  void after_step(Simulation& sim) override;

  // Per grain, its contact with the largest F/F_lim (eqs 1 + 5): {ratio, F, F_lim}, in a total order so that
  // the same contact is chosen whatever the contact order. only_failing: contacts with F < F_lim are skipped
  // (the step hook's test; ratio 0 then means "intact"). Grains finer than min_diameter get ratio 0.
  struct Worst { double ratio = 0, force = 0, limit = 0; };
  std::vector<Worst> worst_contacts(const Simulation& sim, bool only_failing) const;
  // The grains with a failing contact (F >= F_lim) and their worst one, by ascending grain index: the entries
  // of worst_contacts(sim, true) with ratio > 0, found in one pass over the contacts (each pair's normal force
  // computed once for both grains, E' once per pair of materials), split among the threads. The step hook's test.
  std::vector<std::pair<size_t, Worst>> failing_contacts(const Simulation& sim) const;
  uint64_t event_count() const override { return total_events_; }
  std::vector<double> saved_state() const override { return save(); }
  // Break the grains with these ids now, whatever their strength (the "pure crushing" probe, paper §4.3).
  // Unknown ids are ignored. Returns the number broken.
  size_t break_grains(Simulation& sim, const std::vector<uint64_t>& ids);

  const std::vector<CrushEvent>& events() const { return events_; }
  void clear_events() { events_.clear(); }
  void set_events(std::vector<CrushEvent> e) { events_ = std::move(e); }  // a resumed path (the counters: restore())
  uint64_t total_events() const { return total_events_; }
  double mass_lost() const { return mass_lost_; }
  // Events counted by the mother's generation (index 0: original grains broke).
  const std::vector<uint64_t>& events_by_generation() const { return by_gen_; }

  // Counters and the strength law the grains' strengths were drawn with (strengths live in Particles::strength,
  // events are a log): [2, strengths_assigned, total_events, mass_lost, n_gen, by_gen..., sigma_lim0, d0, m, var,
  // truncation]. restore() also reads version 1 (without the strength law).
  std::vector<double> save() const;
  void restore(const std::vector<double>& s);  // throws InputError on a malformed vector
  // The strength law recorded in a saved vector (version 2; false for version 1): sigma_lim0, d0, m, var, truncation.
  static bool saved_strength_law(const std::vector<double>& s, CrushParams& out);
  // A saved vector as the checkpoint's /extra/crushing, each entry labelled with its name and unit (version 1 or 2;
  // a malformed vector is stored unlabelled).
  static CheckpointArray saved_array(const std::vector<double>& s);

 private:
  struct Candidate { uint64_t id; size_t index; double force, limit; };
  // Logs the events and makes the fragments; the particle set changes through Simulation::replace_particles.
  void apply(Simulation& sim, std::vector<Candidate> c);

  CrushParams prm_;
  const SplitPattern* pattern_;
  bool assigned_ = false;
  std::vector<CrushEvent> events_;
  uint64_t total_events_ = 0;
  double mass_lost_ = 0;
  std::vector<uint64_t> by_gen_;
};

// The [crushing] section of job and campaign files: whether grains break, the model, the grading bookkeeping of
// I_G, fragment mass scaling and, for a state read from a checkpoint, whether its strengths are drawn anew.
struct CrushingSpec {
  bool enabled = false;                // a [crushing] section enables crushing unless it says enabled = false
  CrushParams params;
  GradingParams grading;
  bool fragment_mass_scaling = true;   // see apply_fragment_mass_scaling
  bool redraw_strengths = false;       // from a checkpoint: every grain's strength drawn anew from `params`
};
// Fragment mass scaling (SolverParams::mass_floor_radius): with crushing and fragment_mass_scaling, fragments keep
// the Rayleigh time of the smallest grain present now, unless a floor is already set. Returns whether it set one.
bool apply_fragment_mass_scaling(Simulation& sim, const CrushingSpec& c);

// Grains per generation (Table 2 of the paper: 1st generation = never broken, 2nd = fragments, ...).
std::vector<uint64_t> particles_by_generation(const Particles& p);
// Solid mass of the grains present (material density, no density scaling) [kg].
double solid_mass(const Simulation& sim);

}  // namespace cp
