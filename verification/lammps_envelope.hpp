// The uncrushable response against LAMMPS: stress probes from one shared state (lammps_refs/envelope_packing:
// packing.data, vars.lmp) run in LAMMPS through liblammps and in crushprobe, with the same servo law.
//
// The servo is a block controller outside both codes: every kBlock steps it reads the six wall forces, and sets
// the inward speed of each axis' walls for the next block, v = g (s_target - s) (capped), with fixed gains
// g = alpha 2 A / (k_c dt kBlock) from the initial state's wall contact stiffness k_c (PFC's servo, applied per
// block). The target ramps linearly from the initial stresses to s0 + ds over kRamp steps, then holds for kHold.
//   LAMMPS: six moving plane regions (`region ... move v_u...`, u redefined per block as a linear function of
//   time) with one `fix wall/gran/region` each (frictionless, explicit stiffnesses), `run kBlock pre no post no`
//   per block, Cundall local damping through `fix external pf/callback` (-delta |F| sign(v) on forces, the same
//   on torques in place; at a block's setup the damping of the step already taken is reused, so block
//   boundaries change nothing); walls read through their per-atom `contacts` arrays, summed in id order.
//   crushprobe: the same walls (six planes, each acting on what it overlaps, s < r: fix wall/gran/region), axis
//   control Velocity set by the same controller, Cundall damping delta, start from LAMMPS's state.
// Seeds: each adds the same tiny random velocity (uniform in +-kPerturb per component) to the grains in both
// codes, so that the chaotic trajectories of each code scatter; strain increments are compared through their
// seed means and scatters. Mode "lammps" runs LAMMPS; any contact law key runs crushprobe with that law.
#pragma once
#include <library.h>

#include <array>
#include <cmath>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "probes/probe.hpp"
#include "solver/io/lammps_io.hpp"
#include "verification/lammps_session.hpp"
#include "verification/two_sphere.hpp"

