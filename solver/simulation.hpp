// The DEM solver: spheres between six rigid planar walls, Hertz–Mindlin contacts, Cundall local damping,
// per-axis strain or servo (stress) control. The model is data: particles, materials, solver parameters and
// a boundary program (stages) are values handed to Simulation; the three probe models (reference,
// non-crushable, elastic) are the same solver given a different ModelMode.
#pragma once
#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "solver/contact/hertz_mindlin.hpp"
#include "solver/contact/registry.hpp"
#include "solver/energy.hpp"
#include "solver/guards.hpp"
#include "solver/material.hpp"
#include "solver/particles.hpp"
#include "solver/types.hpp"

namespace cp {

enum class ModelMode { Reference, NonCrushable, Elastic };
const char* to_string(ModelMode m);
ModelMode model_mode_from_string(const std::string& s);  // throws InputError

// Instruction set of the vectorised pair and wall loops. Every variant gives the same bits (IEEE lane
// arithmetic, no contraction); the default is best_kernel_isa(): the fastest on this CPU, measured once per
// process (kernel_calibration(); CRUSHPROBE_KERNEL=baseline|avx2|avx512 names it instead).
enum class KernelIsa { Baseline, Avx2, Avx512 };
const char* to_string(KernelIsa isa);
bool kernel_isa_supported(KernelIsa isa);
struct KernelCalibration {
  KernelIsa chosen = KernelIsa::Baseline;
  double seconds[3] = {0, 0, 0};  // best time of the calibration batch per instruction set (0: not measured)
  const char* source = "";        // "measured" or "CRUSHPROBE_KERNEL"
};
const KernelCalibration& kernel_calibration();
KernelIsa best_kernel_isa();

struct SolverParams {
  double damping = 0.6;          // Cundall local damping coefficient delta (paper §4.5)
  double dt_safety = 0.2;        // dt = dt_safety * Rayleigh time of the smallest grain
  double density_scale = 1.0;    // mass scaling factor (quasi-static speed-up); written into every output
  double skin = 0.0;             // Verlet skin [m]; 0: 0.2 x the smallest radius of the original grains (generation 0)
  int threads = 1;               // OpenMP threads (results are bit-identical for any value)
  uint64_t seed = 12345;         // seed of every counter-based random stream
  double servo_alpha = 0.5;      // PFC servo relaxation factor (model-parameters.md §6)
  double servo_max_rate = 20.0;  // cap of the servo wall speed, as a strain rate [1/s]
  double gravity = 0.0;          // weightless grains by default (paper §4.1); g along -z [m/s2]
  ModelMode mode = ModelMode::Reference;
  double elastic_mu = 1e20;      // friction used by the elastic model: sliding cannot occur
  // Selective mass scaling of fragments: grains smaller than mass_floor_radius get their density scaled by
  // (mass_floor_radius / r)^2, so their Rayleigh time equals that of a grain of that radius and crushing does
  // not shrink the time step (quasi-static runs only; written into outputs). 0 = off.
  double mass_floor_radius = 0;
  // Every sort_interval neighbour builds (and at the first), the particles are put in spatial order (cell of
  // the neighbour grid, then id), so that each thread's contiguous block of particles is a slab of the
  // specimen and its partners mostly its own (cache locality, no cross-core traffic). Results do not depend on
  // memory order (sums are in id order), so this changes speed only. 0 = never (particle indices then stay
  // those given to the solver; ids are the stable handle either way).
  int sort_interval = 20;
  // The contact law: a key of the registry (solver/contact/registry.hpp), config [contact] law. The default is the
  // paper's PFC form; "lammps_mindlin" / "lammps_mindlin_force" reproduce LAMMPS GRANULAR to round-off.
  std::string contact_law = "hertz_mindlin";
};

// Which walls act and how (LAMMPS interop). The default is the paper's box: six planes, each acting on every
// grain it overlaps (s < r). LAMMPS `fix wall/gran ... xplane lo hi` is one pair of planes of which only the
// nearer acts on a grain (nearer_only; a tie goes to the high plane), and it touches at s = r already
// (touch_at_zero); `xplane lo NULL` is one half-space (the other plane inactive); `fix wall/gran/region` on a
// plane region touches at s < r, each plane on its own.
struct WallSet {
  std::array<bool, 6> active{true, true, true, true, true, true};
  std::array<bool, 3> nearer_only{};
  std::array<bool, 6> touch_at_zero{};
  bool is_default() const { return *this == WallSet{}; }
  bool operator==(const WallSet&) const = default;
};

// Control of one axis (both walls move symmetrically). Compression positive.
struct AxisControl {
  enum class Mode { Fixed, Strain, Stress, Velocity };
  Mode mode = Mode::Fixed;
  double rate = 0.0;       // Strain: axial strain rate [1/s], compression positive
  double target = 0.0;     // Stress: target normal stress at the end of the ramp [Pa]
  double start = -1.0;     // Stress: ramp start [Pa]; < 0 means "the stress when the stage starts"
  double speed = 0.0;      // Velocity: inward speed of each wall of the axis [m/s] (an external controller's)
};

struct Stage {
  std::string name = "stage";
  std::array<AxisControl, 3> axis;
  uint64_t ramp_steps = 0;       // stress targets ramp linearly from start to target over this many steps
  uint64_t min_steps = 0;
  uint64_t max_steps = 1000000;
  double stress_tol = 0.01;      // relative stress error |s - s_t| / s_t on stress axes
  double ufr_tol = 1e-3;         // unbalanced force ratio
  double strain_target = 0.0;    // Strain axes: stop when |axial strain of this stage| reaches it (0: off)
  double friction_override = -1; // >= 0: grain friction during this stage only (e.g. 0 for dense packing)
  double max_rate = -1;          // > 0: servo speed cap of this stage [1/s] (else SolverParams::servo_max_rate)
  uint64_t check_interval = 100; // steps between completion checks / history rows
  // > 0: stop when the stress of stop_axis reaches it (strain-controlled loading). Tested after every step, so a
  // leg stops within one step's stress increment of it (issue 10: a check every few hundred steps overshot by up
  // to 4 %, and the hold that followed unloaded the specimen: an overconsolidated point A).
  double stop_stress = 0;
  int stop_axis = 2;
  // Within stop_band x stop_stress of the stop, the strain rate tapers in proportion to the stress still to go
  // (down to stop_min_rate x the rate): the wall arrives nearly at rest, so the rate-dependent part of the
  // stress is small when it stops and the hold that follows barely relaxes (0.25 % dip without the taper on a
  // 300-grain specimen).
  double stop_band = 0.01;
  double stop_min_rate = 0.05;
  // > 0: the stage converges only once no hook event (crushing) has occurred for this many steps, so that a
  // state handed to probes holds no grain that breaks under any disturbance (quiescent hold).
  uint64_t quiet_steps = 0;
  // > 0: stop (not converged, reason "avalanche: ...") when the particle count exceeds this (a crushing runaway).
  uint64_t max_particles = 0;
  // The stage must reach its targets (issue 15): if it ends at max_steps with a stress axis off its target by more
  // than guard.servo_tol, or short of its stop stress, run_stage throws RunFault (quantity "servo") instead of
  // handing an unfinished state on. Off for stages whose callers judge the outcome (probes, benches).
  bool must_reach = false;
};

struct StageResult {
  bool converged = false;
  uint64_t steps = 0;
  std::string reason;
  // Extremes of the wall stresses over the stage's steps (every step), e.g. a leg's overshoot of its target.
  std::array<double, 3> peak_stress{}, low_stress{};
  double stop_value = 0;            // stress of stop_axis at the step the stop stress was reached
  uint64_t last_event_step = 0;     // stage step of the last hook event (0: none)
  bool avalanche = false;           // stopped by Stage::max_particles
  // While the energy ledger is on (Simulation::set_energy_ledger): the balance over this stage's steps (from the
  // ledger's first step when it started within the stage).
  bool has_energy = false;
  EnergyBalance energy;
};

// A stage in progress (issue 15: a run resumed from a periodic checkpoint continues the stage it was in, bit for
// bit): everything run_stage() keeps besides the Simulation's own state (walls, servo, counters: the checkpoint's).
// `steps` = 0: the stage has not started. after_check, if set, is called after every completion check that does
// not end the stage, with this record up to date: the moment at which the state and the record can be saved
// together, and from which run_stage(stage, on_check, &record) goes on exactly as the uninterrupted stage would.
struct StageProgress {
  uint64_t steps = 0;                 // stage steps done
  std::array<double, 3> start{};      // ramp start stresses [Pa]
  std::array<double, 3> length0{};    // specimen lengths at the stage's start [m] (strain_target)
  uint64_t events_seen = 0;           // hook events at the last check
  StageResult result;                 // the result so far: extremes, last_event_step (reason empty)
  std::function<void(const StageProgress&)> after_check;
};

// A hook run at the end of every step (after integration), with the forces of that step still available
// through for_each_contact / for_each_wall_contact. Grain crushing is such a hook: it changes the particle set
// through Simulation::replace_particles(). Hooks with state must checkpoint it themselves.
class Simulation;
struct StepHook {
  virtual ~StepHook() = default;
  virtual void after_step(Simulation& sim) = 0;
  // Events so far (e.g. breakages): a stage with quiet_steps waits until none has occurred for that long.
  virtual uint64_t event_count() const = 0;
  // The hook's state as a checkpoint's extra array (the last good state of a RunFault); empty: none.
  virtual std::vector<double> saved_state() const { return {}; }
};

// Wall-clock seconds per phase of the step, summed while Simulation::profile points at one (benchmarks:
// where the second thread's time goes). Per thread: fork latency, pair loop, wall loop, wait at the barrier,
// gather + integration (with the wall sums), wait at the join; on the calling thread: the neighbour builds, the
// serial tail of the force evaluation, servo, hook (crushing check) and observer, and the whole step.
struct StepProfile {
  static constexpr int kThreads = 16;
  // halo: the threads' frames (Simulation::Halo), the copies of the block and of the ghosts; barrier: every wait
  // at a barrier inside the step (the frames' and the pair phase's).
  struct alignas(64) Thread { double fork = 0, halo = 0, pairs = 0, walls = 0, barrier = 0, gather = 0, join = 0; };
  std::array<Thread, kThreads> th{};
  double build = 0, tail = 0, servo = 0, hook = 0, observer = 0, total = 0;
  uint64_t steps = 0, builds = 0;
  int threads = 0;
};

// Simulation::Halo::Auto's trials and choice (forces.cpp): in each cycle of kCycle parallel force evaluations, the
// first kTrial use the shared reads and the next kTrial the threads' frames (the first kSkip of each not timed);
// the faster of the two is used for the rest of the cycle.
struct HaloTuner {
  static constexpr uint64_t kCycle = 1024, kTrial = 64, kSkip = 8;
  uint64_t steps = 0, frame_steps = 0;  // parallel evaluations timed, and those that used the frames
  double t[2] = {0, 0};                 // this cycle's trial times (shared, frames)
  bool frames = false;                  // the choice for the rest of the cycle
  bool use(uint64_t k) const;           // frames for evaluation k?
  void record(bool used_frames, double seconds);  // evaluation number `steps` took this long
};

// A snapshot of the macroscopic state (what the history file records).

struct State {
  uint64_t step = 0;
  double time = 0;
  std::array<double, 3> stress{};   // wall stresses [Pa], compression positive
  std::array<double, 3> strain{};   // strains from the reference lengths, compression positive
  std::array<double, 3> length{};   // specimen size
  double porosity = 0, coordination = 0, mech_coordination = 0, ufr = 0, kinetic = 0;
  uint64_t contacts = 0, sliding = 0, particles = 0;
  double mean_stress() const { return (stress[0] + stress[1] + stress[2]) / 3.0; }
};

class Simulation {
 public:
  Particles p;
  std::vector<Material> materials{Material{}};
  WallMaterial wall_material;
  SolverParams prm;

