#include "app/handover.hpp"

#include <fmt/core.h>

#include "app/sections.hpp"
#include "solver/io/checkpoint.hpp"

namespace cp {

using namespace schema;

void FileSettings::fail(const std::string& key, const std::string& what) const {
  throw InputError(key_message(source, set, key, what));
}

namespace {

// Copies the value of every key of section `s` (prefix.key) the file sets from `file` to `state`.
template <class T>
void apply_rows(const Section<T>& s, const std::map<std::string, int>& set, T file, T& state, std::vector<std::string>* applied) {
  for (const Row<T>& r : s.rows) {
    const std::string key = s.name + "." + r.key;
    if (!set.count(key)) continue;
    const Ref from = r.ref(file), to = r.ref(state);
    const std::string before = format_value(to);
    std::visit([&](auto* f) { *std::get<std::remove_const_t<decltype(f)>>(to) = *f; }, from);
    if (applied) applied->push_back(key + " = " + format_value(to) + " (state: " + before + ")");
  }
}

template <class T> void summarise(const Section<T>& s, const std::map<std::string, int>& set, T v, std::string& out) {
  for (const Row<T>& r : s.rows)
    if (set.count(s.name + "." + r.key)) out += (out.empty() ? "" : "; ") + s.name + "." + r.key + " = " + format_value(r.ref(v));
}

// The strength law the state's strengths were drawn with: from its crushing record (format 2), else from the job
// file it embeds; false when neither says.
bool state_strength_law(const std::string& path, CrushParams& law) {
  try {
    if (CrushModel::saved_strength_law(read_checkpoint_extra(path, "crushing"), law)) return true;
  } catch (const InputError&) {
    // no crushing record
  }
  if (!read_checkpoint_provenance(path).count("config")) return false;
  try {
    const JobConfig c = job_of_checkpoint(path);
    if (!c.crushing.enabled) return false;
    law = c.crushing.params;
    return true;
  } catch (const InputError&) {
    return false;  // a job file this version no longer reads
  }
}

}  // namespace

JobConfig job_of_checkpoint(const std::string& path) {
  const auto prov = read_checkpoint_provenance(path);
  const auto it = prov.find("config");
  return it != prov.end() ? parse_job_file(it->second, path + " (embedded job file)")
                          : parse_job_file(default_config_text(), "<embedded default>");
}

std::string FileSettings::summary() const {
  std::string out;
  summarise(sections::solver(), set, solver, out);
  summarise(sections::contact(), set, solver, out);
  summarise(sections::material(), set, material, out);
  summarise(sections::walls(), set, walls, out);
  summarise(sections::crushing(), set, crushing, out);
  return out;
}

HandedOver open_checkpoint(const std::string& path, const FileSettings& f) {
  HandedOver h;
  Simulation& sim = h.sim;
  try {
    read_checkpoint(sim, path);
  } catch (const InputError& e) {
    f.fail(f.checkpoint_key, e.what());
  }
  const double dt_state = sim.dt;
  apply_rows(sections::solver(), f.set, f.solver, sim.prm, &h.applied);
  apply_rows(sections::contact(), f.set, f.solver, sim.prm, &h.applied);
  for (size_t k = 0; k < sim.materials.size(); ++k) apply_rows(sections::material(), f.set, f.material, sim.materials[k], k ? nullptr : &h.applied);
  apply_rows(sections::walls(), f.set, f.walls, sim.wall_material, &h.applied);
  // The time step follows from these (Rayleigh time of the smallest grain): recomputed when one of them is set.
  for (const char* k : {"solver.dt_safety", "solver.density_scale", "material.G", "material.nu", "material.density"})
    if (f.set.count(k)) sim.dt = 0;
  const CrushingSpec& c = f.crushing;
  if (c.enabled) {
    bool drawn = false;
    for (double s : sim.p.strength) drawn |= s > 0;
    if (c.redraw_strengths) {
      std::fill(sim.p.strength.begin(), sim.p.strength.end(), 0.0);
      CrushModel(c.params).assign_strengths(sim);
      h.applied.push_back(fmt::format("strengths redrawn (crushing.redraw_strengths): sigma_lim0 = {}, d0 = {}, m = {}, var = {}, truncation = {}",
                                      format_number(c.params.sigma_lim0), format_number(c.params.d0), format_number(c.params.m),
                                      format_number(c.params.var), format_number(c.params.truncation)));
    } else if (drawn) {
      CrushParams law;
      if (!state_strength_law(path, law)) {
        h.applied.push_back("strengths: the state's (the law they were drawn with is not recorded in " + path + ")");
      } else {
        const std::pair<const char*, double CrushParams::*> keys[] = {{"sigma_lim0", &CrushParams::sigma_lim0}, {"d0", &CrushParams::d0},
                                                                       {"m", &CrushParams::m}, {"var", &CrushParams::var},
                                                                       {"truncation", &CrushParams::truncation}};
        for (const auto& [name, m] : keys)
          if (c.params.*m != law.*m)
            f.fail(std::string("crushing.") + name,
                   fmt::format("{} differs from the state's {} (its grains' strengths were drawn with it): set "
                               "crushing.redraw_strengths = true to draw them anew, or crushing.{} = {}",
                               format_number(c.params.*m), format_number(law.*m), name, format_number(law.*m)));
      }
    }
    if (apply_fragment_mass_scaling(sim, c))
      h.applied.push_back(fmt::format("fragment mass scaling below r = {:.4e} m (crushing.fragment_mass_scaling)", sim.prm.mass_floor_radius));
  }
  sim.prm.threads = f.threads;
  sim.init();
  if (sim.dt != dt_state) h.applied.push_back(fmt::format("time step {:.6e} s (state: {:.6e} s)", sim.dt, dt_state));
  return h;
}

}  // namespace cp
