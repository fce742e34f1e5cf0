// The neighbour list (ARCHITECTURE.md, the step, 1): spatial order, the half list with incoming pairs, wall
// candidates, and contact histories carried over by index or by id.
#include "solver/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "solver/parallel.hpp"

namespace cp {

std::vector<Simulation::PairHistory> Simulation::export_pair_histories() const {
  if (have_pending_ && pi_.empty()) return pending_;
  std::vector<PairHistory> h;
  if (carried_) {  // grains replaced since the last build: its lists, less the pairs of removed grains
    for (size_t i = 0; i + 1 < carried_start_.size(); ++i)
      for (uint32_t q = carried_start_[i]; q < carried_start_[i + 1]; ++q) {
        const uint32_t j = carried_j_[q];
        if (carried_shear_[q].squaredNorm() == 0.0 || !built_alive_[i] || !built_alive_[j]) continue;
        h.push_back({build_ids_[i], build_ids_[j], carried_shear_[q]});
      }
  }
  for (size_t k = 0; k < pi_.size(); ++k) {
    if (pshear_[k].squaredNorm() == 0.0) continue;
    // Ids as they were when the list was built: valid even after grains were added or removed since.
    const uint64_t a = build_ids_[pi_[k]], b = build_ids_[pj_[k]];
    h.push_back({a, b, pshear_[k]});  // owner has the lower id by construction
  }
  std::sort(h.begin(), h.end(), [](const PairHistory& u, const PairHistory& v) {
    return u.id_lo != v.id_lo ? u.id_lo < v.id_lo : u.id_hi < v.id_hi;
  });
  return h;
}

void Simulation::import_pair_histories(const std::vector<PairHistory>& h) {
  pending_ = h;
  std::sort(pending_.begin(), pending_.end(), [](const PairHistory& u, const PairHistory& v) {
    return u.id_lo != v.id_lo ? u.id_lo < v.id_lo : u.id_hi < v.id_hi;
  });
  have_pending_ = true;
  pi_.clear();
  need_rebuild_ = true;
  prev_valid_ = false;  // the histories now come by id
  carried_ = false;
  extend_ok_ = false;
}

bool Simulation::prev_map_usable() const {
  return prev_valid_ && !have_pending_ && prev_index_.size() == p.size() && built_alive_.size() == build_ids_.size();
}

// Cells of twice the largest radius, ordered z-major, so contiguous blocks of particles are slabs in z.
void Simulation::spatial_sort() {
  const size_t n = p.size();
  double rmax = 0;
  for (size_t k = 0; k < n; ++k) rmax = std::max(rmax, p.r[k]);
  std::array<int, 3> nc;
  for (int a = 0; a < 3; ++a) nc[a] = std::max(1, std::min(1024, (int)std::floor(length(a) / (2 * rmax))));
  std::vector<std::pair<uint64_t, uint64_t>> key(n);  // (cell, id): ids break ties, so the order is unique
  for (size_t k = 0; k < n; ++k) {
    uint64_t c = 0;
    for (int a = 2; a >= 0; --a) {
      const int ca = std::clamp((int)std::floor((p.x[k][a] - wall_pos[2 * a]) / length(a) * nc[a]), 0, nc[a] - 1);
      c = c * (uint64_t)nc[a] + (uint64_t)ca;
    }
    key[k] = {c, p.id[k]};
  }
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return key[a] < key[b]; });
  p.permute(order);
  if (prev_valid_ && prev_index_.size() == n) {  // grain q was grain order[q]
    std::vector<uint32_t> prev(n);
    for (size_t q = 0; q < n; ++q) prev[q] = prev_index_[order[q]];
    prev_index_.swap(prev);
  } else {
    prev_valid_ = false;
  }
}

