// Frames over time (issue 16): particles and contacts every N steps of a run, as VTU series (ParaView, meshio)
// and LAMMPS text dumps (OVITO, LAMMPS `rerun`), plus the walls and, at the end, the crushing events.
// Files in <dir>, named <stem>_particles_<step>.vtu, <stem>_contacts_<step>.vtu, <stem>_walls_<step>.vtu with
// the series <stem>_particles.pvd, <stem>_contacts.pvd, <stem>_walls.pvd; <stem>.dump (atoms, every particle
// frame) and <stem>_contacts.dump (dump local, every contact frame); <stem>_events.vtu. Grains and contacts are
// listed by id, so a state gives the same frame from any memory order (a run resumed from a checkpoint).
// A FrameWriter only reads the simulation: a run is bit-identical with or without it (tests/test_frames.cpp).
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "solver/io/vtu.hpp"

namespace cp {

struct FrameSpec {
  uint64_t particle_interval = 0;  // steps between particle frames; 0 = none
  uint64_t contact_interval = 0;   // steps between contact frames; 0 = none
  bool vtu = true;                 // .vtu + .pvd series
  bool lammps = true;              // LAMMPS text dumps
  bool any() const { return (particle_interval || contact_interval) && (vtu || lammps); }
};

class FrameWriter {
 public:
  // What a resumed run needs to go on with the same series (issue 15/16: run --resume): the frames written so far
  // (steps and times; the files are named by their steps) and the dumps' lengths, which the writer's own state
  // at that moment completes. values()/from_values() give it as numbers (a checkpoint's extra array);
  // save()/load() as text (%.17g), atomically.
  struct State {
    std::vector<std::pair<uint64_t, double>> particle, contact;  // (step, time) of every particle and contact frame
    uint64_t dump_bytes = 0, contact_dump_bytes = 0;               // 0: that dump not started
    uint64_t last_particle_step = UINT64_MAX, last_events = 0, last_n = 0;
    bool contact_due = false;
    std::vector<double> values() const;
    static State from_values(const std::vector<double>& v, const std::string& where);  // throws InputError naming `where`
    void save(const std::string& path) const;
    static State load(const std::string& path);  // throws InputError naming the file
  };
  FrameWriter(std::string dir, std::string stem, FrameSpec spec);
  State state() const;
  // Continue the series of `s` (instead of attach's fresh start: call attach first): the .pvd indices list its
  // frames, the dumps are cut back to their lengths then (a killed run may have appended more). Throws InputError
  // when a dump is shorter than recorded.
  void restore(const State& s);
  // After a step (Simulation::observer): the frames due at sim.step_count. A contact frame due at a step in which
  // grains broke (topology changed after the force evaluation) is taken at the next step instead.
  void after_step(const Simulation& sim);
  // A particle and wall frame of the current state now (e.g. the end of a stage), whatever the interval.
  void snapshot(const Simulation& sim);
  // The crushing events of the run, as points in breakage order.
  void write_events(const std::vector<CrushEvent>& events) const;
  // Hooks this writer into sim.observer (keeps nothing else of sim).
  void attach(Simulation& sim);
  size_t particle_frames() const { return particle_frames_; }  // frames written (in each chosen format)
  size_t contact_frames() const { return contact_frames_; }

 private:
  void particle_frame(const Simulation& sim);
  void contact_frame(const Simulation& sim);
  std::string dir_, stem_;
  FrameSpec spec_;
  PvdSeries particles_, contacts_, walls_;
  uint64_t last_particle_step_ = UINT64_MAX, last_events_ = 0;
  size_t last_n_ = 0, particle_frames_ = 0, contact_frames_ = 0;
  std::vector<std::pair<uint64_t, double>> particle_log_, contact_log_;
  bool contact_due_ = false;
  bool dump_started_ = false, contact_dump_started_ = false;
};

}  // namespace cp
