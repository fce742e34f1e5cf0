#include "solver/io/checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <ctime>
#include <filesystem>
#include <unordered_map>

#include <fmt/format.h>

#include "solver/io/io_util.hpp"
#include "solver/stability.hpp"
#include "solver/version.hpp"

namespace cp {

namespace {

using io::H5;

// Layout (all doubles IEEE 64-bit LE; counters uint64; indices int32):
//   /            attrs format, format_version, crushprobe_version, command, density_scale (no date, no object times)
//   /provenance  attrs: the caller's entries
//   /particles   id, x(n,3), v, w, f, t, r, mat, strength, gen; rho (per-grain densities, only if any is set)
//   /materials   name, G, nu, mu, density;  attrs of /wall_material: G, nu, mu
//   /solver      attrs: every SolverParams field (mode and contact_law as their names; no contact_law: hertz_mindlin)
//   /state       wall_pos, wall_vel, wall_force, wall_stiff, ref_length, control_mode (names),
//                control_rate, control_target, control_start; attrs friction_override, max_rate_override,
//                step_count, time, dt, next_id; wall_active, wall_nearer_only, wall_touch_at_zero (int, only if
//                not the default six-plane box)
//   /contacts    pair_id_lo, pair_id_hi, pair_shear(m,3); wall_id, wall_index, wall_shear(k,3)
//   /extra       the caller's named double arrays (attrs labels, units: one per entry, when the caller gives them)
// Every dataset has the attributes units and description (issue 16; not read back).
constexpr const char* kFormat = "crushprobe-checkpoint";
constexpr uint64_t kFormatVersion = 1;

const char* axis_mode_name(AxisControl::Mode m) {
  switch (m) {
    case AxisControl::Mode::Fixed: return "fixed";
    case AxisControl::Mode::Strain: return "strain";
    case AxisControl::Mode::Stress: return "stress";
    case AxisControl::Mode::Velocity: return "velocity";
  }
  return "?";
}

AxisControl::Mode axis_mode_from(const std::string& s) {
  if (s == "fixed") return AxisControl::Mode::Fixed;
  if (s == "strain") return AxisControl::Mode::Strain;
  if (s == "stress") return AxisControl::Mode::Stress;
  if (s == "velocity") return AxisControl::Mode::Velocity;
  throw std::runtime_error("unknown control mode '" + s + "'");
}

template <size_t N> void write_fixed(hid_t loc, const std::string& name, const std::array<double, N>& a, const std::string& units,
                                     const std::string& description) {
  io::write_array(loc, name, a.data(), N);
  io::describe(loc, name, units, description);
}
// A dataset written by `write` (an io:: writer bound to its data), then its units and description.
template <class W> void put(hid_t loc, const std::string& name, W&& write, const std::string& units, const std::string& description) {
  write(loc, name);
  io::describe(loc, name, units, description);
}
template <size_t N> void read_fixed(hid_t loc, const std::string& name, std::array<double, N>& a) {
  const std::vector<double> v = io::read_array<double>(loc, name);
  if (v.size() != N) throw std::runtime_error("dataset " + name + " must have " + std::to_string(N) + " entries");
  std::copy(v.begin(), v.end(), a.begin());
}

void write_all(hid_t f, const Simulation& sim, const std::map<std::string, std::string>& provenance,
               const std::vector<CheckpointArray>& extra) {
  io::set_attr(f, "format", kFormat);
  io::set_attr(f, "format_version", kFormatVersion);
  io::set_attr(f, "crushprobe_version", version_string());
  const auto cmd = provenance.find("command");
  io::set_attr(f, "command", cmd == provenance.end() ? std::string() : cmd->second);
  // Stated at the root as well as in /solver: every output names the mass scaling it was made with.
  io::set_attr(f, "density_scale", sim.prm.density_scale);
  {
    H5 g = io::group_create(f, "provenance");
    for (const auto& [k, v] : provenance) io::set_attr(g, k, v);
  }
  // Particles in id order, whatever their memory order (spatial sort): a state has one file, so a resumed run
  // writes the same bytes as an uninterrupted one (issue 15).
  std::vector<uint32_t> order(sim.p.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return sim.p.id[a] < sim.p.id[b]; });
  {
    Particles p = sim.p;
    p.permute(order);
    H5 g = io::group_create(f, "particles");
    auto arr = [](const auto& v) { return [&v](hid_t l, const std::string& n) { io::write_array(l, n, v); }; };
    auto vec3 = [](const std::vector<Vec3>& v) { return [&v](hid_t l, const std::string& n) { io::write_vec3(l, n, v); }; };
    put(g, "id", arr(p.id), "1", "grain id, stable through reordering and crushing (rows in id order; LAMMPS files add 1)");
    put(g, "x", vec3(p.x), "m", "grain centre (n x 3)");
    put(g, "v", vec3(p.v), "m/s", "grain velocity, half-step (leapfrog) value (n x 3)");
    put(g, "w", vec3(p.w), "rad/s", "grain angular velocity, half-step value (n x 3)");
    put(g, "f", vec3(p.f), "N", "force on the grain from the last evaluation (n x 3)");
    put(g, "t", vec3(p.t), "N m", "torque on the grain from the last evaluation (n x 3)");
    put(g, "r", arr(p.r), "m", "grain radius");
    put(g, "mat", arr(p.mat), "1", "material index (row of /materials)");
    put(g, "strength", arr(p.strength), "Pa", "the grain's crushing strength sigma_lim (paper eq. 2; 0 = not drawn yet)");
    put(g, "gen", arr(p.gen), "1", "breakage generation: 0 original grains, 1 their fragments, ...");
    if (std::any_of(p.rho.begin(), p.rho.end(), [](double r) { return r != 0; }))
      put(g, "rho", arr(p.rho), "kg/m^3", "the grain's own density, its mass made with it (0 = the material's)");
  }
  {
    H5 g = io::group_create(f, "materials");
    std::vector<std::string> name;
    std::vector<double> G, nu, mu, rho;
    for (const Material& m : sim.materials) {
      name.push_back(m.name);
      G.push_back(m.G);
      nu.push_back(m.nu);
      mu.push_back(m.mu);
      rho.push_back(m.density);
    }
    auto arr = [](const std::vector<double>& v) { return [&v](hid_t l, const std::string& n) { io::write_array(l, n, v); }; };
    put(g, "name", [&](hid_t l, const std::string& n) { io::write_strings(l, n, name); }, "-", "material name");
    put(g, "G", arr(G), "Pa", "shear modulus of the grains");
    put(g, "nu", arr(nu), "-", "Poisson's ratio of the grains");
    put(g, "mu", arr(mu), "-", "grain-grain friction coefficient");
    put(g, "density", arr(rho), "kg/m^3", "solid density (before density_scale)");
  }
  {
    H5 g = io::group_create(f, "wall_material");
    io::set_attr(g, "G", sim.wall_material.G);
    io::set_attr(g, "nu", sim.wall_material.nu);
    io::set_attr(g, "mu", sim.wall_material.mu);
  }
  {
    const SolverParams& s = sim.prm;
    H5 g = io::group_create(f, "solver");
    io::set_attr(g, "damping", s.damping);
    io::set_attr(g, "dt_safety", s.dt_safety);
    io::set_attr(g, "density_scale", s.density_scale);
    io::set_attr(g, "skin", s.skin);
    io::set_attr(g, "threads", (int32_t)s.threads);
    io::set_attr(g, "seed", s.seed);
    io::set_attr(g, "servo_alpha", s.servo_alpha);
    io::set_attr(g, "servo_max_rate", s.servo_max_rate);
    io::set_attr(g, "gravity", s.gravity);
    io::set_attr(g, "mode", to_string(s.mode));
    io::set_attr(g, "elastic_mu", s.elastic_mu);
    io::set_attr(g, "mass_floor_radius", s.mass_floor_radius);
    io::set_attr(g, "contact_law", s.contact_law);
  }
  {
    H5 g = io::group_create(f, "state");
    constexpr const char* kWalls = " (walls x-, x+, y-, y+, z-, z+)";
    constexpr const char* kAxes = " (axes x, y, z)";
    if (!sim.wall_set.is_default()) {
      const WallSet& w = sim.wall_set;
      std::vector<int32_t> act, near, zero;
      for (int k = 0; k < 6; ++k) act.push_back(w.active[k]), zero.push_back(w.touch_at_zero[k]);
      for (int a = 0; a < 3; ++a) near.push_back(w.nearer_only[a]);
      auto arr = [](const std::vector<int32_t>& v) { return [&v](hid_t l, const std::string& n) { io::write_array(l, n, v); }; };
      put(g, "wall_active", arr(act), "1", std::string("1 if the wall acts, 0 a half-space left open") + kWalls);
      put(g, "wall_nearer_only", arr(near), "1", std::string("1 if only the nearer wall of the pair acts (LAMMPS fix wall/gran)") + kAxes);
      put(g, "wall_touch_at_zero", arr(zero), "1", std::string("1 if contact starts at s = r (LAMMPS), 0 at s < r") + kWalls);
    }
    write_fixed(g, "wall_pos", sim.wall_pos, "m", std::string("wall position") + kWalls);
    write_fixed(g, "wall_vel", sim.wall_vel, "m/s", std::string("wall velocity") + kWalls);
    write_fixed(g, "wall_force", sim.wall_force, "N", std::string("normal force of the grains on the wall") + kWalls);
    write_fixed(g, "wall_stiff", sim.wall_stiff, "N/m", std::string("summed normal stiffness of the wall's contacts") + kWalls);
    write_fixed(g, "ref_length", sim.ref_length, "m", std::string("reference length of the strains") + kAxes);
    std::vector<std::string> mode;
    std::array<double, 3> rate, target, start;
    for (int a = 0; a < 3; ++a) {
      mode.push_back(axis_mode_name(sim.control[a].mode));
      rate[a] = sim.control[a].rate;
      target[a] = sim.control[a].target;
      start[a] = sim.control[a].start;
    }
    put(g, "control_mode", [&](hid_t l, const std::string& n) { io::write_strings(l, n, mode); }, "-",
        std::string("wall control: fixed, strain, stress (servo) or velocity") + kAxes);
    write_fixed(g, "control_rate", rate, "1/s", std::string("strain rate of strain control (compression positive)") + kAxes);
    write_fixed(g, "control_target", target, "Pa", std::string("target stress of the servo at the end of its ramp") + kAxes);
    write_fixed(g, "control_start", start, "Pa", std::string("stress the servo's ramp starts from (< 0: the stress when the stage starts)") + kAxes);
    if (std::any_of(sim.control.begin(), sim.control.end(), [](const AxisControl& c) { return c.speed != 0; })) {
      const std::array<double, 3> speed{sim.control[0].speed, sim.control[1].speed, sim.control[2].speed};
      write_fixed(g, "control_speed", speed, "m/s", std::string("inward speed of each wall of the axis under velocity control") + kAxes);
    }
    io::set_attr(g, "friction_override", sim.friction_override);
    io::set_attr(g, "max_rate_override", sim.max_rate_override);
    io::set_attr(g, "step_count", sim.step_count);
    io::set_attr(g, "time", sim.time);
    io::set_attr(g, "dt", sim.dt);
    io::set_attr(g, "next_id", sim.next_id);
  }
  {
    H5 g = io::group_create(f, "contacts");
    const auto hist = sim.export_pair_histories();
    std::vector<uint64_t> lo, hi;
    std::vector<Vec3> sh;
    for (const auto& h : hist) {
      lo.push_back(h.id_lo);
      hi.push_back(h.id_hi);
      sh.push_back(h.shear);
    }
    auto ids = [](const std::vector<uint64_t>& v) { return [&v](hid_t l, const std::string& n) { io::write_array(l, n, v); }; };
    auto vec3 = [](const std::vector<Vec3>& v) { return [&v](hid_t l, const std::string& n) { io::write_vec3(l, n, v); }; };
    // The law's history, e.g. "shear force [N]": unit and meaning.
    const std::string hist_of(contact_law(sim.prm.contact_law).history);
    const size_t ob = hist_of.find(" ["), cb = hist_of.rfind(']');
    const std::string hunits = ob != std::string::npos && cb > ob ? hist_of.substr(ob + 2, cb - ob - 2) : "-";
    const std::string hname = hist_of.substr(0, ob) + " (the " + sim.prm.contact_law + " law's tangential history)";
    put(g, "pair_id_lo", ids(lo), "1", "lower grain id of a pair with a contact history");
    put(g, "pair_id_hi", ids(hi), "1", "higher grain id of the pair");
    put(g, "pair_shear", vec3(sh), hunits, hname + " of the pair's contact (m x 3)");
    // Wall histories are indexed by particle position in memory; store them by id so that they do not
    // depend on the particle order, and only the nonzero ones (a few percent of grains touch a wall).
    std::vector<uint64_t> wid;
    std::vector<int32_t> wall;
    std::vector<Vec3> wsh;
    for (int wl = 0; wl < 6; ++wl)
      for (const uint32_t k : order)
        if (k < sim.wall_shear[wl].size() && sim.wall_shear[wl][k].squaredNorm() != 0.0) {
          wid.push_back(sim.p.id[k]);
          wall.push_back(wl);
          wsh.push_back(sim.wall_shear[wl][k]);
        }
    put(g, "wall_id", ids(wid), "1", "grain id of a grain-wall contact history");
    put(g, "wall_index", [&](hid_t l, const std::string& n) { io::write_array(l, n, wall); }, "1", "wall 0..5 (x-, x+, y-, y+, z-, z+)");
    put(g, "wall_shear", vec3(wsh), hunits, hname + " of the grain-wall contact (k x 3)");
  }
  {
    H5 g = io::group_create(f, "extra");
    for (const CheckpointArray& a : extra) {
      if (a.name.empty() || a.name.find('/') != std::string::npos || a.name == ".")
        throw std::runtime_error("invalid extra array name '" + a.name + "'");
      if (!a.labels.empty() && (a.labels.size() != a.values.size() || a.units.size() != a.values.size()))
        throw std::runtime_error("extra array '" + a.name + "': labels and units must have one entry per value");
      io::write_array(g, a.name, a.values);
      H5 ds(H5Dopen2(g, a.name.c_str(), H5P_DEFAULT), H5Dclose, "cannot open dataset " + a.name);
      if (a.labels.empty()) {
        io::set_attr(ds, "units", "-");
      } else {
        io::set_attr_strings(ds, "labels", a.labels);
        io::set_attr_strings(ds, "units", a.units);
      }
      io::set_attr(ds, "description", a.description.empty() ? "state of a step hook (unlabelled)" : a.description);
    }
  }
}

H5 open_checkpoint(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw std::runtime_error("is a directory, not a checkpoint");
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    errno = 0;
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw std::runtime_error(io::errno_text(errno));
    std::fclose(f);
    throw std::runtime_error("not an HDF5 file");
  }
  H5 f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "cannot open HDF5 file");
  if (H5Aexists(f, "format") <= 0 || io::get_attr_string(f, "format") != kFormat) throw std::runtime_error("not a crushprobe checkpoint");
  const uint64_t v = io::get_attr<uint64_t>(f, "format_version");
  if (v > kFormatVersion) throw std::runtime_error(fmt::format("format version {} is newer than this build reads ({})", v, kFormatVersion));
  return f;
}

