#include "solver/io/frames.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "solver/io/io_util.hpp"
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
  particle_log_.emplace_back(sim.step_count, sim.time);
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
  contact_log_.emplace_back(sim.step_count, sim.time);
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

// State as numbers: [1 (format), particle frames P, contact frames C, dump_bytes, contact_dump_bytes,
// last_particle_step + 1 (0: none), last_events, last_n, contact_due, then P (step, time) pairs and C pairs].
std::vector<double> FrameWriter::State::values() const {
  std::vector<double> v = {1.0, (double)particle.size(), (double)contact.size(), (double)dump_bytes, (double)contact_dump_bytes,
                           (double)(last_particle_step + 1), (double)last_events, (double)last_n, contact_due ? 1.0 : 0.0};
  for (const auto* log : {&particle, &contact})
    for (const auto& [step, t] : *log) v.push_back((double)step), v.push_back(t);
  return v;
}

FrameWriter::State FrameWriter::State::from_values(const std::vector<double>& v, const std::string& where) {
  auto bad = [&](const std::string& what) { return InputError(where + ": cannot resume the frame series: " + what); };
  if (v.size() < 9 || v[0] != 1.0) throw bad("not a frame record of format 1");
  for (double x : v)
    if (!std::isfinite(x) || x < 0) throw bad("a value is negative or not finite");
  const size_t np = (size_t)v[1], nc = (size_t)v[2];
  if (v.size() != 9 + 2 * (np + nc)) throw bad(fmt::format("{} values for {} + {} frames", v.size(), np, nc));
  State s;
  s.dump_bytes = (uint64_t)v[3], s.contact_dump_bytes = (uint64_t)v[4];
  s.last_particle_step = (uint64_t)v[5] - 1;  // 0 - 1 wraps to "none"
  s.last_events = (uint64_t)v[6], s.last_n = (uint64_t)v[7], s.contact_due = v[8] != 0;
  size_t k = 9;
  for (auto* log : {&s.particle, &s.contact})
    for (size_t n = log == &s.particle ? np : nc; n > 0; --n, k += 2) log->emplace_back((uint64_t)v[k], v[k + 1]);
  return s;
}

void FrameWriter::State::save(const std::string& path) const {
  std::string t = "crushprobe-frames 1\n";
  for (double x : values()) t += fmt::format("{:.17g}\n", x);
  io::write_text_atomic(path, t + "end\n", "frame series record");
}

FrameWriter::State FrameWriter::State::load(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line) || line != "crushprobe-frames 1") throw InputError(path + ": not a crushprobe frame series record");
  std::vector<double> v;
  while (std::getline(in, line) && line != "end") {
    char* end = nullptr;
    v.push_back(std::strtod(line.c_str(), &end));
    if (end == line.c_str() || *end) throw InputError(path + ": frame series record: '" + line + "' is not a number");
  }
  if (line != "end") throw InputError(path + ": frame series record: no end line (torn)");
  return from_values(v, path);
}

FrameWriter::State FrameWriter::state() const {
  State s;
  s.particle = particle_log_, s.contact = contact_log_;
  namespace fs = std::filesystem;
  if (dump_started_) s.dump_bytes = fs::file_size(dir_ + "/" + stem_ + ".dump");
  if (contact_dump_started_) s.contact_dump_bytes = fs::file_size(dir_ + "/" + stem_ + "_contacts.dump");
  s.last_particle_step = last_particle_step_, s.last_events = last_events_, s.last_n = last_n_, s.contact_due = contact_due_;
  return s;
}

void FrameWriter::restore(const State& s) {
  namespace fs = std::filesystem;
  const std::pair<std::string, uint64_t> dumps[2] = {{dir_ + "/" + stem_ + ".dump", s.dump_bytes},
                                                     {dir_ + "/" + stem_ + "_contacts.dump", s.contact_dump_bytes}};
  for (const auto& [path, bytes] : dumps) {
    if (bytes == 0) continue;
    std::error_code ec;
    const uintmax_t have = fs::file_size(path, ec);
    if (ec || have < bytes)
      throw InputError(fmt::format("{}: cannot resume the dump: {} bytes, the resumed run wrote {}", path, ec ? 0 : have, bytes));
    if (have > bytes) fs::resize_file(path, bytes);  // frames the killed run wrote after the resumed state
  }
  dump_started_ = s.dump_bytes > 0, contact_dump_started_ = s.contact_dump_bytes > 0;
  particle_log_ = s.particle, contact_log_ = s.contact;
  particle_frames_ = s.particle.size(), contact_frames_ = s.contact.size();
  last_particle_step_ = s.last_particle_step, last_events_ = s.last_events, last_n_ = s.last_n, contact_due_ = s.contact_due;
  if (spec_.vtu) {
    std::vector<std::pair<double, std::string>> p, w, c;
    for (const auto& [step, t] : s.particle) {
      p.emplace_back(t, fmt::format("{}_particles_{}.vtu", stem_, step));
      w.emplace_back(t, fmt::format("{}_walls_{}.vtu", stem_, step));
    }
    for (const auto& [step, t] : s.contact) c.emplace_back(t, fmt::format("{}_contacts_{}.vtu", stem_, step));
    // A series without frames yet has no index (a killed run's later one is removed).
    const std::pair<PvdSeries*, std::vector<std::pair<double, std::string>>*> series[3] = {{&particles_, &p}, {&walls_, &w}, {&contacts_, &c}};
    for (const auto& [pvd, entries] : series) {
      if (entries->empty()) fs::remove(pvd->index_path());
      else pvd->assign(std::move(*entries));
    }
  }
}

}  // namespace cp
