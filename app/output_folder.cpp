#include "app/output_folder.hpp"

#include <csignal>
#include <cstdlib>

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>
#include <zlib.h>

#include <fmt/core.h>

#include <cerrno>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <algorithm>
#include <fstream>
#include <regex>
#include <sstream>
#include <vector>

#include "solver/io/io_util.hpp"
#include "solver/types.hpp"
#include "solver/version.hpp"

namespace cp {

namespace fs = std::filesystem;

namespace {
std::string g_command = "crushprobe";

std::string host_name() {
  char h[256] = {};
  if (::gethostname(h, sizeof h - 1) != 0) return "?";
  return h;
}

std::string utc_iso() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// CRC-32 (zlib) of a file, streamed.
std::string crc32_of(const fs::path& p, uintmax_t& bytes) {
  std::ifstream in(p, std::ios::binary);
  uLong crc = crc32(0L, Z_NULL, 0);
  std::vector<char> buf(1 << 16);
  bytes = 0;
  while (in) {
    in.read(buf.data(), (std::streamsize)buf.size());
    const std::streamsize n = in.gcount();
    if (n <= 0) break;
    crc = crc32(crc, reinterpret_cast<const Bytef*>(buf.data()), (uInt)n);
    bytes += (uintmax_t)n;
  }
  return fmt::format("{:08x}", (unsigned long)crc);
}

bool is_temporary(const std::string& name) {
  static const std::regex re(R"(.*\.tmp\.[0-9]+$)");
  return std::regex_match(name, re);
}
}  // namespace

void set_command_line(int argc, char** argv) {
  std::string s;
  for (int k = 0; k < argc; ++k) s += (k ? " " : "") + std::string(k == 0 ? "crushprobe" : argv[k]);
  g_command = s;
}
const std::string& command_line() { return g_command; }

OutputFolder::OutputFolder(std::string dir) : dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw InputError(dir_ + ": key 'job.output': cannot create the directory (" + ec.message() + ")");
  lock_ = dir_ + "/.crushprobe.lock";
  const std::string me = fmt::format("{} {}\n", ::getpid(), host_name());
  for (int attempt = 0; attempt < 2; ++attempt) {
    const int fd = ::open(lock_.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd >= 0) {
      const bool ok = ::write(fd, me.data(), me.size()) == (ssize_t)me.size();
      ::close(fd);
      if (!ok) throw InputError(lock_ + ": cannot write the output folder's lock");
      return;
    }
    if (errno != EEXIST) throw InputError(lock_ + ": cannot create the output folder's lock: " + io::errno_text(errno));
    std::istringstream in(slurp(lock_));
    long pid = 0;
    std::string host;
    in >> pid >> host;
    const bool alive = pid > 0 && (::kill((pid_t)pid, 0) == 0 || errno == EPERM);
    if (host == host_name() && !alive) {  // left by a killed run on this machine: take it over
      std::remove(lock_.c_str());
      continue;
    }
    lock_.clear();
    throw InputError(fmt::format("{}: key 'job.output': the folder is in use by process {} on {} (its lock {}/.crushprobe.lock; "
                                 "remove it if that run is gone)",
                                 dir_, pid, host.empty() ? "?" : host, dir_));
  }
  lock_.clear();
  throw InputError(dir_ + ": key 'job.output': cannot take the output folder's lock");
}

OutputFolder::~OutputFolder() {
  if (!lock_.empty()) std::remove(lock_.c_str());
}

int remove_dead_temporaries(const std::string& dir) {
  int n = 0;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (!it->is_regular_file() || !is_temporary(name)) continue;
    const long pid = std::strtol(name.substr(name.rfind('.') + 1).c_str(), nullptr, 10);
    if (pid > 0 && ::kill((pid_t)pid, 0) != 0 && errno == ESRCH && fs::remove(it->path(), ec)) ++n;
  }
  return n;
}

int OutputFolder::remove_stale_temporaries() const {
  int n = 0;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir_, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
    if (it->is_regular_file() && is_temporary(it->path().filename().string()) && fs::remove(it->path(), ec)) ++n;
  return n;
}