  // Walls: index 2*axis + side (side 0 = low wall, normal +axis; side 1 = high wall, normal -axis).
  std::array<double, 6> wall_pos{};
  std::array<double, 6> wall_vel{};
  std::array<double, 6> wall_force{};   // normal force pushed by the grains onto each wall [N] (>= 0)
  std::array<double, 6> wall_stiff{};   // summed tangent normal stiffness of each wall's contacts [N/m]
  std::array<double, 3> ref_length{};   // strain reference lengths
  WallSet wall_set;                     // which planes act (default: all six)
  // Optional external force on each grain, a function of (id, time of the force evaluation), added after the
  // walls (LAMMPS fix addforce after fix wall/gran). Empty: none. Must be safe to call from several threads.
  std::function<Vec3(uint64_t id, double t)> external_force;
  // Called after every step, after the hook (outputs at step intervals, solver/io/frames.hpp); it only reads,
  // so a run is bit-identical with or without it. A copy of the Simulation (a probe branch) copies it too:
  // reset it where branches must not share one output series.
  std::function<void(const Simulation&)> observer;
  std::array<AxisControl, 3> control{};
  double friction_override = -1;
  double max_rate_override = -1;

  GuardLimits guard;         // run-time guards of run_stage (solver/guards.hpp); not part of the state
  StepHook* hook = nullptr;  // not owned; e.g. the crushing model (inactive unless prm.mode == Reference)
  StepProfile* profile = nullptr;  // not owned; when set, step() adds its phase timings to it (benchmarks)
  bool transfer_by_id = false;  // tests: carry histories over by id always (the reference the index map must equal)