void Simulation::build_neighbours() {
  const size_t n = p.size();
  const bool sort_now = prm.sort_interval > 0 && n > 1 && (!sorted_once_ || builds_since_sort_ + 1 >= (uint64_t)prm.sort_interval);
  // By index (the grains' places at the last build known, prev_index_): histories, wall shears and the id
  // order carried over through that map. Else by id: the histories exported (or imported) and looked up.
  const size_t n_built = build_ids_.size();
  bool by_index = !transfer_by_id && prev_map_usable() && pstart_.size() + (carried_ ? carried_start_.size() : 0) == n_built + 1;
  if (by_index)  // the map must name each grain by its id at the last build
    for (size_t k = 0; k < n && by_index; ++k)
      by_index = prev_index_[k] == kNew ? true : prev_index_[k] < n_built && build_ids_[prev_index_[k]] == p.id[k];
  std::vector<PairHistory> hist;
  if (!by_index) hist = have_pending_ ? std::move(pending_) : export_pair_histories();
  have_pending_ = false;
  pending_.clear();
  // Ids in the order wall_shear is stored in: that of the last build (or, before any, of the caller).
  const std::vector<uint64_t> ws_ids = build_ids_.empty() ? p.id : build_ids_;
  if (!by_index) prev_valid_ = false;
  if (sort_now) {
    spatial_sort();  // (composes prev_index_ with its order)
    builds_since_sort_ = 0;
    sorted_once_ = true;
  } else {
    ++builds_since_sort_;
  }
  if (mass_.size() != n || topology_changed_ || sort_now) {  // grains added, removed or moved: recompute masses
    mass_.resize(n);
    inertia_.resize(n);
    ++mass_stamp_;
    for (size_t k = 0; k < n; ++k) {
      const double m = grain_mass(k);
      mass_[k] = m;
      inertia_[k] = 0.4 * m * p.r[k] * p.r[k];
    }
  }
  // While nothing but grains replaced and grains moved changed since the last build: extend its lists (the
  // pairs of the grains added or moved, found around them) instead of searching every grain again. Same
  // contacts, same bits (tests/test_crushing.cpp); the lists differ only in which non-contacts they hold.
  Extension ext;
  const bool extend = extend_lists && by_index && !sort_now && extend_ok_ && plan_extension(ext);
  // Cell list over the box spanned by the walls (grains slightly outside are clamped to edge cells).
  double rmax = 0;
  std::array<int, 3> nc{};
  std::array<double, 3> lo{}, len{};
  auto cell_of = [&](double x, int a) {  // monotone in x
    const int c = (int)std::floor((x - lo[a]) / len[a] * nc[a]);
    return std::clamp(c, 0, nc[a] - 1);
  };
  std::vector<uint32_t> cstart, cpart, pc;
  std::vector<double> cxs, cys, czs, crs;
  std::vector<uint64_t> cid;
  if (!extend) {
    for (size_t k = 0; k < n; ++k) rmax = std::max(rmax, p.r[k]);
    // Cells of half the largest cutoff: with a wide grading (fines of a quarter of rmax) a grain need only scan
    // the cells within its own reach r_i + rmax + skin, about a quarter of the 27 cells of size 2 rmax + skin.
    const double cell = 0.5 * (2 * rmax + skin_);
    for (int a = 0; a < 3; ++a) {
      lo[a] = wall_pos[2 * a];
      len[a] = length(a);
      nc[a] = std::max(1, std::min(512, (int)std::floor(len[a] / cell)));
    }
    const size_t ncell = (size_t)nc[0] * nc[1] * nc[2];
    cstart.assign(ncell + 1, 0);
    cpart.resize(n);
    pc.resize(n);
    for (size_t k = 0; k < n; ++k) {
      pc[k] = (uint32_t)((size_t)cell_of(p.x[k][0], 0) + nc[0] * ((size_t)cell_of(p.x[k][1], 1) + nc[1] * (size_t)cell_of(p.x[k][2], 2)));
      cstart[pc[k] + 1]++;
    }
    std::partial_sum(cstart.begin(), cstart.end(), cstart.begin());
    {
      std::vector<uint32_t> fill(cstart.begin(), cstart.end() - 1);
      for (size_t k = 0; k < n; ++k) cpart[fill[pc[k]]++] = (uint32_t)k;
    }
    // Cell-ordered copies of positions, radii and ids: a row of three x-cells is one contiguous range.
    cxs.resize(n);
    cys.resize(n);
    czs.resize(n);
    crs.resize(n);
    cid.resize(n);
    for (size_t e = 0; e < n; ++e) {
      const uint32_t j = cpart[e];
      cxs[e] = p.x[j][0];
      cys[e] = p.x[j][1];
      czs[e] = p.x[j][2];
      crs[e] = p.r[j];
      cid[e] = p.id[j];
    }
  }
  // Candidate search in parallel: thread t finds, for its block of grains, the partners with a higher id (its
  // own pairs, sorted by partner id); each pair is tested once, from its owner. The incoming lists (for each
  // grain, the owners of its pairs, sorted by owner id) are the transpose of the own lists, each thread filling
  // those of its block. The lists are the same for any thread count.
  std::vector<uint32_t> old_start;
  RawVector<uint32_t> old_j;
  RawVector<Vec3> old_shear;
  old_start.swap(carried_ ? carried_start_ : pstart_);
  old_j.swap(carried_ ? carried_j_ : pj_);
  old_shear.swap(carried_ ? carried_shear_ : pshear_);
  pstart_.clear();
  pj_.clear();
  pshear_.clear();
  carried_ = false;
  pstart_.assign(n + 1, 0);
  instart_.assign(n + 1, 0);
#ifdef _OPENMP
  const size_t maxt = (size_t)std::max(1, omp_get_max_threads());  // >= the region's team size
#else
  const size_t maxt = 1;
#endif
  std::vector<std::vector<uint32_t>> own(maxt);
  size_t np = 0;
#pragma omp parallel
  {
    const int t = par::thread_id(), nt = par::thread_count();
    size_t i0, i1;
    par::block_of(n, t, nt, i0, i1);
    std::vector<uint32_t>& out = own[t];
    out.clear();
    std::vector<std::pair<uint64_t, uint32_t>> hi;
    if (extend) {  // a grain not searched again: its last list less the removed grains and those searched again,
                   // merged by partner id with its new pairs; a grain searched again: its new pairs
      size_t xe = (size_t)(std::lower_bound(ext.pairs.begin(), ext.pairs.end(), std::make_pair((uint32_t)i0, 0u)) - ext.pairs.begin());
      for (size_t i = i0; i < i1; ++i) {
        const size_t c0 = out.size();
        size_t xend = xe;
        while (xend < ext.pairs.size() && ext.pairs[xend].first == i) ++xend;
        const uint32_t o = ext.again[i] ? kNew : prev_index_[i];
        uint32_t q = o != kNew ? old_start[o] : 0;
        const uint32_t qe = o != kNew ? old_start[o + 1] : 0;
        auto next_old = [&]() {
          while (q < qe)
            if (const uint32_t j = ext.now_of[old_j[q++]]; j != kNew && !ext.again[j]) return j;
          return kNew;
        };
        for (uint32_t jo = next_old(); jo != kNew || xe < xend;) {
          if (xe < xend && (jo == kNew || p.id[ext.pairs[xe].second] < p.id[jo])) {
            out.push_back(ext.pairs[xe++].second);
          } else {
            out.push_back(jo);
            jo = next_old();
          }
        }
        pstart_[i + 1] = (uint32_t)(out.size() - c0);
      }
    }
    for (size_t i = i0; i < (extend ? i0 : i1); ++i) {
      hi.clear();
      const double xi = p.x[i][0], yi = p.x[i][1], zi = p.x[i][2], ri = p.r[i], skin = skin_;
      // Reach: every partner passing the test below lies within r_i + rmax + skin on each axis (margin for
      // round-off; the test alone decides, so the margin changes no list).
      const double reach = (ri + rmax + skin) * (1 + 1e-9);
      const int x0 = cell_of(xi - reach, 0), x1 = cell_of(xi + reach, 0);
      const int y0 = cell_of(yi - reach, 1), y1 = cell_of(yi + reach, 1);
      const int z0 = cell_of(zi - reach, 2), z1 = cell_of(zi + reach, 2);
      const uint64_t idi = p.id[i];
      for (int z = z0; z <= z1; ++z) {
        for (int y = y0; y <= y1; ++y) {
          const size_t row = nc[0] * ((size_t)y + nc[1] * (size_t)z);
          const uint32_t e0 = cstart[row + x0], e1 = cstart[row + x1 + 1];
          for (uint32_t e = e0; e < e1; ++e) {
            const double rc = ri + crs[e] + skin;  // (r_i + r_j) + skin
            const double dx = xi - cxs[e], dy_ = yi - cys[e], dz_ = zi - czs[e];
            // Owner = lower id (so not i itself). One branch, mostly not taken: the id test alone would be a coin
            // toss for the branch predictor (ids are in no order within a cell).
            const bool take = (int)(cid[e] > idi) & (int)(dx * dx + dy_ * dy_ + dz_ * dz_ < rc * rc);
            if (take) hi.emplace_back(cid[e], cpart[e]);
          }
        }
      }
      std::sort(hi.begin(), hi.end());
      for (auto& c : hi) out.push_back(c.second);
      pstart_[i + 1] = (uint32_t)hi.size();
    }
#pragma omp barrier
#pragma omp single
    {
      std::partial_sum(pstart_.begin(), pstart_.end(), pstart_.begin());
      np = pstart_[n];
      for (auto* v : {&pj_, &pi_, &inpair_, &inslot_}) v->resize(np);  // (not set: each thread sets its part)
      pshear_.resize(np);
      pover_.resize(np);
      pin_.resize(np);
      pslide_.resize(np);
    }
    // (implicit barrier) copy this block's lists into place, and clear its pairs' histories, overlaps and flags
    const uint32_t q0 = pstart_[i0], q1 = pstart_[i1];
    std::copy(out.begin(), out.end(), pj_.begin() + q0);
    for (size_t i = i0; i < i1; ++i) std::fill(pi_.begin() + pstart_[i], pi_.begin() + pstart_[i + 1], (uint32_t)i);
    std::fill(pshear_.begin() + q0, pshear_.begin() + q1, Vec3::Zero());
    std::fill(pover_.begin() + q0, pover_.begin() + q1, 0.0);
    std::fill(pslide_.begin() + q0, pslide_.begin() + q1, (unsigned char)0);
#pragma omp barrier
    // The transpose: each thread counts, then fills, the incoming lists of its block's grains from all pairs.
    for (size_t q = 0; q < np; ++q) {
      const uint32_t j = pj_[q];
      if (j >= i0 && j < i1) instart_[j + 1]++;
    }
#pragma omp barrier
#pragma omp single
    std::partial_sum(instart_.begin(), instart_.end(), instart_.begin());
    // (implicit barrier)
    std::fill(pin_.begin() + instart_[i0], pin_.begin() + instart_[i1], InContrib{});  // this block's incoming slots
    {
      std::vector<uint32_t> fill(instart_.begin() + i0, instart_.begin() + i1);
      for (size_t q = 0; q < np; ++q) {
        const uint32_t j = pj_[q];
        if (j >= i0 && j < i1) inpair_[fill[j - i0]++] = (uint32_t)q;
      }
    }
    // Each grain's incoming pairs by owner id (a few per grain: insertion sort), then pair -> incoming slot.
    for (size_t i = i0; i < i1; ++i) {
      uint32_t* const b0 = inpair_.data() + instart_[i];
      const size_t m = instart_[i + 1] - instart_[i];
      for (size_t u = 1; u < m; ++u) {
        const uint32_t q = b0[u];
        const uint64_t idq = p.id[pi_[q]];
        size_t v = u;
        for (; v > 0 && p.id[pi_[b0[v - 1]]] > idq; --v) b0[v] = b0[v - 1];
        b0[v] = q;
      }
      for (size_t u = 0; u < m; ++u) inslot_[b0[u]] = instart_[i] + (uint32_t)u;
    }
  }
  if (by_index) {
    transfer_histories(old_start, old_j, old_shear, build_ids_);
    ++rebuilds_by_index_;
  } else if (!hist.empty()) {
    // Transfer by id: hist is sorted by (id_lo, id_hi); owner lists are sorted by partner id.
#pragma omp parallel for schedule(static, 256)
    for (size_t i = 0; i < n; ++i) {
      if (pstart_[i] == pstart_[i + 1]) continue;
      auto it = std::lower_bound(hist.begin(), hist.end(), p.id[i],
                                 [](const PairHistory& h, uint64_t id) { return h.id_lo < id; });
      for (uint32_t k = pstart_[i]; k < pstart_[i + 1] && it != hist.end() && it->id_lo == p.id[i]; ++k) {
        const uint64_t jid = p.id[pj_[k]];
        while (it != hist.end() && it->id_lo == p.id[i] && it->id_hi < jid) ++it;
        if (it != hist.end() && it->id_lo == p.id[i] && it->id_hi == jid) pshear_[k] = it->shear;
      }
    }
  }
  // Wall candidates: grains closer than the skin to a wall.
  std::vector<size_t> old_index;  // old position of each particle's wall shear (SIZE_MAX: new grain)
  bool identity = by_index && n == n_built;
  for (size_t k = 0; k < n && identity; ++k) identity = prev_index_[k] == k;
  if (by_index && !identity) {
    old_index.resize(n);
    for (size_t k = 0; k < n; ++k) old_index[k] = prev_index_[k] == kNew ? SIZE_MAX : prev_index_[k];
  } else if (!by_index && ws_ids != p.id) {
    std::vector<std::pair<uint64_t, size_t>> m(ws_ids.size());
    for (size_t k = 0; k < ws_ids.size(); ++k) m[k] = {ws_ids[k], k};
    std::sort(m.begin(), m.end());
    old_index.assign(n, SIZE_MAX);
    for (size_t k = 0; k < n; ++k) {
      auto it = std::lower_bound(m.begin(), m.end(), std::make_pair(p.id[k], (size_t)0));
      if (it != m.end() && it->first == p.id[k]) old_index[k] = it->second;
    }
  }
  if (by_index && !identity && id_order_.size() == n_built) {
    // The last build's id order through the map (survivors keep their ids, so their order), merged with the
    // grains added since, in id order.
    std::vector<uint32_t> now_of(n_built, kNew), kept, added;
    for (size_t k = 0; k < n; ++k)
      if (prev_index_[k] != kNew) now_of[prev_index_[k]] = (uint32_t)k;
      else added.push_back((uint32_t)k);
    kept.reserve(n);
    for (uint32_t o : id_order_)
      if (now_of[o] != kNew) kept.push_back(now_of[o]);
    std::sort(added.begin(), added.end(), [&](uint32_t a, uint32_t b) { return p.id[a] < p.id[b]; });
    id_order_.resize(n);
    std::merge(kept.begin(), kept.end(), added.begin(), added.end(), id_order_.begin(),
               [&](uint32_t a, uint32_t b) { return p.id[a] < p.id[b]; });
  } else if (id_order_.size() != n || build_ids_ != p.id) {  // memory order changed since the last build
    id_order_.resize(n);
    std::iota(id_order_.begin(), id_order_.end(), 0u);
    if (!std::is_sorted(p.id.begin(), p.id.end()))
      std::sort(id_order_.begin(), id_order_.end(), [&](uint32_t a, uint32_t b) { return p.id[a] < p.id[b]; });
  }
  // Wall shear histories follow the grain's id.
  for (int wl = 0; wl < 6; ++wl) {
    if (!old_index.empty() || wall_shear[wl].size() != n) {
      std::vector<Vec3> nw(n, Vec3::Zero());
      for (size_t k = 0; k < n; ++k) {
        const size_t o = old_index.empty() ? k : old_index[k];
        if (o != SIZE_MAX && o < wall_shear[wl].size()) nw[k] = wall_shear[wl][o];
      }
      wall_shear[wl].swap(nw);
    }
    if (!extend) wall_build_[wl] = wall_pos[wl];
  }
  // Entries stored by grain (memory order, each grain's in wall order): a thread's block of grains owns one
  // contiguous block of entries, evaluated and gathered by that thread alone (no entry crosses threads).
  // Extended: a grain not searched again keeps its entries, one searched again is tested against the walls
  // where they were at the last build (wall_build_), as the others were.
  std::vector<uint32_t> old_wgstart;
  std::vector<unsigned char> old_wwl;
  old_wwl.swap(wwl_);
  old_wgstart.swap(wgstart_);
  wk_.clear();
  wgstart_.assign(n + 1, 0);
  const std::array<double, 6>& wref = extend ? wall_build_ : wall_pos;
  for (size_t k = 0; k < n; ++k) {
    if (const uint32_t o = extend && !ext.again[k] ? prev_index_[k] : kNew; o != kNew) {
      for (uint32_t c = old_wgstart[o]; c < old_wgstart[o + 1]; ++c) {
        wk_.push_back((uint32_t)k);
        wwl_.push_back(old_wwl[c]);
      }
    } else {
      for (int wl = 0; wl < 6; ++wl) {
        const int a = wl / 2;
        const double gap = (wl % 2 == 0) ? p.x[k][a] - wref[wl] : wref[wl] - p.x[k][a];
        if (wall_set.active[wl] && gap - p.r[k] < skin_) {
          wk_.push_back((uint32_t)k);
          wwl_.push_back((unsigned char)wl);
        }
      }
    }
    wgstart_[k + 1] = (uint32_t)wk_.size();
  }
  // Each wall's entries in id order: the fixed order of the wall sums (independent of memory order).
  {
    std::array<std::vector<uint32_t>, 6> per;
    for (uint32_t k : id_order_)
      for (uint32_t c = wgstart_[k]; c < wgstart_[k + 1]; ++c) per[wwl_[c]].push_back(c);
    wsum_.clear();
    for (int wl = 0; wl < 6; ++wl) {
      wofs_[wl] = wsum_.size();
      wsum_.insert(wsum_.end(), per[wl].begin(), per[wl].end());
    }
    wofs_[6] = wsum_.size();
  }
  const size_t nw = wk_.size();
  wf_.assign(nw, Vec3::Zero());
  wt_.assign(nw, Vec3::Zero());
  wfn_.assign(nw, 0.0);
  wkn_.assign(nw, 0.0);
  wover_.assign(nw, 0.0);
  wtouch_.assign(nw, 0);
  wslide_.assign(nw, 0);
  if (extend) {  // the others keep their build positions; the grains searched again are built where they are
    std::vector<Vec3> xb(n);
#pragma omp parallel for schedule(static)
    for (size_t k = 0; k < n; ++k) xb[k] = ext.again[k] ? p.x[k] : x_build_[prev_index_[k]];
    x_build_.swap(xb);
    for (uint32_t& g : grid_.now)
      if (g != kNew) g = ext.now_of[g];
    // Off the cells from now on: the grains added or searched again since the last full search.
    std::vector<uint32_t> added;
    for (uint32_t a : added_)
      if (const uint32_t c = ext.now_of[a]; c != kNew && !ext.again[c]) added.push_back(c);
    for (size_t k = 0; k < n; ++k)
      if (ext.again[k]) {
        added.push_back((uint32_t)k);
        grid_.max_id = std::max(grid_.max_id, p.id[k]);
      }
    added_.swap(added);
    ++extended_builds_;
  } else {  // the cells of this search, kept for the extended builds until the next one
    x_build_ = p.x;
    grid_.nc = nc;
    grid_.lo = lo;
    grid_.len = len;
    grid_.rmax = rmax;
    grid_.skin = skin_;
    grid_.active = wall_set.active;
    grid_.cstart.swap(cstart);
    grid_.cpart.swap(cpart);
    grid_.x.swap(cxs);
    grid_.y.swap(cys);
    grid_.z.swap(czs);
    grid_.r.swap(crs);
    grid_.now.resize(n);
    std::iota(grid_.now.begin(), grid_.now.end(), 0u);
    grid_.max_id = 0;
    for (size_t k = 0; k < n; ++k) grid_.max_id = std::max(grid_.max_id, p.id[k]);
    grid_.valid = true;
    added_.clear();
  }
  build_ids_ = p.id;
  prev_index_.resize(n);  // from here on, each grain is where this build put it
  std::iota(prev_index_.begin(), prev_index_.end(), 0u);
  prev_valid_ = true;
  built_alive_.assign(n, 1);
  topology_changed_ = false;
  need_rebuild_ = false;
  extend_ok_ = true;
  ++rebuilds_;
}

