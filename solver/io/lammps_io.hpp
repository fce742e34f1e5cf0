// LAMMPS interchange (units si, atom_style sphere) and visualisation output.
//   Data files: "Atoms # sphere" rows  atom-ID atom-type diameter density x y z, "Velocities" rows
//   id vx vy vz wx wy wz; box bounds = wall positions. LAMMPS ids are crushprobe id + 1 (LAMMPS needs ids
//   >= 1), atom type = material index + 1, density = material density x density_scale (the density the
//   masses are made with, so LAMMPS integrates the same masses).
//   Dumps: LAMMPS text dumps (OVITO reads them), %.17g, for particle-by-particle comparisons.
//   VTK: legacy polydata points (ParaView).
// Velocities are crushprobe's half-step (leapfrog) values; forces/torques those of the last evaluation.
#pragma once
#include <string>

#include "solver/simulation.hpp"

namespace cp {

// Throws InputError("<path>: cannot write ...") on failure; the file is replaced atomically.
void write_lammps_data(const Simulation& sim, const std::string& path);

// Replace the particles (velocities, spins; forces, strengths and generations zero) and the wall positions
// (from the box bounds; wall velocities zeroed); contact histories are cleared. Materials, solver
// parameters, dt and ref_length are the caller's: call sim.init() afterwards. The density column must equal
// materials[type-1].density * prm.density_scale (relative 1e-12). Errors throw InputError("<path>:<line>: ...")
// or ("<path>: ...") and leave `sim` untouched.
void read_lammps_data(Simulation& sim, const std::string& path);

// One frame (ITEM: TIMESTEP = sim.step_count). append = false replaces the file atomically; append = true adds
// the frame in one write and, if that fails, truncates the file back to its previous length.
void write_lammps_dump(const Simulation& sim, const std::string& path, bool append);

// Legacy VTK polydata: points with radius, id, material, generation and velocity; replaced atomically.
void write_vtk(const Simulation& sim, const std::string& path);

}  // namespace cp