  uint64_t step_count = 0;
  double time = 0;
  double dt = 0;
  uint64_t next_id = 0;

  // Initialise after particles/walls are set: masses, time step, neighbour lists (keeps stored histories).
  void init();
  void set_threads(int n);
  void set_kernel_isa(KernelIsa isa);  // throws InputError if the CPU lacks it
  KernelIsa kernel_isa() const { return kernel_isa_; }
  // The threads' blocks of grains follow their measured busy times (solver/forces.cpp); fixed shares instead
  // (tests: any partition gives the same bits), or {} to balance again. Returns the current boundaries.
  void set_thread_shares(std::vector<double> shares) { balance_ = {}; balance_.fixed = std::move(shares); }
  const std::vector<size_t>& thread_blocks() const { return balance_.split; }
  // Recompute the time step (Rayleigh estimate of the smallest grain); call when the smallest grain changes.
  void update_time_step();
  double rayleigh_time() const;
  double grain_mass(size_t k) const;  // density scaling and selective mass scaling included
  // The grain's true mass: material density, no scaling (the bookkeeping of crushing, gradings, mass lost).
  double true_mass(size_t k) const { return materials[p.mat[k]].density * 4.0 / 3.0 * kPi * p.r[k] * p.r[k] * p.r[k]; }

  void step();
  // Evaluate forces on the current state without integrating (frozen-state comparisons); histories are updated
  // as in a step. step() = compute_forces() + advance(), bit for bit.
  void compute_forces();
  // A setup evaluation: forces of the current state with the histories neither rotated nor incremented (only
  // capped at mu F_n), as LAMMPS does at the start of every `run`.
  void setup_forces();
  // The integration half of step(): damped leapfrog with the forces of the last evaluation, walls (servo) and
  // counters, then the hook.
  void advance();
  // Prescribed motion (LAMMPS fix nve/noforce): every grain moves by dt x its velocity, velocities and spins
  // unchanged; walls move with their velocities (no servo); counters. Then call compute_forces() (LAMMPS's
  // order: move, then forces).
  void advance_prescribed();
  // Start a dynamic run from full-step velocities (a LAMMPS state) as LAMMPS velocity Verlet does: setup
  // forces, half kick v += dt/2 F/m (and spins; Cundall damping with the signs of those velocities, as a
  // LAMMPS fix external damping does at setup), drift, walls, counters. Afterwards step() (or
  // compute_forces() + advance()) continues; the forces of step n are those LAMMPS reports at step n.
  void start_from_full_step();
  // True while the grains are where the last force evaluation saw them (per-contact outputs need that).
  bool forces_current() const { return forces_current_; }
  // With `progress`: kept up to date at every check (StageProgress); progress->steps > 0 continues that stage.
  StageResult run_stage(const Stage& s, const std::function<void(const Simulation&, const State&)>& on_check = {},
                        StageProgress* progress = nullptr);
  State measure() const;
  void reset_reference_lengths();
  double length(int axis) const { return wall_pos[2 * axis + 1] - wall_pos[2 * axis]; }
  double area(int axis) const { return length((axis + 1) % 3) * length((axis + 2) % 3); }
  double wall_stress(int axis) const { return 0.5 * (wall_force[2 * axis] + wall_force[2 * axis + 1]) / area(axis); }