// The extended build's plan (build_neighbours): valid only while every wall is within half the skin of its
// build position and every grain added since the last build has a larger id than any grain of that build. Searched
// again: the added grains and those more than a quarter of the skin from their build positions (so every grain
// not searched again stays within half the skin of its own for a while longer). Each pair with a grain searched
// again is tested as the full search tests it, against the last full search's cells (the positions of that
// build, less the grains added or searched again since: the `added_` list, at their build positions) and the
// other grains searched again: (owner's index, partner's index), owner the lower id, by owner and partner id.
bool Simulation::plan_extension(Extension& ext) const {
  const size_t n = p.size(), n_built = build_ids_.size();
  if (!grid_.valid || grid_.skin != skin_ || grid_.active != wall_set.active || x_build_.size() != n_built ||
      wgstart_.size() != n_built + 1 || grid_.now.size() != grid_.cpart.size() || prev_index_.size() != n)
    return false;
  for (int wl = 0; wl < 6; ++wl)
    if (std::abs(wall_pos[wl] - wall_build_[wl]) > 0.5 * skin_) return false;
  std::vector<uint32_t>& now_of = ext.now_of;
  now_of.assign(n_built, kNew);
  ext.again.assign(n, 0);
  std::vector<uint32_t> again;
  for (size_t k = 0; k < n; ++k) {
    const uint32_t o = prev_index_[k];
    if (o == kNew) {
      if (p.id[k] <= grid_.max_id) return false;
      again.push_back((uint32_t)k);
      ext.again[k] = 1;
    } else {
      now_of[o] = (uint32_t)k;
      if ((p.x[k] - x_build_[o]).squaredNorm() > 0.0625 * skin_ * skin_) {
        again.push_back((uint32_t)k);
        ext.again[k] = 1;
      }
    }
  }
  // Past a few hundred grains off the cells, the brute-force part below would cost more than a search (and the
  // sort, every sort_interval builds, comes with a full search).
  if (again.size() + added_.size() > std::max<size_t>(512, n / 32)) return false;
  std::vector<char> off(n, 0);  // not at its cell position: added or searched again since the last full search
  for (const uint32_t a : added_)
    if (now_of[a] != kNew) off[now_of[a]] = 1;
  for (const uint32_t g : again) off[g] = 1;
  const double skin = skin_;
  const std::array<int, 3>& nc = grid_.nc;
  auto cell_of = [&](double x, int a) {  // as in the full search that made the cells
    const int c = (int)std::floor((x - grid_.lo[a]) / grid_.len[a] * nc[a]);
    return std::clamp(c, 0, nc[a] - 1);
  };
  auto& pairs = ext.pairs;
  pairs.clear();
  auto near = [&](const Vec3& a, const Vec3& b, double rc) { return (a - b).squaredNorm() < rc * rc; };
  auto pair_of = [&](uint32_t a, uint32_t b) { return p.id[a] < p.id[b] ? std::make_pair(a, b) : std::make_pair(b, a); };
  for (const uint32_t f : again) {
    const Vec3& xf = p.x[f];
    const double rf = p.r[f];
    const double reach = (rf + grid_.rmax + skin) * (1 + 1e-9);
    const int x0 = cell_of(xf[0] - reach, 0), x1 = cell_of(xf[0] + reach, 0);
    const int y0 = cell_of(xf[1] - reach, 1), y1 = cell_of(xf[1] + reach, 1);
    const int z0 = cell_of(xf[2] - reach, 2), z1 = cell_of(xf[2] + reach, 2);
    for (int z = z0; z <= z1; ++z)
      for (int y = y0; y <= y1; ++y) {
        const size_t row = nc[0] * ((size_t)y + nc[1] * (size_t)z);
        for (uint32_t e = grid_.cstart[row + x0]; e < grid_.cstart[row + x1 + 1]; ++e) {
          const uint32_t b = grid_.now[grid_.cpart[e]];
          if (b == kNew) continue;  // removed
          const uint32_t c = now_of[b];
          if (c == kNew || off[c]) continue;  // removed, or tested below
          const double rc = rf + grid_.r[e] + skin, dx = xf[0] - grid_.x[e], dy = xf[1] - grid_.y[e], dz = xf[2] - grid_.z[e];
          if (dx * dx + dy * dy + dz * dz < rc * rc) pairs.push_back(pair_of(c, f));
        }
      }
    for (const uint32_t a : added_)  // off the cells, not searched again: at their build positions
      if (const uint32_t c = now_of[a]; c != kNew && !ext.again[c] && near(xf, x_build_[a], rf + p.r[c] + skin))
        pairs.push_back(pair_of(c, f));
    for (const uint32_t g : again)  // each pair of grains searched again once, from the lower id
      if (p.id[g] > p.id[f] && near(xf, p.x[g], rf + p.r[g] + skin)) pairs.emplace_back(f, g);
  }
  std::sort(pairs.begin(), pairs.end(), [&](const std::pair<uint32_t, uint32_t>& u, const std::pair<uint32_t, uint32_t>& v) {
    return u.first != v.first ? u.first < v.first : p.id[u.second] < p.id[v.second];
  });
  return true;
}

