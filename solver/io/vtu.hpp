// ParaView / meshio output (issue 16): VTK XML UnstructuredGrid files (.vtu, ASCII) and .pvd time series.
//   particles: one VTK_VERTEX per grain; point data id, radius, generation, material, velocity, spin, force,
//              strength (sigma_lim), strength_ratio (max_c F_c / F_lim,c when given: proximity to crushing)
//   contacts:  one VTK_LINE per grain pair in contact, between the two centres; cell data fn, ft (|F_t|),
//              sliding, overlap (the last force evaluation: Simulation::forces_current())
//   walls:     the six walls as VTK_QUAD faces of the specimen box; cell data wall, normal force, stress
//   events:    crushing events as points; point data order, id, generation, radius, force, limit_force, step
// Every file is written atomically; a PvdSeries rewrites its .pvd index atomically after each frame.
#pragma once
#include <string>
#include <vector>

#include "solver/crushing/crushing.hpp"
#include "solver/simulation.hpp"

namespace cp {

// strength_ratio: per grain in memory order (e.g. CrushModel::worst_contacts(sim, false)[k].ratio), or empty.
void write_vtu_particles(const Simulation& sim, const std::string& path, const std::vector<double>& strength_ratio = {});
// last_step: as write_contact_dump's (solver/io/lammps_io.hpp).
void write_vtu_contacts(const Simulation& sim, const std::string& path, bool last_step = false);
void write_vtu_walls(const Simulation& sim, const std::string& path);
void write_vtu_events(const std::vector<CrushEvent>& events, const std::string& path);

// A ParaView collection: <dir>/<name>.pvd listing (time, file) of every frame added, the files relative to it.
class PvdSeries {
 public:
  PvdSeries(std::string dir, std::string name) : dir_(std::move(dir)), name_(std::move(name)) {}
  // Registers <dir>/<file> (already written) at simulated time t and rewrites the index.
  void add(double t, const std::string& file);
  std::string index_path() const { return dir_ + "/" + name_ + ".pvd"; }
  size_t frames() const { return entries_.size(); }
  // Replaces the entries (a resumed series) and rewrites the index.
  void assign(std::vector<std::pair<double, std::string>> entries);

 private:
  void write_index() const;
  std::string dir_, name_;
  std::vector<std::pair<double, std::string>> entries_;
};

}  // namespace cp