  // Contact histories keyed by the pair's ids (id_lo < id_hi): the shear force on the lower-id grain.
  struct PairHistory { uint64_t id_lo, id_hi; Vec3 shear; };
  std::vector<PairHistory> export_pair_histories() const;   // pairs with nonzero shear, sorted by ids
  void import_pair_histories(const std::vector<PairHistory>& h);   // before init() or rebuild
  std::array<std::vector<Vec3>, 6> wall_shear;                      // per wall, per particle index

  // The particle set changes (crushing; solver/topology.cpp): the grains with the ids `dead_ids` are removed
  // (survivors keep their order) and `fragments` appended (id, x, v, w, r, mat, strength, gen; no history).
  // Survivors keep their pair histories by id; masses, lists and, when the smallest grain shrank, the time step
  // follow. Hooks change the particle set only through this.
  void replace_particles(const std::vector<uint64_t>& dead_ids, const Particles& fragments);
  // Particles changed in place (a state read from a file): neighbour lists are rebuilt on the next force
  // evaluation and histories transferred by id.
  void mark_topology_changed() { topology_changed_ = true; need_rebuild_ = true; extend_ok_ = false; }

  // Neighbour-list statistics (benchmarks).
  size_t neighbour_pairs() const { return pi_.size(); }
  uint64_t rebuilds() const { return rebuilds_; }
  uint64_t rebuilds_by_index() const { return rebuilds_by_index_; }  // those that carried histories by index
  uint64_t extended_builds() const { return extended_builds_; }  // those that only searched around added grains
  // A test switch: false makes every build a full search (the extended builds must give the same bits).
  bool extend_lists = true;
  // How the pair kernels of 2+ threads read the grains of the other blocks (forces.cpp, Frame): straight from
  // the grains' arrays (Shared), from per-thread copies (Frames), or whichever measured faster (Auto: timed in
  // turn for 64 steps every 1024, since the faster changes with this VM's phase). All three give the same bits.
  enum class Halo { Auto, Shared, Frames };
  Halo halo = Halo::Auto;
  uint64_t steps_with_frames() const { return halo_tuner_.frame_steps; }  // (benchmarks)
  uint64_t steps_timed_halo() const { return halo_tuner_.steps; }