// Grain i was grain prev_index_[i] of the last build (whose ids are old_ids): merge its old list with its new
// one, both sorted by partner id, and carry each history whose partner id is in both. A removed partner's id is
// in no new list (ids are never reused); an added grain has no old list. The owner of a pair is its lower id in
// both lists, so each history reaches its pair once.
void Simulation::transfer_histories(const std::vector<uint32_t>& old_start, const RawVector<uint32_t>& old_j,
                                    const RawVector<Vec3>& old_shear, const std::vector<uint64_t>& old_ids) {
  const size_t n = p.size();
  if (old_start.size() != old_ids.size() + 1 || prev_index_.size() != n) return;
#pragma omp parallel for schedule(static, 256)
  for (size_t i = 0; i < n; ++i) {
    const uint32_t oi = prev_index_[i];
    if (oi == kNew) continue;
    uint32_t o = old_start[oi];
    const uint32_t oe = old_start[oi + 1];
    for (uint32_t k = pstart_[i]; k < pstart_[i + 1] && o < oe; ++k) {
      const uint64_t jid = p.id[pj_[k]];
      while (o < oe && old_ids[old_j[o]] < jid) ++o;
      if (o < oe && old_ids[old_j[o]] == jid) pshear_[k] = old_shear[o];
    }
  }
}

}  // namespace cp