namespace cpe {

using cp::Vec3;

constexpr int kBlock = 50;          // steps per servo block
constexpr long kRamp = 3000;        // steps of the stress ramp
constexpr long kHold = 5000;        // steps of the hold
constexpr double kAlpha = 0.5;      // servo relaxation per block
constexpr double kMaxRate = 20.0;   // speed cap, as a strain rate [1/s]
constexpr double kMagnitude = 0.01; // |ds| = 1 % of p0 (paper §3.1)
constexpr double kPerturb = 1e-6;   // velocity perturbation per seed [m/s]
constexpr double kDamping = 0.6;    // Cundall local damping (paper §4.5)

inline std::string dir() { return cpv::refs_dir("envelope_packing"); }
inline cpv::CaseParams vars() { return cpv::read_vars(dir() + "/vars.lmp"); }

// The shared state in crushprobe (walls: six independent planes, s < r, frictionless; damping 0.6).
inline cp::Simulation load(const std::string& law) {
  const cpv::CaseParams V = vars();
  cp::Simulation s;
  s.materials[0] = cp::Material{"quartz", V["G"], V["nu"], V["mu"], V["rho"]};
  cp::read_lammps_data(s, dir() + "/packing.data");
  s.prm.damping = kDamping;
  s.prm.skin = V["skin"];
  s.prm.contact_law = law;
  s.dt = V["dt"];
  s.init();
  return s;
}

// Per-seed velocity perturbation by id (the same in both codes).
inline std::vector<Vec3> perturbation(size_t n, int seed) {
  std::mt19937_64 g(7919ull * (uint64_t)seed + 3);
  std::uniform_real_distribution<double> u(-kPerturb, kPerturb);
  std::vector<Vec3> d(n);
  for (auto& v : d) v = Vec3(u(g), u(g), u(g));
  return d;
}

// The block controller: state in, wall speeds out. Both codes call it with their own wall forces.
struct Controller {
  std::array<double, 3> gain{}, s0{}, ds{};
  std::array<double, 3> speed(long step_next_block_end, const std::array<double, 3>& stress,
                              const std::array<double, 3>& length) const {
    const double lam = std::min(1.0, double(step_next_block_end) / double(kRamp));
    std::array<double, 3> v{};
    for (int a = 0; a < 3; ++a) {
      const double vmax = 0.5 * kMaxRate * length[a];
      v[a] = std::clamp(gain[a] * (s0[a] + lam * ds[a] - stress[a]), -vmax, vmax);
    }
    return v;
  }
};

// From the crushprobe state: initial stresses, gains from the summed wall stiffness, the probe increment.
inline Controller controller(const cp::Simulation& base, double alpha_deg) {
  cp::Simulation s = base;
  s.compute_forces();
  Controller c;
  const cp::State st = s.measure();
  cp::ProbeSpec spec;
  spec.alpha_deg = alpha_deg;
  spec.magnitude = kMagnitude;
  spec.magnitude_of = "p";
  c.ds = cp::probe_increment(spec, st);
  for (int a = 0; a < 3; ++a) {
    c.s0[a] = st.stress[a];
    const double kc = s.wall_stiff[2 * a] + s.wall_stiff[2 * a + 1];
    c.gain[a] = kAlpha * 2.0 * s.area(a) / (kc * s.dt * kBlock);
  }
  return c;
}

struct ProbeOut {
  std::array<double, 3> de{};      // strain increments (compression positive)
  std::array<double, 3> stress{};  // final wall stresses
  double der() const { return cp::Rendulic::of(de).r; }
  double dez() const { return de[2]; }
};

// crushprobe with `law`.
inline ProbeOut run_crushprobe(const std::string& law, double alpha_deg, int seed) {
  cp::Simulation s = load(law);
  const Controller c = controller(s, alpha_deg);
  const auto dv = perturbation(s.p.size(), seed);
  for (size_t k = 0; k < s.p.size(); ++k) s.p.v[k] += dv[(size_t)s.p.id[k]];
  std::array<double, 3> L0;
  for (int a = 0; a < 3; ++a) {
    L0[a] = s.length(a);
    s.control[a].mode = cp::AxisControl::Mode::Velocity;
  }
  auto set_speeds = [&](long step_end) {
    std::array<double, 3> st, len;
    for (int a = 0; a < 3; ++a) st[a] = s.wall_stress(a), len[a] = s.length(a);
    const auto v = c.speed(step_end, st, len);
    for (int a = 0; a < 3; ++a) {
      s.control[a].speed = v[a];
      s.wall_vel[2 * a] = v[a];
      s.wall_vel[2 * a + 1] = -v[a];
    }
  };
  s.setup_forces();
  set_speeds(kBlock);
  s.start_from_full_step();
  const long n = kRamp + kHold;
  for (long k = 1; k <= n; ++k) {
    s.compute_forces();
    if (k == n) break;
    if (k % kBlock == 0) set_speeds(k + kBlock);
    s.advance();
  }
  ProbeOut o;
  for (int a = 0; a < 3; ++a) {
    o.de[a] = (L0[a] - s.length(a)) / L0[a];
    o.stress[a] = s.wall_stress(a);
  }
  return o;
}

// Cundall damping for LAMMPS, a fix external pf/callback (see the top).
struct Damping {
  void* lmp = nullptr;
  double delta = kDamping;
  int64_t last = -1;
  std::unordered_map<int, std::array<double, 6>> done;  // by id: the damping force and torque of step `last`
  static void callback(void* ptr, int64_t step, int nlocal, int* ids, double** /*x*/, double** fext) {
    auto* d = static_cast<Damping*>(ptr);
    auto** f = (double**)lammps_extract_atom(d->lmp, "f");
    auto** v = (double**)lammps_extract_atom(d->lmp, "v");
    auto** t = (double**)lammps_extract_atom(d->lmp, "torque");
    auto** w = (double**)lammps_extract_atom(d->lmp, "omega");
    const bool again = step == d->last;  // a block's setup: the forces of this step are those already damped
    for (int i = 0; i < nlocal; ++i) {
      std::array<double, 6>& r = d->done[ids[i]];
      if (!again)
        for (int c = 0; c < 3; ++c) {
          const double sv = (v[i][c] > 0) - (v[i][c] < 0), sw = (w[i][c] > 0) - (w[i][c] < 0);
          r[c] = -(d->delta * std::abs(f[i][c]) * sv);
          r[3 + c] = -(d->delta * std::abs(t[i][c]) * sw);
        }
      for (int c = 0; c < 3; ++c) {
        fext[i][c] = r[c];
        t[i][c] += r[3 + c];
      }
    }
    d->last = step;
  }
};

inline ProbeOut run_lammps(const std::string& tangential, double alpha_deg, int seed, const std::string& log) {
  const cpv::CaseParams V = vars();
  const cp::Simulation base = load("lammps_mindlin_force");  // the state (positions, walls, dt), for the controller
  const Controller c = controller(base, alpha_deg);
  cpv::LammpsSession L(log);
  L.cmd("units si\natom_style sphere\natom_modify map array\nboundary f f f\ncomm_modify vel yes\nnewton on");
  L.cmd("read_data " + dir() + "/packing.data");
  // Velocities: the state's (zero) plus the seed's perturbation, by id.
  {
    const size_t n = base.p.size();
    const auto dv = perturbation(n, seed);
    std::vector<double> v(3 * n);
    for (size_t id = 0; id < n; ++id)
      for (int a = 0; a < 3; ++a) v[3 * id + a] = dv[id][a];
    for (size_t k = 0; k < n; ++k)
      for (int a = 0; a < 3; ++a) v[3 * (size_t)base.p.id[k] + a] += base.p.v[k][a];
    L.scatter("v", 3, v);
  }
  L.cmd("pair_style granular\npair_coeff * * hertz/material " + cpv::g17(V["E"]) + " 0.0 " + cpv::g17(V["nu"]) +
        " damping viscoelastic tangential " + tangential + " NULL 0.0 " + cpv::g17(V["mu"]) + " rolling none twisting none");
  L.cmd("neighbor " + cpv::g17(V["skin"]) + " bin\nneigh_modify delay 0 every 1 check yes\ntimestep " + cpv::g17(V["dt"]) +
        "\nfix 1 all nve/sphere");
  // Walls: plane regions moved by u_<w>(time); one frictionless wall/gran/region each, explicit stiffnesses.
  const char* name[6] = {"xlo", "xhi", "ylo", "yhi", "zlo", "zhi"};
  std::array<double, 6> p0, u{}, v{};
  double t0 = 0;
  for (int w = 0; w < 6; ++w) p0[w] = base.wall_pos[w];
  auto define_u = [&](int w) {
    L.cmd("variable u" + std::string(name[w]) + " equal " + cpv::g17(u[w]) + "+" + cpv::g17(v[w]) + "*(time-" + cpv::g17(t0) + ")");
  };
  for (int w = 0; w < 6; ++w) {
    define_u(w);
    const int a = w / 2;
    std::string pt = "0 0 0", nrm = "0 0 0", mv = "NULL NULL NULL";
    std::array<double, 3> q{0, 0, 0}, nn{0, 0, 0};
    std::array<std::string, 3> m{"NULL", "NULL", "NULL"};
    q[a] = p0[w];
    nn[a] = w % 2 == 0 ? 1 : -1;
    m[a] = "v_u" + std::string(name[w]);
    L.cmd("region r" + std::string(name[w]) + " plane " + cpv::g17(q[0]) + " " + cpv::g17(q[1]) + " " + cpv::g17(q[2]) + " " +
          cpv::g17(nn[0]) + " " + cpv::g17(nn[1]) + " " + cpv::g17(nn[2]) + " side in units box move " + m[0] + " " + m[1] + " " + m[2]);
    L.cmd("fix w" + std::string(name[w]) + " all wall/gran/region granular hertz " + cpv::g17(V["knw"]) +
          " 0.0 tangential mindlin " + cpv::g17(V["ktw"]) + " 0.0 0.0 region r" + name[w] + " contacts");
  }
  Damping damp;
  damp.lmp = L.handle();
  L.cmd("fix ext all external pf/callback 1 1");
  lammps_set_fix_external_callback(L.handle(), "ext", &Damping::callback, &damp);
  L.cmd("thermo_style custom step atoms\nthermo 0");
  const double dt = V["dt"];
  auto positions = [&](long step) {
    std::array<double, 6> pos;
    const double t = step * dt;
    for (int w = 0; w < 6; ++w) pos[w] = p0[w] + (u[w] + v[w] * (t - t0));
    return pos;
  };
  // Wall forces (normal, pushed by the grains) of the last evaluation, summed in id order as crushprobe does.
  auto stresses = [&](long step, std::array<double, 3>& st, std::array<double, 3>& len) {
    const auto pos = positions(step);
    std::array<double, 6> F{};
    for (int w = 0; w < 6; ++w) {
      const auto arr = L.gather_any(("f_w" + std::string(name[w])).c_str(), 8);
      const int a = w / 2;
      const double sgn = w % 2 == 0 ? 1.0 : -1.0;  // force on the grain along the wall normal
      for (size_t id = 0; id < arr.size() / 8; ++id)
        if (arr[8 * id] != 0) F[w] += sgn * arr[8 * id + 1 + a];
    }
    for (int a = 0; a < 3; ++a) len[a] = pos[2 * a + 1] - pos[2 * a];
    for (int a = 0; a < 3; ++a) {
      const double area = len[(a + 1) % 3] * len[(a + 2) % 3];
      st[a] = 0.5 * (F[2 * a] + F[2 * a + 1]) / area;
    }
  };
  auto set_block = [&](long step, const std::array<double, 3>& sp) {
    // New linear pieces from `step` on, continuous in position.
    const auto pos = positions(step);
    t0 = step * dt;
    for (int w = 0; w < 6; ++w) {
      u[w] = pos[w] - p0[w];
      v[w] = (w % 2 == 0 ? 1.0 : -1.0) * sp[w / 2];
      define_u(w);
    }
  };
  std::array<double, 3> L0, st, len;
  for (int a = 0; a < 3; ++a) L0[a] = base.length(a);
  L.cmd("run 0");  // setup: forces of the initial state (no history update)
  stresses(0, st, len);
  set_block(0, c.speed(kBlock, st, len));
  const long n = kRamp + kHold;
  for (long k = 0; k < n; k += kBlock) {
    L.cmd("run " + std::to_string(kBlock) + " pre no post no");
    if (k + kBlock >= n) break;
    stresses(k + kBlock, st, len);
    set_block(k + kBlock, c.speed(k + 2 * kBlock, st, len));
  }
  stresses(n, st, len);
  ProbeOut o;
  for (int a = 0; a < 3; ++a) {
    o.de[a] = (L0[a] - len[a]) / L0[a];
    o.stress[a] = st[a];
  }
  return o;
}

// --- the envelope: directions x seeds in each mode, seed means and scatters ---
constexpr int kDirections = 8;
constexpr int kSeeds = 6;
// Criterion: |mean_a - mean_b| <= kK sqrt(sd_a^2 + sd_b^2), the seed scatter of single runs: the codes differ by
// round-off only, which the trajectories amplify as they amplify the seeds' perturbations.
constexpr double kK = 4.0;

struct Stat {
  double mean = 0, sd = 0;
};
inline Stat stat(const std::vector<double>& v) {
  Stat s;
  for (double x : v) s.mean += x / v.size();
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(s.sd / (v.size() - 1)) : 0;
  return s;
}
struct Direction {
  double alpha = 0;
  std::array<std::vector<ProbeOut>, 3> runs;  // [0] LAMMPS, [1] crushprobe LAMMPS mode, [2] crushprobe paper mode
  // Strain component q (0 de_r, 1 de_z) of mode m: seed mean and scatter.
  Stat of(int m, int q) const {
    std::vector<double> v;
    for (const auto& r : runs[m]) v.push_back(q == 0 ? r.der() : r.dez());
    return stat(v);
  }
  double allowed(int m, int q) const {
    const Stat a = of(0, q), b = of(m, q);
    return kK * std::hypot(a.sd, b.sd);
  }
};
inline const char* kModes[3] = {"lammps", "lammps_mindlin_force", "hertz_mindlin"};

inline std::vector<Direction> run_envelope(const std::string& logdir) {
  std::vector<Direction> out;
  for (int d = 0; d < kDirections; ++d) {
    Direction dir;
    dir.alpha = 360.0 * d / kDirections;
    for (int seed = 1; seed <= kSeeds; ++seed) {
      dir.runs[0].push_back(run_lammps("mindlin/force", dir.alpha, seed, logdir + "/lammps_envelope_" + std::to_string(d) + "_" + std::to_string(seed) + ".log"));
      dir.runs[1].push_back(run_crushprobe("lammps_mindlin_force", dir.alpha, seed));
      dir.runs[2].push_back(run_crushprobe("hertz_mindlin", dir.alpha, seed));
    }
    out.push_back(std::move(dir));
  }
  return out;
}

}  // namespace cpe