  // Contact loop access for post-processing (crushing check, stats): visit pairs currently in contact.
  // force: on i (the owner, lower id); history: the law's (row.history); sliding: capped at mu F_n.
  struct ContactView { size_t i, j; Vec3 force; double overlap; Vec3 history; bool sliding; };
  template <class F> void for_each_contact(F&& fn) const {
    for (size_t k = 0; k < pi_.size(); ++k)
      if (pover_[k] > 0) fn(ContactView{pi_[k], pj_[k], pair_force(k), pover_[k], pshear_[k], pslide_[k] != 0});
  }
  // The contacts of which grains [k0, k1) are the partner: fn(owner, partner, force on the owner), each contact
  // once over all grains. Read in the order the partner contributions are stored (sequential), not by pair.
  // Valid while contact_lists_valid().
  template <class F> void for_each_contact_by_partner(size_t k0, size_t k1, F&& fn) const {
    for (size_t k = k0; k < k1; ++k)
      for (uint32_t e = instart_[k]; e < instart_[k + 1]; ++e) {
        const uint32_t q = inpair_[e];
        if (pover_[q] > 0) fn((size_t)pi_[q], k, Vec3(pin_[e].f[0], pin_[e].f[1], pin_[e].f[2]));  // inslot_[q] == e
      }
  }
  // The contacts of grain k alone, in a fixed order (incoming pairs by owner id, then its own pairs by
  // partner id; ContactView.i is always the owner), and its wall contacts (walls 0..5). Lets a hook work per
  // grain in parallel without races. Valid while contact_lists_valid().
  bool contact_lists_valid() const { return !topology_changed_ && pstart_.size() == p.size() + 1 && wgstart_.size() == p.size() + 1; }
  template <class F> void for_each_contact_of(size_t k, F&& fn) const {
    for (uint32_t e = instart_[k]; e < instart_[k + 1]; ++e) {
      const uint32_t q = inpair_[e];
      if (pover_[q] > 0) fn(ContactView{pi_[q], pj_[q], pair_force(q), pover_[q], pshear_[q], pslide_[q] != 0});
    }
    for (uint32_t q = pstart_[k]; q < pstart_[k + 1]; ++q)
      if (pover_[q] > 0) fn(ContactView{pi_[q], pj_[q], pair_force(q), pover_[q], pshear_[q], pslide_[q] != 0});
  }
  template <class F> void for_each_wall_contact_of(size_t k, F&& fn) const {
    for (uint32_t c = wgstart_[k]; c < wgstart_[k + 1]; ++c)
      if (wfn_[c] > 0) fn(WallContactView{k, (int)wwl_[c], wfn_[c], wover_[c]});
  }
  // Wall contacts of the last force evaluation: (particle index, wall, normal force, overlap).
  struct WallContactView { size_t i; int wall; double fn; double overlap; };
  // Every wall contact of the last force evaluation with its force and torque on the grain, history and
  // sliding flag, wall by wall, grains in id order.
  struct WallContactDetail { size_t i; int wall; double fn, overlap; Vec3 force, torque, history; bool sliding; };
  template <class F> void for_each_wall_contact_detail(F&& fn) const {
    for (int wl = 0; wl < 6; ++wl)
      for (size_t e = wofs_[wl]; e < wofs_[wl + 1]; ++e)
        if (const uint32_t c = wsum_[e]; wtouch_[c])
          fn(WallContactDetail{wk_[c], wl, wfn_[c], wover_[c], wf_[c], wt_[c], wall_shear[wl][wk_[c]], wslide_[c] != 0});
  }
  template <class F> void for_each_wall_contact(F&& fn) const {
    for (int wl = 0; wl < 6; ++wl)
      for (size_t e = wofs_[wl]; e < wofs_[wl + 1]; ++e)
        if (const uint32_t c = wsum_[e]; wfn_[c] > 0) fn(WallContactView{wk_[c], wl, wfn_[c], wover_[c]});
  }

