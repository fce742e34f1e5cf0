// LAMMPS interchange (units si, atom_style sphere) and visualisation output.
//   Data files: "Atoms # sphere" rows  atom-ID atom-type diameter density x y z, "Velocities" rows
//   id vx vy vz wx wy wz; box bounds = wall positions. LAMMPS ids are crushprobe id + 1 (LAMMPS needs ids
//   >= 1), atom type = material index + 1, density = the density each grain's mass is made with (material
//   density x density_scale x fragment scaling, or the grain's own Particles::rho), so LAMMPS integrates the
//   same masses; read back as each atom's own density (LAMMPS's rule) unless asked to check it.
//   Dumps: LAMMPS text dumps (OVITO reads them), %.17g, for particle-by-particle comparisons.
//   ParaView / meshio: solver/io/vtu.hpp (VTK XML UnstructuredGrid and .pvd series).
// Velocities are crushprobe's half-step (leapfrog) values; forces/torques those of the last evaluation.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "solver/simulation.hpp"

namespace cp {

// Throws InputError("<path>: cannot write ...") on failure; the file is replaced atomically.
void write_lammps_data(const Simulation& sim, const std::string& path);

struct LammpsDataOptions {
  // PerAtom: each grain's mass is made with its own density column (Particles::rho), as LAMMPS does.
  // MaterialChecked: the column must equal materials[type-1].density x density_scale (x fragment scaling),
  // relative 1e-12 (crushprobe's own files), and the masses come from the material.
  enum class Density { PerAtom, MaterialChecked } density = Density::PerAtom;
  // FromBox: walls at the box bounds; Keep: the caller's sim.wall_pos (walls given explicitly).
  enum class Walls { FromBox, Keep } walls = Walls::FromBox;
};

// Replace the particles (velocities, spins; forces, strengths and generations zero) and, by default, the wall
// positions (wall velocities zeroed); contact histories are cleared. Materials, solver parameters, dt and
// ref_length are the caller's: call sim.init() afterwards. Errors throw InputError("<path>:<line>: ...") or
// ("<path>: ...") and leave `sim` untouched.
void read_lammps_data(Simulation& sim, const std::string& path, const LammpsDataOptions& opt = {});

// One frame (ITEM: TIMESTEP = sim.step_count). append = false replaces the file atomically; append = true adds
// the frame in one write and, if that fails, truncates the file back to its previous length.
void write_lammps_dump(const Simulation& sim, const std::string& path, bool append);

// Frames of a LAMMPS text dump (atoms: ITEM: ATOMS ...; local: ITEM: ENTRIES ...), any columns.
struct DumpFrame {
  uint64_t timestep = 0;
  std::array<double, 6> box{};
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  size_t column(const std::string& name) const;  // throws InputError if absent
};
// One frame of per-contact outputs, as a LAMMPS `dump local` (OVITO reads it: the two id columns are the
// bond's particles) of the last force evaluation (sim.forces_current() must hold, else InputError):
//   Pairs: ITEM: ENTRIES id1 id2 fn ftx fty ftz sliding hx hy hz overlap
//          id1 < id2 (LAMMPS ids), F_n the law's normal force, F_t = F - F_n n the tangential force on id1, sliding 0/1,
//          h the law's history (Simulation::law().history) as seen from id1, overlap U.
//   Walls: ITEM: ENTRIES id wall fn ftx fty ftz sliding hx hy hz overlap   (wall 0..5 = 2 axis + side)
// Rows in id order; %.17g. append as in write_lammps_dump.
enum class ContactSet { Pairs, Walls };
void write_contact_dump(const Simulation& sim, const std::string& path, bool append, ContactSet which = ContactSet::Pairs);
DumpFrame contact_frame(const Simulation& sim, ContactSet which = ContactSet::Pairs);  // the same rows, in memory

// Frames of a LAMMPS text dump file; throws InputError("<path>:<line>: ...").
std::vector<DumpFrame> read_lammps_dump(const std::string& path);

}  // namespace cp