// Validation on read (issue 15): a state that would run into NaN, or index outside its arrays, is refused naming
// the dataset or attribute ("particles/r: ..."), before any of it reaches the solver.
std::string num(double v) { return fmt::format("{}", v); }
void finite_rows(const std::vector<Vec3>& a, const Particles& p, const char* name) {
  for (size_t k = 0; k < a.size(); ++k)
    if (!a[k].allFinite())
      throw std::runtime_error(fmt::format("particles/{}: not finite at row {} (grain id {}): ({}, {}, {})", name, k, p.id[k], num(a[k].x()),
                                           num(a[k].y()), num(a[k].z())));
}
void require(bool ok, const std::string& field, const std::string& what, double got) {
  if (!ok) throw std::runtime_error(field + ": " + what + " (got " + num(got) + ")");
}

void validate_state(const Simulation& sim) {
  const Particles& p = sim.p;
  if (p.size() == 0) throw std::runtime_error("particles/id: no grains");
  {
    std::unordered_map<uint64_t, size_t> row;
    for (size_t k = 0; k < p.size(); ++k) {
      const auto [it, fresh] = row.emplace(p.id[k], k);
      if (!fresh) throw std::runtime_error(fmt::format("particles/id: id {} appears twice (rows {} and {})", p.id[k], it->second, k));
    }
  }
  finite_rows(p.x, p, "x");
  finite_rows(p.v, p, "v");
  finite_rows(p.w, p, "w");
  finite_rows(p.f, p, "f");
  finite_rows(p.t, p, "t");
  for (size_t k = 0; k < p.size(); ++k) {
    const std::string at = fmt::format(" at row {} (grain id {})", k, p.id[k]);
    require(std::isfinite(p.r[k]) && p.r[k] > 0, "particles/r", "must be finite and > 0" + at, p.r[k]);
    require(std::isfinite(p.strength[k]) && p.strength[k] >= 0, "particles/strength", "must be finite and >= 0" + at, p.strength[k]);
    require(std::isfinite(p.rho[k]) && p.rho[k] >= 0, "particles/rho", "must be finite and >= 0" + at, p.rho[k]);
    require(p.gen[k] >= 0, "particles/gen", "must be >= 0" + at, p.gen[k]);
  }
  for (size_t k = 0; k < sim.materials.size(); ++k) {
    const Material& m = sim.materials[k];
    const std::string at = fmt::format(" (material {})", k);
    require(std::isfinite(m.G) && m.G > 0, "materials/G", "must be finite and > 0" + at, m.G);
    require(m.nu > -1 && m.nu < 0.5, "materials/nu", "must be in (-1, 0.5)" + at, m.nu);
    require(std::isfinite(m.mu) && m.mu >= 0, "materials/mu", "must be finite and >= 0" + at, m.mu);
    require(std::isfinite(m.density) && m.density > 0, "materials/density", "must be finite and > 0" + at, m.density);
  }
  const WallMaterial& wm = sim.wall_material;
  require(std::isfinite(wm.G) && wm.G >= 0, "wall_material/G", "must be finite and >= 0", wm.G);
  require(wm.nu > -1 && wm.nu < 0.5, "wall_material/nu", "must be in (-1, 0.5)", wm.nu);
  require(std::isfinite(wm.mu) && wm.mu >= 0, "wall_material/mu", "must be finite and >= 0", wm.mu);
  const SolverParams& s = sim.prm;
  require(s.damping >= 0 && s.damping < 1, "solver/damping", "must be in [0, 1)", s.damping);
  require(s.dt_safety > 0 && s.dt_safety <= kDtSafetyMax, "solver/dt_safety", "must be in (0, " + num(kDtSafetyMax) + "], the stable range", s.dt_safety);
  require(std::isfinite(s.density_scale) && s.density_scale > 0, "solver/density_scale", "must be finite and > 0", s.density_scale);
  require(std::isfinite(s.skin) && s.skin >= 0, "solver/skin", "must be finite and >= 0", s.skin);
  require(std::isfinite(s.servo_alpha) && s.servo_alpha > 0, "solver/servo_alpha", "must be finite and > 0", s.servo_alpha);
  require(std::isfinite(s.servo_max_rate) && s.servo_max_rate > 0, "solver/servo_max_rate", "must be finite and > 0", s.servo_max_rate);
  require(std::isfinite(s.gravity), "solver/gravity", "must be finite", s.gravity);
  require(std::isfinite(s.elastic_mu) && s.elastic_mu >= 0, "solver/elastic_mu", "must be finite and >= 0", s.elastic_mu);
  require(std::isfinite(s.mass_floor_radius) && s.mass_floor_radius >= 0, "solver/mass_floor_radius", "must be finite and >= 0",
          s.mass_floor_radius);
  for (int a = 0; a < 3; ++a) {
    const double lo = sim.wall_pos[2 * a], hi = sim.wall_pos[2 * a + 1];
    require(std::isfinite(lo), "state/wall_pos", fmt::format("must be finite (wall {})", 2 * a), lo);
    require(std::isfinite(hi), "state/wall_pos", fmt::format("must be finite (wall {})", 2 * a + 1), hi);
    if (!(lo < hi))
      throw std::runtime_error(fmt::format("state/wall_pos: the walls of axis {} are crossed (lo {} >= hi {})", "xyz"[a], num(lo), num(hi)));
  }
  const std::pair<const char*, const std::array<double, 6>*> sixes[] = {
      {"state/wall_vel", &sim.wall_vel}, {"state/wall_force", &sim.wall_force}, {"state/wall_stiff", &sim.wall_stiff}};
  for (const auto& [name, arr] : sixes)
    for (int k = 0; k < 6; ++k) require(std::isfinite((*arr)[k]), name, fmt::format("must be finite (wall {})", k), (*arr)[k]);
  for (int a = 0; a < 3; ++a) {
    require(std::isfinite(sim.ref_length[a]), "state/ref_length", fmt::format("must be finite (axis {})", "xyz"[a]), sim.ref_length[a]);
    const AxisControl& c = sim.control[a];
    require(std::isfinite(c.rate), "state/control_rate", fmt::format("must be finite (axis {})", "xyz"[a]), c.rate);
    require(std::isfinite(c.target), "state/control_target", fmt::format("must be finite (axis {})", "xyz"[a]), c.target);
    require(std::isfinite(c.start), "state/control_start", fmt::format("must be finite (axis {})", "xyz"[a]), c.start);
    require(std::isfinite(c.speed), "state/control_speed", fmt::format("must be finite (axis {})", "xyz"[a]), c.speed);
  }
  require(std::isfinite(sim.friction_override), "state/friction_override", "must be finite", sim.friction_override);
  require(std::isfinite(sim.max_rate_override), "state/max_rate_override", "must be finite", sim.max_rate_override);
  require(std::isfinite(sim.time) && sim.time >= 0, "state/time", "must be finite and >= 0", sim.time);
  require(std::isfinite(sim.dt) && sim.dt >= 0, "state/dt", "must be finite and >= 0", sim.dt);
  // A stored step beyond the stable one (a checkpoint with dt x 200 ran into NaN): the same bound as dt_safety.
  const double dt_max = kDtSafetyMax * sim.rayleigh_time();
  if (sim.dt > dt_max * (1 + 1e-12))
    throw std::runtime_error(fmt::format("state/dt: {:.6e} s exceeds the stable step {:.6e} s ({} x the Rayleigh time of the smallest grain)",
                                         sim.dt, dt_max, num(kDtSafetyMax)));
}