  // The energy ledger (solver/energy.hpp): off by default. It only observes (a run is bit-identical either way);
  // switching it on (again) restarts it: the next step takes the state, flows count from the step after.
  void set_energy_ledger(bool on);
  bool energy_ledger() const { return energy_on_; }
  const EnergyTotals& energy() const { return energy_; }
  // The balance from the state the ledger took at its first step to the last step (solver/energy.hpp).
  EnergyBalance energy_since_start() const { return energy_balance(energy_start_, energy_); }

  double effective_mu(int mat) const;
  double mass(size_t k) const { return mass_[k]; }
  double inertia(size_t k) const { return inertia_[k]; }
  double skin() const { return skin_; }
  WallConstants wall_params(int mat) const;  // E*, G*, mu of material mat against the walls
  const ContactLawRow& law() const { return contact_law(prm.contact_law); }
  // The law's normal force of a contact of the last evaluation (the pair kernel's bits; outputs, not the loop).
  double normal_force(const ContactView& c) const {
    const size_t nm = materials.size();
    const double ri = p.r[c.i], rj = p.r[c.j];
    return law().normal_force(c.overlap, ri * rj / (ri + rj), pp_.at((size_t)p.mat[c.i] * nm + (size_t)p.mat[c.j]).v);
  }

 private:
  void build_neighbours();
  // The plan of an extended build (neighbours.cpp): the grains searched again (those added since the last build
  // and those that moved more than a quarter of the skin from their build positions) and their pairs, or false
  // when the full search must run instead.
  struct Extension {
    std::vector<uint32_t> now_of;                      // last build's index -> index now (kNew: removed)
    std::vector<char> again;                           // per grain now: searched again
    std::vector<std::pair<uint32_t, uint32_t>> pairs;  // (owner, partner) now, by owner then partner id
  };
  bool plan_extension(Extension& ext) const;
  void spatial_sort();
  void transfer_histories(const std::vector<uint32_t>& old_start, const RawVector<uint32_t>& old_j,
                          const RawVector<Vec3>& old_shear, const std::vector<uint64_t>& old_ids);
  // One force evaluation (pairs, walls, gather) and, if integrate, the damped leapfrog update of the grains,
  // in a single OpenMP parallel region (per step: one fork, one barrier, the join).
  void forces_and_integrate(bool integrate, bool update_history = true);
  void servo_and_move_walls();
  KernelIsa kernel_isa_ = best_kernel_isa();
  // Load balance of the step's threads (forces.cpp): thread t's grains [split[t], split[t+1]).
  struct ThreadBalance {
    std::vector<size_t> split;  // team size + 1 boundaries (empty: not set for this n and team)
    std::vector<double> busy;   // per thread: seconds busy in the region over the current window
    std::vector<double> fixed;  // fixed shares (tests), else empty
    int steps = 0;              // steps in the current window
  };
  ThreadBalance balance_;
  void plan_blocks(size_t n, int nt);
  void rebalance_blocks(size_t n);
  // Energy ledger (energy.cpp): the totals, the state before the step, the per-contact energies of the last
  // evaluation (4 per pair / wall entry, the law's en[4]) and the ids of fragments not yet evaluated.
  void energy_before_step();
  void energy_after_step();
  void energy_remove(const std::vector<char>& dead);
  void energy_add(size_t first, size_t count);
  bool energy_on_ = false;
  bool energy_started_ = false;
  EnergyTotals energy_, energy_start_;
  std::vector<Vec3> energy_v_, energy_w_;
  std::array<double, 6> energy_wall_pos_{}, energy_wall_move_{};
  std::vector<double> pen_, wen_;
  std::vector<uint64_t> energy_fresh_;
  bool need_rebuild_ = true;
  bool topology_changed_ = true;
  uint64_t rebuilds_ = 0;
  uint64_t rebuilds_by_index_ = 0;
  uint64_t extended_builds_ = 0;
  uint64_t builds_since_sort_ = 0;
  bool sorted_once_ = false;

