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
  // Pair histories are keyed by id: take them before indices change (the solver reads them by index).
  std::vector<PairHistory> hist = export_pair_histories();
  std::vector<uint64_t> gone(dead_ids);
  std::sort(gone.begin(), gone.end());
  std::vector<char> dead(n0, 0);
  for (size_t k = 0; k < n0; ++k) dead[k] = std::binary_search(gone.begin(), gone.end(), p.id[k]);
  if (energy_on_) energy_remove(dead);  // the ledger: the stored and kinetic energy the dead grains take away
  p.compact(dead);
  const size_t base = p.size();
  p.resize(base + fragments.size());
  for (size_t q = 0; q < fragments.size(); ++q) {
    const size_t k = base + q;
    p.id[k] = fragments.id[q]; p.x[k] = fragments.x[q]; p.v[k] = fragments.v[q]; p.w[k] = fragments.w[q];
    p.r[k] = fragments.r[q]; p.mat[k] = fragments.mat[q]; p.strength[k] = fragments.strength[q]; p.gen[k] = fragments.gen[q];
  }
  std::erase_if(hist, [&](const PairHistory& h) {
    return std::binary_search(gone.begin(), gone.end(), h.id_lo) || std::binary_search(gone.begin(), gone.end(), h.id_hi);
  });
  import_pair_histories(hist);  // also drops the stale pair lists, rebuilt on the next force evaluation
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
  double rmin = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < p.size(); ++k) rmin = std::min(rmin, p.r[k]);
  if (rmin < rmin_old) update_time_step();
}

}  // namespace cp
