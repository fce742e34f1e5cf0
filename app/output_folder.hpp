// An output folder owned by one run job (issue 15): a lock file refuses a second writer; temporaries left by a
// killed run are removed; a manifest, run.json, says what the folder holds and whether it is complete.
//
// run.json (written atomically at the start with status "running" and again at the end):
//   format "crushprobe-run", format_version, command (the command line that started the run: a resume keeps it;
//   each invocation's own is in log.crushprobe), crushprobe_version, job_file, kind, config (the job text),
//   started / ended (UTC, ISO 8601), status complete | incomplete | failed | running, message, resume (the
//   command that continues an incomplete or failed run), resumed (how many times it was resumed), and files:
//   every other file under the folder with its size and CRC-32 (zlib), in path order.
// A folder whose run.json says "running" while no lock holds it was killed (SIGKILL, power): incomplete.
#pragma once
#include <string>

namespace cp {

class OutputFolder {
 public:
  // Creates the folder if needed and takes its lock (.crushprobe.lock: pid and host). A lock held by a live
  // process on this host, or by any process on another host, is refused with InputError naming the folder;
  // a lock left by a dead process on this host is taken over.
  explicit OutputFolder(std::string dir);
  ~OutputFolder();  // releases the lock
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  // Removes every '<name>.tmp.<pid>' under the folder (no other writer can hold them while we hold the lock).
  // Returns how many.
  int remove_stale_temporaries() const;
  // run.json with status "running"; keeps the start time for the final manifest.
  void start(const std::string& command, const std::string& job_file, const std::string& kind, const std::string& config,
             int resumed = 0);
  // The final manifest: status, a one-line message and, unless complete, the command that resumes.
  void finish(const std::string& status, const std::string& message, const std::string& resume = "");
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_, lock_;
  std::string command_, job_file_, kind_, config_, started_;
  int resumed_ = 0;
  void write_manifest(const std::string& status, const std::string& message, const std::string& resume, bool files) const;
};

// The status recorded in <dir>/run.json ("" when there is none or it cannot be read).
std::string manifest_status(const std::string& dir);
// The job text recorded in <dir>/run.json (throws InputError naming the file when absent); resumed count too.
std::string manifest_config(const std::string& dir, int* resumed = nullptr);

// The job file named in <dir>/run.json (a resumed run keeps it: its outputs record the same job source);
// <dir>/job.toml when there is none.
std::string manifest_job_file(const std::string& dir);

// The command recorded in <dir>/run.json ("" when there is none).
std::string manifest_command(const std::string& dir);

// The command line of this process, for manifests and logs (set once by main).
// A folder written without a lock (a campaign's output): removes the '<name>.tmp.<pid>' files under it whose process
// is gone from this host (a killed run's), leaving those of live processes alone. Returns how many.
int remove_dead_temporaries(const std::string& dir);
void set_command_line(int argc, char** argv);
const std::string& command_line();

}  // namespace cp
