// A finished probe kept on disk (issue 15: `run --resume` of an envelope job reruns only the probes that had not
// finished). Text, one value per field, doubles as %.17g (round-trips every double, NaN and -0 included), so a
// probe read back is bit-identical to the one computed; written atomically, and a file without its end line is
// ignored (the probe is recomputed).
#pragma once
#include <string>

#include "probes/probe.hpp"

namespace cp {

void save_probe(const std::string& path, const ProbeResult& r);
// False when the file is absent or incomplete; throws InputError when it is malformed.
bool load_probe(const std::string& path, ProbeResult& r);

// The breakage events of a path so far, kept the same way (a path resumed after a point, paths.hpp).
void save_crush_events(const std::string& path, const std::vector<CrushEvent>& events);
std::vector<CrushEvent> load_crush_events(const std::string& path);  // throws InputError
// The same as a checkpoint's extra array `name` (16 values per event: step, time, id, generation, x, y, z, radius,
// force, limit_force, mother_mass, mass_lost, rotation w x y z; steps and ids exact below 2^53), and back.
CheckpointArray crush_events_array(const std::string& name, const std::vector<CrushEvent>& events);
std::vector<CrushEvent> crush_events_of_array(const std::vector<double>& v, const std::string& where);  // throws InputError

}  // namespace cp
