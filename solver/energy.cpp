// The energy ledger (solver/energy.hpp): what it takes before a step, what it sums after it, and what crushing
// removes. Every sum is serial and in id order (owners by id, each owner's partners by id; walls 0..5, grains by
// id), so the totals are the same for any thread count and memory order; nothing here writes the state.
#include <algorithm>
#include <cmath>
#include <limits>

#include "solver/damping.hpp"
#include "solver/simulation.hpp"

namespace cp {

double EnergyBalance::closure_relative() const {
  return work != 0 ? closure() / std::abs(work) : std::numeric_limits<double>::quiet_NaN();
}

EnergyBalance energy_balance(const EnergyTotals& a, const EnergyTotals& b) {
  EnergyBalance e;
  e.work = b.boundary_work - a.boundary_work;
  e.body_work = b.body_work - a.body_work;
  e.tangential_history = b.tangential_history - a.tangential_history;
  e.d_elastic = b.elastic() - a.elastic();
  e.d_kinetic = b.kinetic() - a.kinetic();
  e.friction = b.friction - a.friction;
  e.damping = b.damping - a.damping;
  e.crushing = b.crushing - a.crushing;
  e.steps = b.steps - a.steps;
  return e;
}

void Simulation::set_energy_ledger(bool on) {
  energy_on_ = on;
  energy_started_ = false;
  energy_ = energy_start_ = EnergyTotals{};
  energy_fresh_.clear();
}

void Simulation::energy_before_step() {
  energy_v_ = p.v;
  energy_w_ = p.w;
  energy_wall_pos_ = wall_pos;
}

void Simulation::energy_after_step() {
  if (pen_.size() != 4 * pi_.size() || wen_.size() != 4 * wk_.size() || energy_v_.size() != p.size()) {
    energy_started_ = false;  // this step's evaluation was not the ledger's (switched on in between): start anew
    return;
  }
  const double h = dt, delta = prm.damping, gz = prm.gravity, ds = prm.density_scale;
  std::array<double, 6> move{};
  for (int wl = 0; wl < 6; ++wl) move[wl] = wall_pos[wl] - energy_wall_pos_[wl];
  // Contacts of this step's evaluation: pairs by owner id then partner id, walls 0..5 (grains in id order).
  const bool fresh = !energy_fresh_.empty();
  auto is_fresh = [&](uint32_t k) { return std::binary_search(energy_fresh_.begin(), energy_fresh_.end(), p.id[k]); };
  double en = 0, et = 0, et0 = 0, fric = 0, frag = 0;
  for (const uint32_t k : id_order_)
    for (uint32_t q = pstart_[k]; q < pstart_[k + 1]; ++q) {
      const double* e = pen_.data() + 4 * (size_t)q;
      en += e[0];
      et += e[1];
      et0 += e[2];
      fric += e[3];
      if (fresh && (is_fresh(k) || is_fresh(pj_[q]))) frag += e[0];
    }
  for (const uint32_t c : wsum_) {  // (entries are stored by grain; wsum_ lists them wall by wall, in id order)
    const double* e = wen_.data() + 4 * (size_t)c;
    en += e[0];
    et += e[1];
    et0 += e[2];
    fric += e[3];
    if (fresh && is_fresh(wk_[c])) frag += e[0];
  }
  energy_fresh_.clear();
  // Grains in id order: kinetic energy at v_{n+1/2}, the damping term's work, gravity's work.
  double kt = 0, kr = 0, damp = 0, body = 0;
  for (const uint32_t k : id_order_) {
    const Vec3 &v0 = energy_v_[k], &w0 = energy_w_[k], &v1 = p.v[k], &w1 = p.w[k];
    kt += 0.5 * mass_[k] * v1.squaredNorm();
    kr += 0.5 * inertia_[k] * w1.squaredNorm();
    if (delta == 0 && gz == 0) continue;
    const Vec3 vb = 0.5 * (v0 + v1), wb = 0.5 * (w0 + w1);
    for (int c = 0; c < 3; ++c) {  // F_d = -delta |F| sign(v_{n-1/2}) (solver/damping.hpp), with its work h F_d . v_bar
      damp += h * delta * std::abs(p.f[k][c]) * damping_sign(v0[c]) * vb[c];
      damp += h * delta * std::abs(p.t[k][c]) * damping_sign(w0[c]) * wb[c];
    }
    if (gz != 0) body -= h * mass_[k] / ds * gz * vb[2];
  }
  EnergyTotals& E = energy_;
  if (energy_started_) {
    double W = 0;
    for (int wl = 0; wl < 6; ++wl)  // inward move: +d for a low wall, -d for a high one
      W += wall_force[wl] * (wl % 2 == 0 ? 1.0 : -1.0) * 0.5 * (energy_wall_move_[wl] + move[wl]);
    E.boundary_work += W;
    E.body_work += body;
    E.tangential_history += et0 - E.elastic_tangential;
    E.friction += fric;
    E.damping += damp;
    E.crushing -= frag;
    ++E.steps;
  }
  E.elastic_normal = en;
  E.elastic_tangential = et;
  E.kinetic_translational = kt;
  E.kinetic_rotational = kr;
  energy_wall_move_ = move;
  if (!energy_started_) energy_start_ = E;
  energy_started_ = true;
}

// Before the dead grains leave (the hook runs after the step, so the lists and energies are those of the step's
// evaluation): their contacts' stored energy (each pair once, also between two dead grains) and kinetic energy.
void Simulation::energy_remove(const std::vector<char>& dead) {
  if (!energy_started_ || !contact_lists_valid() || pen_.size() != 4 * pi_.size()) return;
  double en = 0, et = 0, kt = 0, kr = 0;
  for (const uint32_t k : id_order_) {
    for (uint32_t q = pstart_[k]; q < pstart_[k + 1]; ++q)
      if (dead[k] || dead[pj_[q]]) {
        en += pen_[4 * (size_t)q];
        et += pen_[4 * (size_t)q + 1];
      }
    if (dead[k]) {
      kt += 0.5 * mass_[k] * p.v[k].squaredNorm();
      kr += 0.5 * inertia_[k] * p.w[k].squaredNorm();
    }
  }
  for (const uint32_t c : wsum_)
    if (dead[wk_[c]]) {
      en += wen_[4 * (size_t)c];
      et += wen_[4 * (size_t)c + 1];
    }
  EnergyTotals& E = energy_;
  E.crushing += en + et + kt + kr;
  E.elastic_normal -= en;
  E.elastic_tangential -= et;
  E.kinetic_translational -= kt;
  E.kinetic_rotational -= kr;
}

// The fragments [first, first + count) just appended: their kinetic energy (the masses the next build gives them)
// returns to the specimen; their contacts' energy is taken at their first evaluation (energy_after_step).
void Simulation::energy_add(size_t first, size_t count) {
  if (!energy_started_) return;
  double kt = 0, kr = 0;
  for (size_t k = first; k < first + count; ++k) {
    const double m = grain_mass(k);
    kt += 0.5 * m * p.v[k].squaredNorm();
    kr += 0.5 * (0.4 * m * p.r[k] * p.r[k]) * p.w[k].squaredNorm();
    energy_fresh_.push_back(p.id[k]);
  }
  std::sort(energy_fresh_.begin(), energy_fresh_.end());
  EnergyTotals& E = energy_;
  E.crushing -= kt + kr;
  E.kinetic_translational += kt;
  E.kinetic_rotational += kr;
}

}  // namespace cp