// Pair histories must join two grains of the state, once each, lower id first, with a finite shear.
void validate_pairs(const Simulation& sim, const std::vector<Simulation::PairHistory>& h) {
  std::unordered_map<uint64_t, size_t> row;
  for (size_t k = 0; k < sim.p.size(); ++k) row.emplace(sim.p.id[k], k);
  std::vector<std::pair<uint64_t, uint64_t>> seen;
  seen.reserve(h.size());
  for (size_t k = 0; k < h.size(); ++k) {
    for (uint64_t id : {h[k].id_lo, h[k].id_hi})
      if (!row.count(id))
        throw std::runtime_error(fmt::format("contacts/pair_id_{}: row {} names grain id {}, which is not in the state", id == h[k].id_lo ? "lo" : "hi", k, id));
    if (!(h[k].id_lo < h[k].id_hi))
      throw std::runtime_error(fmt::format("contacts/pair_id_lo: row {} is not below pair_id_hi ({} >= {})", k, h[k].id_lo, h[k].id_hi));
    if (!h[k].shear.allFinite()) throw std::runtime_error(fmt::format("contacts/pair_shear: not finite at row {}", k));
    seen.emplace_back(h[k].id_lo, h[k].id_hi);
  }
  std::sort(seen.begin(), seen.end());
  const auto dup = std::adjacent_find(seen.begin(), seen.end());
  if (dup != seen.end()) throw std::runtime_error(fmt::format("contacts/pair_id_lo: the pair ({}, {}) appears twice", dup->first, dup->second));
}

