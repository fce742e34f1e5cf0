#include "app/run_log.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <spdlog/sinks/stdout_sinks.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <mutex>
#include <thread>

#include "solver/simulation.hpp"
#include "solver/types.hpp"
#include "solver/version.hpp"

namespace cp {

struct RunLog::Impl {
  int file = -1, saved[2] = {-1, -1}, pipe_read[2] = {-1, -1};
  std::mutex file_mutex;
  std::thread pump[2];

  // Copies everything written to fd `which` (1 or 2) to the saved terminal descriptor and to the file.
  void run(int which) {
    char buf[4096];
    for (;;) {
      const ssize_t n = ::read(pipe_read[which], buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      write_all(saved[which], buf, (size_t)n);
      std::lock_guard<std::mutex> lk(file_mutex);
      write_all(file, buf, (size_t)n);
    }
  }
  static void write_all(int fd, const char* b, size_t n) {
    while (n > 0) {
      const ssize_t w = ::write(fd, b, n);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) return;  // a full disk or a closed terminal must not stop the run
      b += w, n -= (size_t)w;
    }
  }
};

RunLog::RunLog(const std::string& dir, const std::string& name) : impl_(std::make_unique<Impl>()), path_(dir + "/" + name) {
  Impl& m = *impl_;
  m.file = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (m.file < 0) throw InputError(path_ + ": cannot open the run log: " + std::strerror(errno));
  std::fflush(stdout), std::fflush(stderr);
  for (int k = 0; k < 2; ++k) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("run log: pipe: " + std::string(std::strerror(errno)));
    m.saved[k] = ::dup(k + 1);
    ::dup2(fds[1], k + 1);
    ::close(fds[1]);
    m.pipe_read[k] = fds[0];
    ::fcntl(fds[0], F_SETFD, FD_CLOEXEC);  // plot scripts inherit 1 and 2, not the read ends
    m.pump[k] = std::thread([&m, k] { m.run(k); });
  }
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // a pipe would make stdout fully buffered: keep lines in order
}

RunLog::~RunLog() {
  Impl& m = *impl_;
  std::fflush(stdout), std::fflush(stderr);
  logger().flush();
  // Restoring 1 and 2 closes the pipes' last write ends: each pump reads to EOF and ends.
  for (int k = 0; k < 2; ++k) ::dup2(m.saved[k], k + 1);
  for (int k = 0; k < 2; ++k) {
    if (m.pump[k].joinable()) m.pump[k].join();
    ::close(m.pipe_read[k]);
    ::close(m.saved[k]);
  }
  ::fsync(m.file);
  ::close(m.file);
}

spdlog::logger& logger() {
  static std::shared_ptr<spdlog::logger> lg = [] {
    auto l = std::make_shared<spdlog::logger>("crushprobe", std::make_shared<spdlog::sinks::stderr_sink_mt>());
    l->set_pattern("%^[%l]%$ %v");
    l->set_level(spdlog::level::info);
    if (const char* e = std::getenv("CRUSHPROBE_LOG_LEVEL")) l->set_level(spdlog::level::from_str(e));
    l->flush_on(spdlog::level::info);
    return l;
  }();
  return *lg;
}

namespace {
std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}
}  // namespace

void log_banner(const std::string& command_line, const std::string& job_file, int threads) {
  char host[256] = "?";
  ::gethostname(host, sizeof host - 1);
  char date[64];
  const std::time_t t = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  Simulation probe;
  auto& l = logger();
  l.info("crushprobe {}, {} on {}", version_string(), date, host);
  l.info("CPU {}, {} hardware threads; {} thread(s); pair kernel {}", cpu_model(), std::thread::hardware_concurrency(), threads,
         to_string(probe.kernel_isa()));
  l.info("command: {}", command_line);
  l.info("job file: {}", job_file.empty() ? "(embedded defaults)" : job_file);
}

}  // namespace cp