  std::vector<double> mass_, inertia_;
  uint64_t mass_stamp_ = 0;              // counts the recomputations of mass_ and inertia_
  std::vector<double> hm_, hi_;          // dt / mass_, dt / inertia_ (the leapfrog's factors, same bits)
  double hm_dt_ = 0;
  uint64_t hm_stamp_ = ~uint64_t{0};
  std::vector<Vec3> x_build_;
  std::array<double, 6> wall_build_{};
  double skin_ = 0;
  std::vector<LawParams> pp_, wp_;  // per material pair / per material against the walls (the law's parameters)
  const ContactLawRow* law_ = nullptr;  // the row of prm.contact_law (looked up when the key changes)
  bool forces_current_ = false;
  // Half neighbour list (owner = lower id), CSR by owner index; per-owner sorted by partner id.
  // (The per-pair arrays are RawVectors: sized without being set, then set block by block in parallel.)
  std::vector<uint32_t> pstart_;
  RawVector<uint32_t> pi_, pj_;
  RawVector<Vec3> pshear_;  // shear-force history of each pair
  // What the pair loop leaves for the partner's gather, stored in the partner's incoming order (inslot_) so
  // that the gather reads it sequentially: force on the owner and torque on the partner (-l_j n x s).
  struct InContrib { double f[3], tj[3]; };
  RawVector<InContrib> pin_;
  RawVector<uint32_t> inslot_;  // pair -> its entry in the partner's incoming list
  RawVector<double> pover_;     // overlap of each pair (0: not in contact)
  // Per-thread scratch, one cache line apart: the vectors' headers are written (resize) once per chunk of owners,
  // and two threads' headers on one line cost a line round trip between the cores each time (~600 ns in this
  // VM's slow phase, bench/README.md).
  struct alignas(64) ThreadScratch { std::vector<double> v; };
  std::vector<ThreadScratch> scratch_;  // per thread: the pair loop's outputs for one chunk of owners
  // Per thread on 2+ threads: what its pair kernel reads, in lines no other thread reads. Its block's x, v, w,
  // r, mat (copied by itself at the start of each step) and the ghosts: the other blocks' partners of its pairs,
  // copied there by their own threads from their own lines. On these VMs a line of x that the other core read
  // (the halo) cost both cores: timed per chunk, the kernel ran 1.2-3x slower per pair over ~1400 grains beside
  // the block boundary, not only where its partners lay, and private copies of every x, v, w made it as fast as
  // on 1 thread (bench/README.md, 22 Dec 13:00). Rebuilt after each neighbour build or block move.
  struct alignas(64) Frame {
    size_t g0 = 0, g1 = 0, pairs = 0, n = 0;
    uint64_t gen = ~0ull;         // rebuilds_ when its lists were made
    std::vector<uint32_t> ghost;  // grain index of each ghost, ascending (frame index: g1 - g0 + slot)
    RawVector<Vec3> x, v, w;
    RawVector<double> r;
    RawVector<int32_t> mat;
  };
  std::vector<Frame> frame_;
  HaloTuner halo_tuner_;
  RawVector<uint32_t> lpi_, lpj_;  // each pair's owner and partner as indices into its thread's frame
  // Per (writer thread, receiving thread): the partner contributions of the writer's pairs whose partner lies in
  // the receiver's block, with their slots in pin_; the receiver copies them into pin_ after the barrier. So no
  // line of pin_ is written by two threads in the pair phase (bench/README.md, issue 14's outbox).
  struct alignas(64) OutEntry { InContrib c; uint64_t slot, pad; };  // one cache line, written whole
  struct alignas(64) Outbox { std::vector<OutEntry> e; size_t count = 0; };
  std::vector<Outbox> outbox_;  // [writer * team + receiver]
  static void post(Outbox& ob, const InContrib& c, uint32_t slot);
  static void stream_fence();
  Vec3 pair_force(size_t q) const { const InContrib& c = pin_[inslot_[q]]; return Vec3(c.f[0], c.f[1], c.f[2]); }
  RawVector<unsigned char> pslide_;
  // Incoming lists: for particle k, the pairs it is the partner of, sorted by owner id (owner = lower id).
  // Summation order of k's force: (sum over incoming pairs, ascending owner id) + (sum over own pairs,
  // ascending partner id): fixed by ids, whatever the memory order or threads.
  std::vector<uint32_t> instart_;
  RawVector<uint32_t> inpair_;
  // Wall candidates of all six walls, flat, by grain: grain k owns entries [wgstart_[k], wgstart_[k+1]), in wall
  // order; wsum_[wofs_[wl] .. wofs_[wl+1]) are wall wl's entries in id order (the order of its sums).
  std::array<size_t, 7> wofs_{};
  std::vector<uint32_t> wsum_;
  std::vector<uint32_t> wk_;          // particle index of each entry
  std::vector<unsigned char> wwl_;    // wall of each entry
  std::vector<Vec3> wf_, wt_;
  std::vector<double> wfn_, wkn_, wover_;
  // On 2+ threads, each entry's (normal force, normal stiffness) again, streamed by its grain's thread for the
  // wall sums after the barrier: the wall loop's own lines are then never read by another thread (bench/README.md).
  struct WallSum { double fn, kn; };
  std::vector<WallSum> wfk_;
  static void stream_wall_sums(WallSum* to, const double* fn, const double* kn, size_t c0, size_t c1);
  std::vector<unsigned char> wtouch_, wslide_;  // in contact (also at U = 0 with touch_at_zero); sliding
  std::vector<uint32_t> wgstart_;
  std::vector<ThreadScratch> wscratch_;  // per thread: the wall loop's histories and flags
  // Pending histories to import on the next build (restart / topology change).
  std::vector<PairHistory> pending_;
  bool have_pending_ = false;
  std::vector<uint32_t> id_order_;   // particle indices in ascending id (at the last build)
  std::vector<uint64_t> build_ids_;  // ids at the last build (to detect reordering)
  // Where each grain was at the last build (kNew: added since), kept through replace_particles() and the spatial
  // sort, so that the next build carries histories, wall shears and the id order over by index instead of
  // exporting, sorting and looking up every history by id (the serial half of a build after a topology change;
  // bench/README.md). Invalid after anything else changes the grains (a checkpoint's histories: by id).
  static constexpr uint32_t kNew = ~uint32_t{0};
  std::vector<uint32_t> prev_index_;
  bool prev_valid_ = false;
  std::vector<char> built_alive_;   // per grain of the last build: not removed since
  bool carried_ = false;            // the last build's lists, kept for the next one (grains replaced since)
  std::vector<uint32_t> carried_start_;
  RawVector<uint32_t> carried_j_;
  RawVector<Vec3> carried_shear_;
  bool prev_map_usable() const;
  // The last full search's cells, with the grains' positions at that build (their x_build_), kept so that a build
  // after grains were replaced searches only around the grains added since: the survivors keep their lists and
  // build positions, so the Verlet bound holds for every pair (each grain within skin/2 of its own build
  // position; bench/README.md). extend_ok_: nothing but replace_particles() changed the grains since the last build.
  struct BuildGrid {
    std::array<int, 3> nc{};
    std::array<double, 3> lo{}, len{};
    double rmax = 0, skin = 0;
    std::array<bool, 6> active{};         // the walls then active
    std::vector<uint32_t> cstart, cpart;  // cell -> entries; entry -> grain index at that full build
    std::vector<double> x, y, z, r;       // per entry
    std::vector<uint32_t> now;            // per grain of that full build: its index at the last build (kNew: removed)
    uint64_t max_id = 0;                  // the largest id at the last build
    bool valid = false;
  } grid_;
  std::vector<uint32_t> added_;  // indices at the last build of the grains added since the last full search
  bool extend_ok_ = false;
};

}  // namespace cp