void read_all(hid_t f, Simulation& sim) {
  {
    H5 g = io::group_open(f, "particles");
    Particles& p = sim.p;
    p.id = io::read_array<uint64_t>(g, "id");
    const size_t n = p.id.size();
    p.x = io::read_vec3(g, "x");
    p.v = io::read_vec3(g, "v");
    p.w = io::read_vec3(g, "w");
    p.f = io::read_vec3(g, "f");
    p.t = io::read_vec3(g, "t");
    p.r = io::read_array<double>(g, "r");
    p.mat = io::read_array<int32_t>(g, "mat");
    p.strength = io::read_array<double>(g, "strength");
    p.gen = io::read_array<int32_t>(g, "gen");
    p.rho = io::exists(g, "rho") ? io::read_array<double>(g, "rho") : std::vector<double>(n, 0.0);
    for (size_t m : {p.x.size(), p.v.size(), p.w.size(), p.f.size(), p.t.size(), p.r.size(), p.mat.size(),
                     p.strength.size(), p.gen.size(), p.rho.size()})
      if (m != n) throw std::runtime_error("particle arrays have different lengths");
  }
  {
    H5 g = io::group_open(f, "materials");
    const auto name = io::read_strings(g, "name");
    const auto G = io::read_array<double>(g, "G"), nu = io::read_array<double>(g, "nu"),
               mu = io::read_array<double>(g, "mu"), rho = io::read_array<double>(g, "density");
    const size_t nm = name.size();
    if (nm == 0 || G.size() != nm || nu.size() != nm || mu.size() != nm || rho.size() != nm)
      throw std::runtime_error("material arrays are empty or of different lengths");
    sim.materials.assign(nm, Material{});
    for (size_t k = 0; k < nm; ++k) sim.materials[k] = Material{name[k], G[k], nu[k], mu[k], rho[k]};
    for (size_t k = 0; k < sim.p.size(); ++k)
      if (sim.p.mat[k] < 0 || (size_t)sim.p.mat[k] >= nm)
        throw std::runtime_error(fmt::format("particles/mat: index {} at row {} (grain id {}) is out of range ({} material(s))", sim.p.mat[k], k,
                                             sim.p.id[k], nm));
  }
  {
    H5 g = io::group_open(f, "wall_material");
    sim.wall_material.G = io::get_attr<double>(g, "G");
    sim.wall_material.nu = io::get_attr<double>(g, "nu");
    sim.wall_material.mu = io::get_attr<double>(g, "mu");
  }
  {
    H5 g = io::group_open(f, "solver");
    SolverParams& s = sim.prm;
    s.damping = io::get_attr<double>(g, "damping");
    s.dt_safety = io::get_attr<double>(g, "dt_safety");
    s.density_scale = io::get_attr<double>(g, "density_scale");
    s.skin = io::get_attr<double>(g, "skin");
    s.threads = io::get_attr<int32_t>(g, "threads");
    s.seed = io::get_attr<uint64_t>(g, "seed");
    s.servo_alpha = io::get_attr<double>(g, "servo_alpha");
    s.servo_max_rate = io::get_attr<double>(g, "servo_max_rate");
    s.gravity = io::get_attr<double>(g, "gravity");
    s.mode = model_mode_from_string(io::get_attr_string(g, "mode"));
    s.elastic_mu = io::get_attr<double>(g, "elastic_mu");
    s.mass_floor_radius = io::get_attr<double>(g, "mass_floor_radius");
    s.contact_law = H5Aexists(g, "contact_law") > 0 ? io::get_attr_string(g, "contact_law") : "hertz_mindlin";
    try {
      contact_law(s.contact_law);
    } catch (const InputError& e) {
      throw std::runtime_error(std::string("contact_law ") + e.what());
    }
  }
  {
    H5 g = io::group_open(f, "state");
    read_fixed(g, "wall_pos", sim.wall_pos);
    read_fixed(g, "wall_vel", sim.wall_vel);
    read_fixed(g, "wall_force", sim.wall_force);
    read_fixed(g, "wall_stiff", sim.wall_stiff);
    read_fixed(g, "ref_length", sim.ref_length);
    sim.wall_set = WallSet{};
    if (io::exists(g, "wall_active")) {
      const auto act = io::read_array<int32_t>(g, "wall_active"), near = io::read_array<int32_t>(g, "wall_nearer_only"),
                 zero = io::read_array<int32_t>(g, "wall_touch_at_zero");
      if (act.size() != 6 || near.size() != 3 || zero.size() != 6) throw std::runtime_error("wall set arrays have wrong lengths");
      for (int k = 0; k < 6; ++k) sim.wall_set.active[k] = act[k] != 0, sim.wall_set.touch_at_zero[k] = zero[k] != 0;
      for (int a = 0; a < 3; ++a) sim.wall_set.nearer_only[a] = near[a] != 0;
    }
    const auto mode = io::read_strings(g, "control_mode");
    if (mode.size() != 3) throw std::runtime_error("control_mode must have 3 entries");
    std::array<double, 3> rate, target, start;
    read_fixed(g, "control_rate", rate);
    read_fixed(g, "control_target", target);
    read_fixed(g, "control_start", start);
    std::array<double, 3> speed{};
    if (io::exists(g, "control_speed")) read_fixed(g, "control_speed", speed);
    for (int a = 0; a < 3; ++a) sim.control[a] = AxisControl{axis_mode_from(mode[a]), rate[a], target[a], start[a], speed[a]};
    sim.friction_override = io::get_attr<double>(g, "friction_override");
    sim.max_rate_override = io::get_attr<double>(g, "max_rate_override");
    sim.step_count = io::get_attr<uint64_t>(g, "step_count");
    sim.time = io::get_attr<double>(g, "time");
    sim.dt = io::get_attr<double>(g, "dt");
    sim.next_id = io::get_attr<uint64_t>(g, "next_id");
  }
  validate_state(sim);
  {
    H5 g = io::group_open(f, "contacts");
    const auto lo = io::read_array<uint64_t>(g, "pair_id_lo"), hi = io::read_array<uint64_t>(g, "pair_id_hi");
    const auto sh = io::read_vec3(g, "pair_shear");
    if (hi.size() != lo.size() || sh.size() != lo.size()) throw std::runtime_error("pair history arrays have different lengths");
    std::vector<Simulation::PairHistory> hist(lo.size());
    for (size_t k = 0; k < lo.size(); ++k) hist[k] = {lo[k], hi[k], sh[k]};
    validate_pairs(sim, hist);
    sim.import_pair_histories(hist);

    const auto wid = io::read_array<uint64_t>(g, "wall_id");
    const auto wall = io::read_array<int32_t>(g, "wall_index");
    const auto wsh = io::read_vec3(g, "wall_shear");
    if (wall.size() != wid.size() || wsh.size() != wid.size()) throw std::runtime_error("wall history arrays have different lengths");
    std::unordered_map<uint64_t, size_t> index;
    for (size_t k = 0; k < sim.p.size(); ++k) index.emplace(sim.p.id[k], k);  // ids are unique (validate_state)
    for (auto& ws : sim.wall_shear) ws.assign(sim.p.size(), Vec3::Zero());
    for (size_t k = 0; k < wid.size(); ++k) {
      const auto it = index.find(wid[k]);
      if (it == index.end()) throw std::runtime_error(fmt::format("contacts/wall_id: row {} names grain id {}, which is not in the state", k, wid[k]));
      if (wall[k] < 0 || wall[k] > 5) throw std::runtime_error(fmt::format("contacts/wall_index: row {} names wall {} (walls are 0..5)", k, wall[k]));
      if (!wsh[k].allFinite()) throw std::runtime_error(fmt::format("contacts/wall_shear: not finite at row {}", k));
      sim.wall_shear[wall[k]][it->second] = wsh[k];
    }
  }
}

