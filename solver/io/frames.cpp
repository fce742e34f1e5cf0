#include "solver/io/frames.hpp"

#include <fmt/format.h>

#include "solver/io/lammps_io.hpp"

namespace cp {

FrameWriter::FrameWriter(std::string dir, std::string stem, FrameSpec spec)
    : dir_(std::move(dir)), stem_(std::move(stem)), spec_(spec), particles_(dir_, stem_ + "_particles"),
      contacts_(dir_, stem_ + "_contacts"), walls_(dir_, stem_ + "_walls") {}

void FrameWriter::attach(Simulation& sim) {
  last_n_ = sim.p.size();
  last_events_ = sim.hook ? sim.hook->event_count() : 0;
  sim.observer = [this](const Simulation& s) { after_step(s); };
}

void FrameWriter::particle_frame(const Simulation& sim) {
  if (sim.step_count == last_particle_step_) return;
  last_particle_step_ = sim.step_count;
  ++particle_frames_;
  if (spec_.vtu) {
    const std::string p = fmt::format("{}_particles_{}.vtu", stem_, sim.step_count), w = fmt::format("{}_walls_{}.vtu", stem_, sim.step_count);
    write_vtu_particles(sim, dir_ + "/" + p);
    particles_.add(sim.time, p);
    write_vtu_walls(sim, dir_ + "/" + w);
    walls_.add(sim.time, w);
  }
  if (spec_.lammps) {
    write_lammps_dump(sim, dir_ + "/" + stem_ + ".dump", dump_started_);
    dump_started_ = true;
  }
}

void FrameWriter::contact_frame(const Simulation& sim) {
  ++contact_frames_;
  if (spec_.vtu) {
    const std::string c = fmt::format("{}_contacts_{}.vtu", stem_, sim.step_count);
    write_vtu_contacts(sim, dir_ + "/" + c, true);
    contacts_.add(sim.time, c);
  }
  if (spec_.lammps) {
    write_contact_dump(sim, dir_ + "/" + stem_ + "_contacts.dump", contact_dump_started_, ContactSet::Pairs, true);
    contact_dump_started_ = true;
  }
}

void FrameWriter::after_step(const Simulation& sim) {
  const uint64_t s = sim.step_count;
  const uint64_t events = sim.hook ? sim.hook->event_count() : 0;
  // Grains broke in this step's hook: the pair arrays describe the grains before the split.
  const bool topology_changed = events != last_events_ || sim.p.size() != last_n_ || !sim.contact_lists_valid();
  last_events_ = events, last_n_ = sim.p.size();
  if (spec_.particle_interval && s % spec_.particle_interval == 0) particle_frame(sim);
  if (spec_.contact_interval && s % spec_.contact_interval == 0) contact_due_ = true;
  if (contact_due_ && !topology_changed) {
    contact_frame(sim);
    contact_due_ = false;
  }
}

void FrameWriter::snapshot(const Simulation& sim) {
  if (spec_.vtu || spec_.lammps) particle_frame(sim);
}

void FrameWriter::write_events(const std::vector<CrushEvent>& events) const {
  if (spec_.vtu) write_vtu_events(events, dir_ + "/" + stem_ + "_events.vtu");
}

}  // namespace cp
