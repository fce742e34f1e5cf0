// Job files (TOML), the input of `crushprobe run` and `crushprobe calibrate`: the file kind "job" of the schema
// (app/schema.hpp). Every key has a default (that of the plain spec it fills); unknown keys, wrong types, values
// outside their range and contradictions are refused with "FILE: line N: key 'a.b': what" (InputError) before
// anything is written.
#pragma once
#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "app/schema.hpp"
#include "probes/calibration.hpp"
#include "probes/envelope.hpp"
#include "probes/paths.hpp"
#include "probes/triaxial.hpp"
#include "solver/crushing/crushing.hpp"
#include "solver/io/frames.hpp"
#include "solver/specimen.hpp"

namespace cp {

// [output]: frames over time (solver/io/frames.hpp) and progress (issue 16).
struct OutputSpec {
  uint64_t particle_interval = 0;  // steps between particle + wall frames on the path (0: none)
  uint64_t contact_interval = 0;   // steps between contact frames on the path (0: none)
  bool vtu = true, lammps = true;  // formats: VTU + .pvd series, LAMMPS text dumps
  bool probe_frames = false;       // every probe writes its own series with the same intervals
  double heartbeat_s = 10;         // a progress line of each running probe every this many seconds (0: none)
  FrameSpec frames() const { return FrameSpec{particle_interval, contact_interval, vtu, lammps}; }
};

struct JobConfig {
  std::string source = "<embedded default>";
  // [job]
  std::string kind = "prepare";   // prepare | oedometer | envelope | triaxial
  std::string output = "out/default";
  int threads = 2;
  std::string checkpoint;         // start from this checkpoint instead of generating a specimen ("" = generate)
  uint64_t progress_interval = 2000;  // steps between history rows (progress lines: at most one a second)
  uint64_t checkpoint_interval = 0;   // steps between checkpoint.h5 of the running path (0: none)
  SpecimenSpec specimen;
  Material material;
  WallMaterial walls;
  SolverParams solver;
  ConfinementSpec confinement;
  CrushingSpec crushing;
  bool oedometer = false;         // an [oedometer] section is present: the path precedes the probes
  OedometerSpec oedo;
  TriaxialSpec triaxial;          // [triaxial] (kind = "triaxial")
  bool triaxial_crushable = false;  // [triaxial] crushable: grains may break during the test (needs [crushing])
  EnvelopeSpec envelope;          // [envelope] and [probe] (kind = "envelope")
  OutputSpec out;                 // [output]
  bool calibration = false;       // a [calibration] section is present (crushprobe calibrate)
  CalibrationSpec calib;
  std::string calib_targets;      // [calibration] targets: the targets file, resolved against the job file's folder
  std::string raw;                // the file's text (recorded in outputs)
  std::string command;            // the command line that started the run (run_job sets it; checkpoints record it)
  std::map<std::string, int> set; // the keys the file sets, with their lines
  std::vector<std::string> warnings;  // implausible values (printed by the CLI)

  // Steps between a stage's completion checks (convergence, stop stress) and history rows: the progress
  // interval, but never more than 2000 steps, so a large progress_interval cannot let a path run past its
  // stop stress or a confinement past its convergence unchecked.
  static constexpr uint64_t kMaxStageCheck = 2000;
  uint64_t stage_check_interval() const { return std::min(progress_interval, kMaxStageCheck); }
  // A run-time error about a key: "FILE: line N: key 'k': what".
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  // Runs fn; an InputError it throws is reported as an error of `key` (run-time errors name the file and key).
  template <class Fn> auto about(const std::string& key, Fn&& fn) const -> decltype(fn()) {
    try {
      return fn();
    } catch (const InputError& e) {
      fail(key, e.what());
    }
  }
};

const schema::FileKind<JobConfig>& job_file_kind();
// The README's default job (crushprobe run with no file), every key with its unit: `crushprobe default-config`.
const std::string& default_config_text();
JobConfig parse_job_file(const std::string& text, const std::string& source);
JobConfig load_job_file(const std::string& path);  // missing, unreadable, a directory, empty: InputError
// Every key's value as "key = value" lines (tests: two configs are the same job).
std::string dump_values(const JobConfig& c);

// Calibration targets files ([[target]], crushprobe calibrate).
struct TargetsFile {
  std::vector<CalibTarget> targets;
  std::string source;              // the file's name
  std::map<std::string, int> set;  // the keys it sets, with their lines
};
const schema::FileKind<TargetsFile>& targets_file_kind();
TargetsFile load_targets(const std::string& path);
std::vector<CalibTarget> load_targets_file(const std::string& path);
// The quantities a target may name ("<point>.<quantity>"): the outputs of a trial (table2_outputs).
std::vector<std::string> target_quantities();

}  // namespace cp