[[noreturn]] void read_error(const std::string& path, const std::string& what) {
  throw InputError(path + ": cannot read checkpoint: " + what);
}

herr_t collect_attr(hid_t loc, const char* name, const H5A_info_t*, void* data) {
  auto& out = *static_cast<std::map<std::string, std::string>*>(data);
  try {
    out[name] = io::get_attr_string(loc, name);
  } catch (const std::exception&) {
    return -1;
  }
  return 0;
}

}  // namespace

void write_checkpoint(const Simulation& sim, const std::string& path, const std::map<std::string, std::string>& provenance,
                      const std::vector<CheckpointArray>& extra) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const std::string tmp = io::tmp_path(path);
  bool created = false;
  try {
    errno = 0;
    H5 f(io::file_create(tmp), H5Fclose,
         "cannot create " + tmp + ": " + io::errno_text(errno));
    created = true;
    write_all(f, sim, provenance, extra);
    f.close("cannot close " + tmp);
    io::commit_tmp(tmp, path);
  } catch (const std::exception& e) {
    if (created) std::remove(tmp.c_str());
    throw InputError(path + ": cannot write checkpoint: " + e.what());
  }
}

void read_checkpoint(Simulation& sim, const std::string& path) {
  // A fresh Simulation: the target's internal neighbour data and histories must not leak into the restart,
  // and a failure anywhere leaves the caller's Simulation as it was.
  Simulation fresh;
  try {
    H5 f = open_checkpoint(path);
    read_all(f, fresh);
  } catch (const std::exception& e) {
    read_error(path, e.what());
  }
  fresh.hook = sim.hook;
  sim = std::move(fresh);
}

