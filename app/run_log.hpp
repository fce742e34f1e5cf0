// The run log (issue 16): <output>/log.crushprobe holds what the run printed, as the terminal showed it (banner,
// stage and thermo lines, warnings, the plot scripts' messages, timings, summary), like LAMMPS's log.lammps.
// A RunLog tees the process's stdout and stderr (file descriptors 1 and 2, so child processes are included) into
// the file while it lives; the file is appended to, never replaced, so a resumed run keeps the earlier log.
#pragma once
#include <memory>
#include <string>

#include <spdlog/spdlog.h>

namespace cp {

class RunLog {
 public:
  // Starts teeing into <dir>/<name>; throws InputError naming the file if it cannot be opened.
  explicit RunLog(const std::string& dir, const std::string& name = "log.crushprobe");
  ~RunLog();  // flushes, restores stdout/stderr, closes the file
  RunLog(const RunLog&) = delete;
  RunLog& operator=(const RunLog&) = delete;
  const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
};

// The program's logger (spdlog, one stderr sink: the RunLog copies it into the file). Levels: warn for
// warnings, info for the banner and stage lines; CRUSHPROBE_LOG_LEVEL (trace..off) changes the threshold.
spdlog::logger& logger();

// The run banner: program, version and commit, date, host, CPU, threads, the kernel instruction set, the
// command line and the job file.
void log_banner(const std::string& command_line, const std::string& job_file, int threads);

}  // namespace cp
