// Frames over time (issue 16): particles and contacts every N steps of a run, as VTU series (ParaView, meshio)
// and LAMMPS text dumps (OVITO, LAMMPS `rerun`), plus the walls and, at the end, the crushing events.
// Files in <dir>, named <stem>_particles_<step>.vtu, <stem>_contacts_<step>.vtu, <stem>_walls_<step>.vtu with
// the series <stem>_particles.pvd, <stem>_contacts.pvd, <stem>_walls.pvd; <stem>.dump (atoms, every particle
// frame) and <stem>_contacts.dump (dump local, every contact frame); <stem>_events.vtu.
// A FrameWriter only reads the simulation: a run is bit-identical with or without it (tests/test_frames.cpp).
#pragma once
#include <cstdint>
#include <string>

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
  FrameWriter(std::string dir, std::string stem, FrameSpec spec);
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
  bool contact_due_ = false;
  bool dump_started_ = false, contact_dump_started_ = false;
};

}  // namespace cp