std::vector<double> read_checkpoint_extra(const std::string& path, const std::string& name) {
  try {
    H5 f = open_checkpoint(path);
    H5 g = io::group_open(f, "extra");
    if (!io::exists(g, name)) throw std::runtime_error("no extra array '" + name + "'");
    return io::read_array<double>(g, name);
  } catch (const std::exception& e) {
    read_error(path, e.what());
  }
}

bool has_checkpoint_extra(const std::string& path, const std::string& name) {
  try {
    H5 f = open_checkpoint(path);
    if (!io::exists(f, "extra")) return false;
    H5 g = io::group_open(f, "extra");
    return io::exists(g, name);
  } catch (const std::exception& e) {
    read_error(path, e.what());
  }
}

std::map<std::string, std::string> read_checkpoint_provenance(const std::string& path) {
  try {
    H5 f = open_checkpoint(path);
    std::map<std::string, std::string> out;
    H5 g = io::group_open(f, "provenance");
    hsize_t idx = 0;
    io::check(H5Aiterate2(g, H5_INDEX_NAME, H5_ITER_INC, &idx, collect_attr, &out), "cannot read provenance");
    for (const char* k : {"crushprobe_version", "command"}) out[k] = io::get_attr_string(f, k);
    // Checkpoints before issue 15 carried their date; the date of a run is now in its run.json (no times in HDF5).
    if (H5Aexists(f, "date") > 0) out["date"] = io::get_attr_string(f, "date");
    out["density_scale"] = fmt::format("{:.17g}", io::get_attr<double>(f, "density_scale"));
    return out;
  } catch (const std::exception& e) {
    read_error(path, e.what());
  }
}

}  // namespace cp