void OutputFolder::start(const std::string& command, const std::string& job_file, const std::string& kind,
                         const std::string& config, int resumed) {
  command_ = command, job_file_ = job_file, kind_ = kind, config_ = config, resumed_ = resumed;
  started_ = utc_iso();
  io::write_text_atomic(dir_ + "/job.toml", config, "job copy");
  write_manifest("running", "", "", false);
}

void OutputFolder::finish(const std::string& status, const std::string& message, const std::string& resume) {
  write_manifest(status, message, resume, true);
}

void OutputFolder::write_manifest(const std::string& status, const std::string& message, const std::string& resume,
                                  bool files) const {
  using io::json_string;
  std::string js = "{\n";
  auto kv = [&](const char* k, const std::string& v) { js += fmt::format("  {}: {},\n", json_string(k), json_string(v)); };
  kv("format", "crushprobe-run");
  js += "  \"format_version\": 1,\n";
  kv("command", command_);
  kv("crushprobe_version", version_string());
  kv("job_file", job_file_);
  kv("kind", kind_);
  kv("config", config_);
  kv("started", started_);
  kv("ended", status == "running" ? "" : utc_iso());
  kv("status", status);
  kv("message", message);
  kv("resume", resume);
  js += fmt::format("  \"resumed\": {},\n  \"files\": [", resumed_);
  if (files) {
    std::vector<fs::path> paths;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(dir_, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (it->is_regular_file() && name != "run.json" && name != ".crushprobe.lock" && !is_temporary(name)) paths.push_back(it->path());
    }
    std::sort(paths.begin(), paths.end());
    for (size_t k = 0; k < paths.size(); ++k) {
      uintmax_t bytes = 0;
      const std::string crc = crc32_of(paths[k], bytes);
      js += fmt::format("{}\n    {{\"path\": {}, \"bytes\": {}, \"crc32\": \"{}\"}}", k ? "," : "",
                        json_string(fs::relative(paths[k], dir_).string()), bytes, crc);
    }
    if (!paths.empty()) js += "\n  ";
  }
  js += "]\n}\n";
  io::write_text_atomic(dir_ + "/run.json", js, "run manifest");
}

std::string manifest_status(const std::string& dir) {
  static const std::regex re(R"re("status": "([a-z]*)")re");
  std::smatch m;
  const std::string s = slurp(dir + "/run.json");
  return std::regex_search(s, m, re) ? m[1].str() : "";
}

namespace {
// The string value of `key` in <dir>/run.json ("" if absent), JSON escapes undone.
std::string manifest_string(const std::string& dir, const std::string& key, bool* found = nullptr) {
  const std::regex re("\"" + key + R"re(": "((?:[^"\\]|\\.)*)")re");
  std::smatch m;
  const std::string s = slurp(dir + "/run.json");
  if (found) *found = false;
  if (!std::regex_search(s, m, re)) return "";
  if (found) *found = true;
  std::string out, v = m[1].str();
  for (size_t k = 0; k < v.size(); ++k) {
    if (v[k] != '\\' || k + 1 >= v.size()) {
      out += v[k];
      continue;
    }
    const char e = v[++k];
    if (e == 'n') out += '\n';
    else if (e == 't') out += '\t';
    else if (e == 'u' && k + 4 < v.size()) out += (char)std::stoi(v.substr(k + 1, 4), nullptr, 16), k += 4;
    else out += e;
  }
  return out;
}
}  // namespace

std::string manifest_job_file(const std::string& dir) {
  bool found = false;
  std::string f = manifest_string(dir, "job_file", &found);
  return found ? f : dir + "/job.toml";
}

std::string manifest_command(const std::string& dir) { return manifest_string(dir, "command"); }

std::string manifest_config(const std::string& dir, int* resumed) {
  const std::string p = dir + "/job.toml";
  if (!fs::is_regular_file(p))
    throw InputError(p + ": cannot resume: the folder has no job.toml (not the output folder of a crushprobe run job)");
  if (resumed) {
    static const std::regex re(R"re("resumed": ([0-9]+))re");
    std::smatch m;
    const std::string s = slurp(dir + "/run.json");
    *resumed = std::regex_search(s, m, re) ? std::stoi(m[1].str()) : 0;
  }
  return slurp(p);
}

}  // namespace cp
