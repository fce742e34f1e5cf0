// replace_particles(): the one place the particle set changes during a run (crushing). What follows a grain is
// keyed by id (ARCHITECTURE.md), so survivors keep their pair histories and fragments start with none.
#include "solver/simulation.hpp"

#include <algorithm>
#include <limits>

namespace cp {

void Simulation::replace_particles(const std::vector<uint64_t>& dead_ids, const Particles& fragments) {
  const size_t n0 = p.size();
  double rmin_old = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < n0; ++k) rmin_old = std::min(rmin_old, p.r[k]);
  // Pair histories follow the grains' ids. Where the grains' places at the last build are known (prev_index_),
  // the last build's lists are kept and the next build carries them over by index; otherwise they are exported
  // by id now, before indices change. Either way the same histories reach the same pairs (tests/test_crushing.cpp).
  const bool by_index = !transfer_by_id && prev_map_usable();
  const bool extend_ok = extend_ok_ && by_index;  // the next build may extend the last one's lists
  std::vector<PairHistory> hist;
  if (!by_index) hist = export_pair_histories();
  std::vector<uint64_t> gone(dead_ids);
  std::sort(gone.begin(), gone.end());
  std::vector<char> dead(n0, 0);
  for (size_t k = 0; k < n0; ++k) dead[k] = std::binary_search(gone.begin(), gone.end(), p.id[k]);
  if (energy_on_) energy_remove(dead);  // the ledger: the stored and kinetic energy the dead grains take away
  if (by_index) {
    if (!carried_) {  // the last build's lists (a second change before the next build keeps them as they are)
      carried_start_.swap(pstart_);
      carried_j_.swap(pj_);
      carried_shear_.swap(pshear_);
      carried_ = true;
    }
    size_t o = 0;
    for (size_t k = 0; k < n0; ++k) {
      if (dead[k]) {
        if (prev_index_[k] != kNew) built_alive_[prev_index_[k]] = 0;
        continue;
      }
      prev_index_[o++] = prev_index_[k];  // (the order of p.compact)
    }
    prev_index_.resize(o);
    prev_index_.resize(o + fragments.size(), kNew);
  }
  p.compact(dead);
  const size_t base = p.size();
  p.resize(base + fragments.size());
  for (size_t q = 0; q < fragments.size(); ++q) {
    const size_t k = base + q;
    p.id[k] = fragments.id[q]; p.x[k] = fragments.x[q]; p.v[k] = fragments.v[q]; p.w[k] = fragments.w[q];
    p.r[k] = fragments.r[q]; p.mat[k] = fragments.mat[q]; p.strength[k] = fragments.strength[q]; p.gen[k] = fragments.gen[q];
  }
  if (by_index) {
    pi_.clear();  // the contact views see no contacts until the next build, as after an import
    need_rebuild_ = true;
  } else {
    std::erase_if(hist, [&](const PairHistory& h) {
      return std::binary_search(gone.begin(), gone.end(), h.id_lo) || std::binary_search(gone.begin(), gone.end(), h.id_hi);
    });
    import_pair_histories(hist);  // also drops the stale pair lists, rebuilt on the next force evaluation
  }
  // Per-particle arrays (masses) must match the new count before anything reads them (measure()): init()
  // recomputes them, with the skin held fixed so that the neighbour lists keep their reach.
  if (p.size() > n0) {
    const double skin_prm = prm.skin;
    prm.skin = skin_;
    init();
    prm.skin = skin_prm;
  }
  if (energy_on_) energy_add(base, fragments.size());  // and what the fragments bring back
  mark_topology_changed();
  extend_ok_ = extend_ok;
  double rmin = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < p.size(); ++k) rmin = std::min(rmin, p.r[k]);
  if (rmin < rmin_old) update_time_step();
}

}  // namespace cp
