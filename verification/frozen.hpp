// Frozen-state comparison with LAMMPS (see tests/test_lammps_frozen.cpp for what is compared and why):
// a 2000-grain packing at ~3 MPa, one force evaluation in each code with zeroed histories, per-grain errors.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "solver/specimen.hpp"
#include "verification/contacts.hpp"
#include "verification/lammps_session.hpp"

namespace cpv {

using cp::Simulation;
using cp::Vec3;


inline Simulation make_packing() {
  cp::SpecimenSpec spec;
  spec.n_grains = 2000;
  spec.seed = 2016;
  cp::SolverParams prm;
  prm.density_scale = 1e4;  // forces do not depend on masses: only a quick packing is needed
  Simulation s = cp::generated_specimen(spec, {}, {}, prm);
  cp::compact(s, cp::packing_spec(3e6, 0.35, 8000, 5e-2, 0.05), 100);
  cp::Stage shear;
  shear.name = "shear";
  shear.axis[2].mode = cp::AxisControl::Mode::Strain;
  shear.axis[2].rate = 5.0;
  for (int a = 0; a < 2; ++a) {
    shear.axis[a].mode = cp::AxisControl::Mode::Stress;
    shear.axis[a].target = 3e6;
  }
  shear.min_steps = shear.max_steps = 400;
  s.run_stage(shear);
  return s;
}

struct Compared {
  double max_f = 0, max_t = 0;  // max over grains of |crushprobe - LAMMPS| / (sum of |contact forces| [x r])
  double res_f = 0, res_t = 0;  // the same after adding the predicted contact-point gap to crushprobe
  size_t contacts = 0, sliding = 0;
};

// The LAMMPS contact-point convention applied to crushprobe's contacts: one increment s = -k_t dt v_t with
// v_t from the full radii, capped at mu F_n; returns the change of crushprobe's forces and torques it causes.
inline void lammps_convention_gap(const Simulation& s, std::vector<Vec3>& df, std::vector<Vec3>& dt_) {
  const cp::Material& m = s.materials[0];
  const auto prm = cp::HertzMindlin::params(m.G, m.nu, m.mu, m.G, m.nu, m.mu);
  df.assign(s.p.size(), Vec3::Zero());
  dt_.assign(s.p.size(), Vec3::Zero());
  s.for_each_contact([&](const Simulation::ContactView& c) {
    const Vec3 d = s.p.x[c.i] - s.p.x[c.j];
    const Vec3 n = d / d.norm();
    const double ri = s.p.r[c.i], rj = s.p.r[c.j], U = c.overlap;
    const double fn = c.force.dot(n);
    const Vec3 s_cp = c.force - fn * n;
    const Vec3 vr = s.p.v[c.i] - s.p.v[c.j] - (ri * s.p.w[c.i] + rj * s.p.w[c.j]).cross(n);
    const double kt = 8.0 * prm.Gstar * std::sqrt(ri * rj / (ri + rj) * U);
    Vec3 s_l = -kt * s.dt * (vr - vr.dot(n) * n);
    if (s_l.norm() > prm.mu * fn) s_l *= prm.mu * fn / s_l.norm();
    const Vec3 ds = s_l - s_cp;
    df[c.i] += ds;
    df[c.j] -= ds;
    dt_[c.i] -= (ri - 0.5 * U) * n.cross(ds);
    dt_[c.j] -= (rj - 0.5 * U) * n.cross(ds);
  });
}

// One force evaluation in both codes on the state of `base` (histories zeroed), with time step dt.
inline Compared compare(const Simulation& base, double dt, bool zero_spin, const std::string& log) {
  Simulation s = base;
  if (zero_spin)
    for (auto& w : s.p.w) w.setZero();
  s.dt = dt;
  s.import_pair_histories({});
  for (auto& ws : s.wall_shear) std::fill(ws.begin(), ws.end(), Vec3::Zero());
  s.compute_forces();
  const cp::State st = s.measure();

  cpv::LammpsSession L(log);
  cpv::load_state(L, s);
  cpv::add_pair(L, s, s.materials[0].mu);
  cpv::add_walls(L, s);
  L.cmd("neighbor " + cpv::g17(s.skin()) + " bin\nneigh_modify delay 0 every 1 check yes\ntimestep " +
        cpv::g17(dt) + "\nthermo_style custom step atoms pe\nrun 1");
  const auto f = L.gather("f", 3), t = L.gather("torque", 3);

  // Per-grain scales: sum of contact force magnitudes (and times the radius for torques).
  const size_t n = s.p.size();
  std::vector<double> fs(n, 0);
  s.for_each_contact([&](const Simulation::ContactView& c) {
    fs[c.i] += c.force.norm();
    fs[c.j] += c.force.norm();
  });
  s.for_each_wall_contact([&](const Simulation::WallContactView& c) { fs[c.i] += c.fn; });
  std::vector<Vec3> gf, gt;
  lammps_convention_gap(s, gf, gt);
  Compared out;
  out.contacts = st.contacts;
  out.sliding = st.sliding;
  for (size_t k = 0; k < n; ++k) {
    if (fs[k] == 0) continue;
    const size_t q = 3 * (size_t)s.p.id[k];
    const Vec3 fl(f[q], f[q + 1], f[q + 2]), tl(t[q], t[q + 1], t[q + 2]);
    const double sf = fs[k], st_ = fs[k] * s.p.r[k];
    out.max_f = std::max(out.max_f, (s.p.f[k] - fl).norm() / sf);
    out.max_t = std::max(out.max_t, (s.p.t[k] - tl).norm() / st_);
    out.res_f = std::max(out.res_f, (s.p.f[k] + gf[k] - fl).norm() / sf);
    out.res_t = std::max(out.res_t, (s.p.t[k] + gt[k] - tl).norm() / st_);
  }
  std::printf("[ lammps ] dt %.3g spin %s: contacts %zu sliding %zu | max|dF|/sum|F_c| %.3g, max|dT|/(r sum|F_c|) "
              "%.3g | after the predicted gap %.3g, %.3g\n",
              dt, zero_spin ? "0" : "run", out.contacts, out.sliding, out.max_f, out.max_t, out.res_f, out.res_t);
  return out;
}

// LAMMPS mode: crushprobe with a LAMMPS-compatible law (lammps_mindlin or lammps_mindlin_force) and LAMMPS's
// wall/gran planes (nearer plane, s = r touches), walls as frictional as the grains, spins of the run; LAMMPS
// with the same tangential model at grains and walls. One evaluation (histories zero, one increment) in each:
// per-grain forces and torques, per-contact F_n, F_t and sliding flags, and wall forces per grain and axis.
struct ModeCompared {
  double max_f = 0, max_t = 0;  // as Compared
  ContactDiff pairs;            // per-contact, scale = mean F_n
  double max_wall = 0;          // max |wall force difference| / mean F_n
  size_t wall_contacts = 0, wall_only_one = 0;
};
inline ModeCompared compare_mode(const Simulation& base, const std::string& law, double dt, const std::string& log) {
  Simulation s = base;
  s.prm.contact_law = law;
  s.wall_set = lammps_wall_set();
  s.wall_material.mu = s.materials[0].mu;
  s.dt = dt;
  s.import_pair_histories({});
  for (auto& ws : s.wall_shear) std::fill(ws.begin(), ws.end(), Vec3::Zero());
  s.init();
  s.compute_forces();
  const double mu = s.materials[0].mu;

  cpv::LammpsSession L(log);
  cpv::load_state(L, s);
  cpv::add_pair(L, s, mu, lammps_tangential(law));
  cpv::add_walls(L, s, lammps_tangential(law));
  L.cmd("compute pl all pair/local force p1 p2 p3 p4\ncompute pp all property/local patom1 patom2\nneighbor " +
        cpv::g17(s.skin()) + " bin\nneigh_modify delay 0 every 1 check yes\ntimestep " + cpv::g17(dt) +
        "\nthermo_style custom step atoms pe\nrun 1");
  const auto f = L.gather("f", 3), t = L.gather("torque", 3);
  ModeCompared out;
  // Per-contact tables.
  const ContactTable cpc = crushprobe_contacts(s);
  ContactTable lc;
  const int rows = *(int*)lammps_extract_compute(L.handle(), "pl", LMP_STYLE_LOCAL, LMP_SIZE_ROWS);
  auto** pl = (double**)lammps_extract_compute(L.handle(), "pl", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY);
  auto** pp = (double**)lammps_extract_compute(L.handle(), "pp", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY);
  for (int r = 0; r < rows; ++r)
    add_lammps_contact(lc, (uint64_t)pp[r][0], (uint64_t)pp[r][1], pl[r][0], Vec3(pl[r][1], pl[r][2], pl[r][3]), mu);
  const double scale = mean_fn(lc);
  out.pairs = compare_contacts(cpc, lc, scale, mu);
  // Per-grain totals.
  const size_t n = s.p.size();
  std::vector<double> fs(n, 0);
  s.for_each_contact([&](const Simulation::ContactView& c) {
    fs[c.i] += c.force.norm();
    fs[c.j] += c.force.norm();
  });
  s.for_each_wall_contact([&](const Simulation::WallContactView& c) { fs[c.i] += c.fn; });
  for (size_t k = 0; k < n; ++k) {
    if (fs[k] == 0) continue;
    const size_t q = 3 * (size_t)s.p.id[k];
    out.max_f = std::max(out.max_f, (s.p.f[k] - Vec3(f[q], f[q + 1], f[q + 2])).norm() / fs[k]);
    out.max_t = std::max(out.max_t, (s.p.t[k] - Vec3(t[q], t[q + 1], t[q + 2])).norm() / (fs[k] * s.p.r[k]));
  }
  // Walls: per grain and axis (one plane of a pair acts).
  std::vector<std::array<Vec3, 3>> cw(n);
  std::vector<std::array<bool, 3>> cin(n);
  s.for_each_wall_contact_detail([&](const Simulation::WallContactDetail& c) {
    cw[(size_t)s.p.id[c.i]][c.wall / 2] = c.force;
    cin[(size_t)s.p.id[c.i]][c.wall / 2] = c.fn > 0;
  });
  for (int a = 0; a < 3; ++a) {
    const auto w = L.gather_any(("f_w" + std::to_string(a)).c_str(), 8);
    for (size_t id = 0; id < n; ++id) {
      const bool lin = w[8 * id] != 0 && (w[8 * id + 1] != 0 || w[8 * id + 2] != 0 || w[8 * id + 3] != 0);
      out.wall_contacts += lin;
      if (lin != cin[id][a]) {
        ++out.wall_only_one;
        continue;
      }
      if (lin) out.max_wall = std::max(out.max_wall, (cw[id][a] - Vec3(w[8 * id + 1], w[8 * id + 2], w[8 * id + 3])).norm() / scale);
    }
  }
  std::printf("[ lammps ] %s dt %.3g: %zu/%zu contacts (%zu sliding), %zu in one code only, flags off %zu (+%zu in band) | "
              "max|dFn| %.3g, max|dFt| %.3g of mean Fn | grains: max|dF| %.3g, max|dT| %.3g | walls: %zu contacts, %zu in "
              "one only, max|dF| %.3g\n",
              law.c_str(), dt, out.pairs.a, out.pairs.b, out.pairs.sliding, out.pairs.only_one, out.pairs.flags,
              out.pairs.band, out.pairs.max_fn, out.pairs.max_ft, out.max_f, out.max_t, out.wall_contacts,
              out.wall_only_one, out.max_wall);
  return out;
}

}  // namespace cpv
