#include "probes/probe_store.hpp"

#include <fmt/core.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "solver/io/io_util.hpp"

namespace cp {

namespace {
constexpr const char* kMagic = "crushprobe-probe 1";
std::string num(double v) { return fmt::format("{:.17g}", v); }

struct Reader {
  std::istringstream in;
  std::string path;
  std::string word() {
    std::string w;
    if (!(in >> w)) throw InputError(path + ": truncated probe record");
    return w;
  }
  void expect(const char* key) {
    const std::string w = word();
    if (w != key) throw InputError(path + ": probe record: expected '" + key + "', found '" + w + "'");
  }
  double d() {
    const std::string w = word();
    char* end = nullptr;
    const double v = std::strtod(w.c_str(), &end);
    if (end == w.c_str() || *end) throw InputError(path + ": probe record: '" + w + "' is not a number");
    return v;
  }
  uint64_t u() {
    const std::string w = word();
    char* end = nullptr;
    const unsigned long long v = std::strtoull(w.c_str(), &end, 10);
    if (end == w.c_str() || *end) throw InputError(path + ": probe record: '" + w + "' is not a count");
    return v;
  }
};
std::string event_line(const CrushEvent& e) {
  return fmt::format("{} {} {} {} {} {} {} {} {} {} {} {} {} {} {} {}\n", e.step, num(e.time), e.id, e.generation, num(e.x[0]),
                     num(e.x[1]), num(e.x[2]), num(e.radius), num(e.force), num(e.limit_force), num(e.mother_mass),
                     num(e.mass_lost), num(e.rotation.w()), num(e.rotation.x()), num(e.rotation.y()), num(e.rotation.z()));
}
CrushEvent read_event(Reader& rd) {
  CrushEvent e;
  e.step = rd.u(), e.time = rd.d(), e.id = rd.u(), e.generation = (int32_t)rd.d();
  for (int a = 0; a < 3; ++a) e.x[a] = rd.d();
  e.radius = rd.d(), e.force = rd.d(), e.limit_force = rd.d(), e.mother_mass = rd.d(), e.mass_lost = rd.d();
  const double w = rd.d(), x = rd.d(), y = rd.d(), z = rd.d();
  e.rotation = Eigen::Quaterniond(w, x, y, z);
  return e;
}
constexpr const char* kEventsMagic = "crushprobe-crush-events 1";
}  // namespace

void save_crush_events(const std::string& path, const std::vector<CrushEvent>& events) {
  std::string s = std::string(kEventsMagic) + fmt::format("\nevents {}\n", events.size());
  for (const CrushEvent& e : events) s += event_line(e);
  s += "end\n";
  io::write_text_atomic(path, s, "crushing events record");
}

std::vector<CrushEvent> load_crush_events(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw InputError(path + ": cannot resume the crushing events: cannot open");
  std::stringstream buf;
  buf << f.rdbuf();
  const std::string text = buf.str();
  if (text.rfind(std::string(kEventsMagic) + "\n", 0) != 0) throw InputError(path + ": not a crushprobe crushing events record");
  Reader rd{std::istringstream(text.substr(std::string(kEventsMagic).size() + 1)), path};
  rd.expect("events");
  std::vector<CrushEvent> v(rd.u());
  for (CrushEvent& e : v) e = read_event(rd);
  rd.expect("end");
  return v;
}

CheckpointArray crush_events_array(const std::string& name, const std::vector<CrushEvent>& events) {
  CheckpointArray a;
  a.name = name;
  a.description = "the crushing events so far, 16 values each: step, time [s], mother id, generation, x y z [m], radius [m], force "
                  "[N], limit_force [N], mother_mass [kg], mass_lost [kg], split rotation quaternion w x y z";
  for (const CrushEvent& e : events) {
    const double v[16] = {(double)e.step, e.time, (double)e.id, (double)e.generation, e.x[0], e.x[1], e.x[2], e.radius, e.force,
                          e.limit_force, e.mother_mass, e.mass_lost, e.rotation.w(), e.rotation.x(), e.rotation.y(), e.rotation.z()};
    a.values.insert(a.values.end(), v, v + 16);
  }
  return a;
}

std::vector<CrushEvent> crush_events_of_array(const std::vector<double>& v, const std::string& where) {
  if (v.size() % 16) throw InputError(where + ": cannot resume the crushing events: " + std::to_string(v.size()) + " values, not 16 per event");
  std::vector<CrushEvent> out(v.size() / 16);
  for (size_t k = 0; k < out.size(); ++k) {
    const double* x = v.data() + 16 * k;
    CrushEvent& e = out[k];
    e.step = (uint64_t)x[0], e.time = x[1], e.id = (uint64_t)x[2], e.generation = (int32_t)x[3];
    e.x = Vec3(x[4], x[5], x[6]);
    e.radius = x[7], e.force = x[8], e.limit_force = x[9], e.mother_mass = x[10], e.mass_lost = x[11];
    e.rotation = Eigen::Quaterniond(x[12], x[13], x[14], x[15]);
  }
  return out;
}

void save_probe(const std::string& path, const ProbeResult& r) {
  std::string s = std::string(kMagic) + "\n";
  s += fmt::format("alpha_deg {}\nconvention {}\nmode {}\n", num(r.alpha_deg), r.convention.empty() ? "-" : r.convention, (int)r.mode);
  s += fmt::format("dsigma {} {} {}\ndstrain {} {} {}\n", num(r.dsigma[0]), num(r.dsigma[1]), num(r.dsigma[2]), num(r.dstrain[0]),
                   num(r.dstrain[1]), num(r.dstrain[2]));
  s += fmt::format("steps {}\ncrush_events {}\nmass_lost_fraction {}\nsliding_contacts_max {}\n", r.steps, r.crush_events,
                   num(r.mass_lost_fraction), r.sliding_contacts_max);
  s += fmt::format("equilibrated {}\novershoot {}\nmax_stress_error {}\n", (int)r.equilibrated, (int)r.overshoot, num(r.max_stress_error));
  s += fmt::format("history {}\n", r.history.size());
  for (const auto& h : r.history) s += fmt::format("{} {} {} {} {}\n", num(h[0]), num(h[1]), num(h[2]), num(h[3]), num(h[4]));
  s += fmt::format("crushed_ids {}\n", r.crushed_ids.size());
  for (const uint64_t id : r.crushed_ids) s += fmt::format("{}\n", id);
  s += fmt::format("crush_log {}\n", r.crush_log.size());
  for (const CrushEvent& e : r.crush_log) s += event_line(e);
  if (r.has_energy) {  // the energy ledger (only when it ran: records without it read as before)
    s += "energy";
    for (const EnergyField& f : kEnergyFields) s += " " + num(r.energy.*f.value);
    s += fmt::format(" {}\n", r.energy.steps);
  }
  if (r.avalanche_stopped) s += "avalanche_stopped\n";  // probe.avalanche_fraction cut the hold (else absent)
  if (r.strain_stopped) s += "strain_stopped\n";        // probe.max_strain cut the hold (else absent)
  s += "end\n";
  io::write_text_atomic(path, s, "probe record");
}

bool load_probe(const std::string& path, ProbeResult& out) {
  std::ifstream f(path);
  if (!f) return false;
  std::stringstream buf;
  buf << f.rdbuf();
  const std::string text = buf.str();
  if (text.size() < 4 || text.compare(text.size() - 4, 4, "end\n") != 0) return false;  // torn: recompute
  if (text.rfind(std::string(kMagic) + "\n", 0) != 0) throw InputError(path + ": not a crushprobe probe record");
  Reader rd{std::istringstream(text.substr(std::string(kMagic).size() + 1)), path};
  ProbeResult r;
  rd.expect("alpha_deg"), r.alpha_deg = rd.d();
  rd.expect("convention"), r.convention = rd.word();
  if (r.convention == "-") r.convention.clear();
  rd.expect("mode"), r.mode = (ModelMode)rd.u();
  rd.expect("dsigma");
  for (double& v : r.dsigma) v = rd.d();
  rd.expect("dstrain");
  for (double& v : r.dstrain) v = rd.d();
  rd.expect("steps"), r.steps = rd.u();
  rd.expect("crush_events"), r.crush_events = rd.u();
  rd.expect("mass_lost_fraction"), r.mass_lost_fraction = rd.d();
  rd.expect("sliding_contacts_max"), r.sliding_contacts_max = rd.u();
  rd.expect("equilibrated"), r.equilibrated = rd.u() != 0;
  rd.expect("overshoot"), r.overshoot = rd.u() != 0;
  rd.expect("max_stress_error"), r.max_stress_error = rd.d();
  rd.expect("history");
  r.history.resize(rd.u());
  for (auto& h : r.history)
    for (double& v : h) v = rd.d();
  rd.expect("crushed_ids");
  r.crushed_ids.resize(rd.u());
  for (uint64_t& id : r.crushed_ids) id = rd.u();
  rd.expect("crush_log");
  r.crush_log.resize(rd.u());
  for (CrushEvent& e : r.crush_log) e = read_event(rd);
  std::string w = rd.word();
  if (w == "energy") {
    EnergyBalance& e = r.energy;
    r.has_energy = true;
    for (const EnergyField& f : kEnergyFields) e.*f.value = rd.d();
    e.steps = rd.u();
    w = rd.word();
  }
  if (w == "avalanche_stopped") {
    r.avalanche_stopped = true;
    w = rd.word();
  }
  if (w == "strain_stopped") {
    r.strain_stopped = true;
    w = rd.word();
  }
  if (w != "end") throw InputError(path + ": probe record: expected 'end', found '" + w + "'");
  out = std::move(r);
  return true;
}

}  // namespace cp
