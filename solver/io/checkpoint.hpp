// Checkpoints: one HDF5 file with everything needed to continue a run bit-identically (particles, materials,
// solver parameters, walls and their control, counters, contact and wall shear histories), plus provenance
// attributes and named double arrays that step hooks (crushing) use for their own state.
//
// Restart:  read_checkpoint(sim, path); sim.init();   then step as before.
#pragma once
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "solver/simulation.hpp"

namespace cp {

// A named array of a step hook's state, stored as /extra/<name> (names non-empty, without '/'). labels and units
// (one per value, or none) become the dataset's string-array attributes `labels` and `units`, so that the entries
// can be read without the code (e.g. CrushModel::saved_array); description its `description`. Files written
// before the labels (issue 16) have none and read the same.
struct CheckpointArray {
  std::string name;
  std::vector<double> values;
  std::vector<std::string> labels, units;
  std::string description;
};

// Write atomically (path.tmp.<pid>, then rename): an existing checkpoint is replaced only by a complete one.
// `provenance` entries become string attributes of /provenance ("command" also the root's `command`: the command
// line of the run); `extra` arrays are stored under /extra. Every dataset has `units` and `description` attributes.
// Throws InputError("<path>: cannot write checkpoint: ...").
void write_checkpoint(const Simulation& sim, const std::string& path,
                      const std::map<std::string, std::string>& provenance = {}, const std::vector<CheckpointArray>& extra = {});

// Replace the whole state of `sim` by the checkpoint's (sim.hook is kept; everything else, including the
// solver's internal neighbour data, starts afresh). The caller then calls sim.init(). On failure
// (missing, corrupt or not a checkpoint) throws InputError("<path>: cannot read checkpoint: <what>") and
// leaves `sim` untouched.
void read_checkpoint(Simulation& sim, const std::string& path);

// One named array written through `extra`; throws InputError as read_checkpoint if the file or name is missing.
std::vector<double> read_checkpoint_extra(const std::string& path, const std::string& name);
// Whether the checkpoint has that array; throws InputError as read_checkpoint if the file is not a checkpoint.
bool has_checkpoint_extra(const std::string& path, const std::string& name);

// Provenance: crushprobe_version, command, density_scale (as %.17g), date only in checkpoints written before
// issue 15 (a run's dates are in its run.json: identical runs write identical bytes), and the caller's entries.
// Throws InputError as read_checkpoint.
std::map<std::string, std::string> read_checkpoint_provenance(const std::string& path);

}  // namespace cp
