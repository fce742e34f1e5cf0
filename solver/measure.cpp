// measure(): the macroscopic state (stresses, strains, porosity, coordination, unbalanced force), every sum
// in id order.
#include "solver/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace cp {

State Simulation::measure() const {
  State s;
  s.step = step_count;
  s.time = time;
  s.particles = p.size();
  for (int a = 0; a < 3; ++a) {
    s.stress[a] = wall_stress(a);
    s.length[a] = length(a);
    s.strain[a] = ref_length[a] > 0 ? (ref_length[a] - length(a)) / ref_length[a] : 0;
  }
  // Every floating-point sum runs in id order, so the state does not depend on memory order (spatial sort).
  const size_t n = p.size();
  const bool lists_valid = !topology_changed_ && pstart_.size() == n + 1 && id_order_.size() == n;
  std::vector<uint32_t> ord;
  if (lists_valid) {
    ord = id_order_;
  } else {
    ord.resize(n);
    std::iota(ord.begin(), ord.end(), 0u);
    std::sort(ord.begin(), ord.end(), [&](uint32_t a, uint32_t b) { return p.id[a] < p.id[b]; });
  }
  double vs = 0;
  for (uint32_t k : ord) vs += 4.0 / 3.0 * kPi * p.r[k] * p.r[k] * p.r[k];
  s.porosity = 1.0 - vs / (s.length[0] * s.length[1] * s.length[2]);
  std::vector<int> nc(n, 0);
  double fsum = 0;
  auto visit = [&](size_t k) {
    if (pover_[k] <= 0 || pi_[k] >= n || pj_[k] >= n) return;  // (stale lists after a topology change)
    ++s.contacts;
    s.sliding += pslide_[k];
    nc[pi_[k]]++;
    nc[pj_[k]]++;
    fsum += pair_force(k).norm();
  };
  if (lists_valid) {
    for (uint32_t i : ord)
      for (uint32_t k = pstart_[i]; k < pstart_[i + 1]; ++k) visit(k);
  } else {
    for (size_t k = 0; k < pi_.size(); ++k) visit(k);
  }
  uint64_t wcount = 0;
  for (const uint32_t c : wsum_)  // wall by wall, each in id order
    if (wfn_[c] > 0) {
      ++wcount;
      fsum += wf_[c].norm();
    }
  s.coordination = n ? 2.0 * s.contacts / n : 0;
  uint64_t n0 = 0, n1 = 0;
  for (int c : nc) n0 += (c == 0), n1 += (c == 1);
  const double denom = double(n) - n0 - n1;
  s.mech_coordination = denom > 0 ? (2.0 * s.contacts - n1) / denom : 0;
  double fnet = 0, ke = 0;
  for (uint32_t k : ord) {
    const double m = k < mass_.size() && lists_valid ? mass_[k] : grain_mass(k);
    fnet += p.f[k].norm();
    ke += 0.5 * m * p.v[k].squaredNorm() + 0.5 * (0.4 * m * p.r[k] * p.r[k]) * p.w[k].squaredNorm();
  }
  const uint64_t nct = s.contacts + wcount;
  s.ufr = (nct > 0 && fsum > 0) ? (fnet / n) / (fsum / nct) : 1.0;
  s.kinetic = ke;
  return s;
}

}  // namespace cp
