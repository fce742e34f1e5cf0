// Job files (TOML): every setting has an embedded default; unknown keys, wrong types and non-physical values
// are rejected with "FILE: key 'a.b': what" (InputError) before anything is written.
#pragma once
#include <string>
#include <vector>

#include "solver/simulation.hpp"
#include "solver/specimen.hpp"

namespace cp {

struct ConfinementConfig {
  double pressure = 1e6;          // isotropic confinement [Pa]
  double friction = 0.0;          // grain friction during compaction (0 gives dense packings, mu gives loose)
  uint64_t max_steps = 400000;
  double max_rate = 200;          // servo speed cap during compaction [1/s]
  double hold_ufr = 5e-3;         // unbalanced-force ratio to finish the hold at the true friction
};

struct JobConfig {
  std::string source = "<embedded default>";
  std::string kind = "prepare";   // prepare | oedometer | envelope | campaign
  std::string output = "out/default";
  int threads = 2;
  std::string checkpoint;         // start from this checkpoint instead of generating a specimen
  SpecimenSpec specimen;
  Material material;
  WallMaterial walls;
  SolverParams solver;
  ConfinementConfig confinement;
  uint64_t progress_interval = 2000;  // steps between progress lines / history rows
  // Sections owned by later stages of the pipeline are kept as raw TOML text for their own parsers.
  std::string raw;
};

// The embedded default job (the README's run command): printed by `crushprobe default-config`.
const std::string& default_config_text();
JobConfig parse_config(const std::string& text, const std::string& source);
JobConfig load_config(const std::string& path);  // throws InputError (missing, unreadable, bad)

}  // namespace cp
