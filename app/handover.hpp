// State handover: a job or campaign that starts from a checkpoint. The state supplies the particles, contact
// histories, walls (positions, velocities, control) and grain strengths. Of the file, every key it sets in
// [solver], [contact], [material] and [walls] is applied over the state's value and recorded; [crushing] must
// name the strength law the state's strengths were drawn with (sigma_lim0, d0, m, var, truncation), or say
// crushing.redraw_strengths = true to draw them all anew. Nothing the file sets is dropped silently.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "app/job_file.hpp"
#include "solver/crushing/crushing.hpp"
#include "solver/simulation.hpp"

namespace cp {

// The settings of a job or campaign file that concern a state it reads.
struct FileSettings {
  std::string source;                // the file
  std::map<std::string, int> set;    // the keys it sets, with their lines
  std::string checkpoint_key;        // the key naming the checkpoint ("job.checkpoint", "state[2].checkpoint")
  SolverParams solver;
  Material material;
  WallMaterial walls;
  CrushingSpec crushing;
  int threads = 1;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  // "key = value; ..." of the keys of [solver], [contact], [material], [walls] and [crushing] the file sets.
  std::string summary() const;
};

struct HandedOver {
  Simulation sim;                     // initialised, ready to run
  std::vector<std::string> applied;   // "solver.damping = 0.7 (state: 0.6)", "strengths redrawn ...", ...
};
// Reads the checkpoint at `path` and applies the file's settings (see above). InputError naming the file and
// key: an unreadable checkpoint (checkpoint_key), a strength law that differs from the state's (that key).
HandedOver open_checkpoint(const std::string& path, const FileSettings& f);

// The job file a checkpoint was written by (its embedded config), or the default job when it records none.
JobConfig job_of_checkpoint(const std::string& path);

}  // namespace cp
