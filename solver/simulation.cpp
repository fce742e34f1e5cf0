#include "solver/simulation.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#ifdef _OPENMP
#include <omp.h>
#endif

namespace cp {

const char* to_string(ModelMode m) {
  switch (m) {
    case ModelMode::Reference: return "reference";
    case ModelMode::NonCrushable: return "noncrushable";
    case ModelMode::Elastic: return "elastic";
  }
  return "?";
}

ModelMode model_mode_from_string(const std::string& s) {
  if (s == "reference") return ModelMode::Reference;
  if (s == "noncrushable") return ModelMode::NonCrushable;
  if (s == "elastic") return ModelMode::Elastic;
  throw InputError("model must be one of reference, noncrushable, elastic (got '" + s + "')");
}

bool kernel_isa_supported(KernelIsa isa) {
  __builtin_cpu_init();
  switch (isa) {
    case KernelIsa::Avx512: return __builtin_cpu_supports("avx512f");
    case KernelIsa::Avx2: return __builtin_cpu_supports("avx2");
    default: return true;
  }
}

// AVX2 first: on the Xeon (Sapphire Rapids class) this was measured on, the 512-bit copy ran about 10 %
// slower than the 256-bit one (bench/lammps_compare.sh prints both); AVX-512 stays selectable.
KernelIsa best_kernel_isa() {
  if (kernel_isa_supported(KernelIsa::Avx2)) return KernelIsa::Avx2;
  if (kernel_isa_supported(KernelIsa::Avx512)) return KernelIsa::Avx512;
  return KernelIsa::Baseline;
}

const char* to_string(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::Avx512: return "avx512";
    case KernelIsa::Avx2: return "avx2";
    case KernelIsa::Baseline: return "baseline";
  }
  return "?";
}

void Simulation::set_kernel_isa(KernelIsa isa) {
  if (!kernel_isa_supported(isa)) throw InputError(std::string("pair kernel ") + to_string(isa) + " not supported by this CPU");
  kernel_isa_ = isa;
}

void Simulation::set_threads(int n) {
  prm.threads = std::max(1, n);
#ifdef _OPENMP
  omp_set_num_threads(prm.threads);
#endif
}

double Simulation::effective_mu(int mat) const {
  if (prm.mode == ModelMode::Elastic) return prm.elastic_mu;
  if (friction_override >= 0) return friction_override;
  return materials[mat].mu;
}

// Ball–wall: the same Hertz–Mindlin law with proper two-body Hertz combination of the grain's and the
// wall's moduli (rigid wall: E* = E/(1-nu^2), G* = G/(2-nu)), R* = R_ball; no mirrored ball
// (model-parameters.md §3; LAMMPS wall/gran uses the same convention).
WallConstants Simulation::wall_params(int mat) const {
  const Material& m = materials[mat];
  double inv_e = (1 - m.nu * m.nu) / m.E(), inv_g = (2 - m.nu) / m.G;
  if (!wall_material.rigid()) {
    const double Ew = 2 * wall_material.G * (1 + wall_material.nu);
    inv_e += (1 - wall_material.nu * wall_material.nu) / Ew;
    inv_g += (2 - wall_material.nu) / wall_material.G;
  }
  double mu = std::min(m.mu, wall_material.mu);
  if (prm.mode == ModelMode::Elastic && wall_material.mu > 0) mu = prm.elastic_mu;
  // Mindlin k_s = 8 G* a with G* of the pair: params stores G* so that 8 G* a is the wall's k_s.
  return {1.0 / inv_e, 1.0 / inv_g, mu};
}

double Simulation::grain_mass(size_t k) const {
  if (k < p.rho.size() && p.rho[k] > 0) return p.rho[k] * 4.0 / 3.0 * kPi * p.r[k] * p.r[k] * p.r[k];
  const double r = p.r[k], f = r < prm.mass_floor_radius ? (prm.mass_floor_radius / r) * (prm.mass_floor_radius / r) : 1.0;
  return materials[p.mat[k]].density * prm.density_scale * f * 4.0 / 3.0 * kPi * r * r * r;
}

double Simulation::rayleigh_time() const {
  // Rayleigh time dt_R = pi r sqrt(rho/G) / (0.1631 nu + 0.8766) of the smallest grain
  // (model-parameters.md §6), with the density scaling factor applied to rho.
  double best = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < p.size(); ++k) {
    const Material& m = materials[p.mat[k]];
    if (k < p.rho.size() && p.rho[k] > 0) {  // the grain's own density
      best = std::min(best, kPi * p.r[k] * std::sqrt(p.rho[k] / m.G) / (0.1631 * m.nu + 0.8766));
      continue;
    }
    // With selective mass scaling, rho r^2 of a small grain equals that of the floor radius.
    const double r = std::max(p.r[k], prm.mass_floor_radius);
    const double t = kPi * r * std::sqrt(m.density * prm.density_scale / m.G) / (0.1631 * m.nu + 0.8766);
    best = std::min(best, t);
  }
  return best;
}

void Simulation::update_time_step() { dt = prm.dt_safety * rayleigh_time(); }

void Simulation::init() {
  if (p.size() == 0) throw InputError("specimen has no particles");
  if (p.rho.size() != p.size()) p.rho.resize(p.size(), 0.0);
  law_ = &contact_law(prm.contact_law);  // InputError for an unknown key
  for (const Material& m : materials) {
    if (!(m.G > 0)) throw InputError("material " + m.name + ": G must be > 0");
    if (!(m.nu > -1 && m.nu < 0.5)) throw InputError("material " + m.name + ": nu must be in (-1, 0.5)");
    if (!(m.mu >= 0)) throw InputError("material " + m.name + ": mu must be >= 0");
    if (!(m.density > 0)) throw InputError("material " + m.name + ": density must be > 0");
  }
  for (size_t k = 0; k < p.size(); ++k) {
    if (!(p.r[k] > 0)) throw InputError("particle " + std::to_string(p.id[k]) + ": radius must be > 0");
    if (k < p.rho.size() && !(p.rho[k] >= 0)) throw InputError("particle " + std::to_string(p.id[k]) + ": density must be >= 0");
    if (p.mat[k] < 0 || p.mat[k] >= (int)materials.size()) throw InputError("particle material index out of range");
    next_id = std::max(next_id, p.id[k] + 1);
  }
  mass_.resize(p.size());
  inertia_.resize(p.size());
  double rmin = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < p.size(); ++k) {
    const double m = grain_mass(k);
    mass_[k] = m;
    inertia_[k] = 0.4 * m * p.r[k] * p.r[k];
    rmin = std::min(rmin, p.r[k]);
  }
  skin_ = prm.skin > 0 ? prm.skin : 0.2 * rmin;
  for (auto& ws : wall_shear) ws.resize(p.size(), Vec3::Zero());
  if (dt <= 0) update_time_step();
  if (ref_length[0] <= 0) reset_reference_lengths();
  set_threads(prm.threads);
  need_rebuild_ = true;
}

void Simulation::reset_reference_lengths() {
  for (int a = 0; a < 3; ++a) ref_length[a] = length(a);
}

std::vector<Simulation::PairHistory> Simulation::export_pair_histories() const {
  if (have_pending_ && pi_.empty()) return pending_;
  std::vector<PairHistory> h;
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
}

namespace {
// Contiguous block [lo, hi) of n items for thread t of nt: the same partition for any schedule.
inline void block_of(size_t n, int t, int nt, size_t& lo, size_t& hi) {
  lo = n * (size_t)t / (size_t)nt;
  hi = n * (size_t)(t + 1) / (size_t)nt;
}
inline int thread_id() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}
inline int thread_count() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}
}  // namespace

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
}

void Simulation::build_neighbours() {
  const size_t n = p.size();
  const bool sort_now = prm.sort_interval > 0 && n > 1 && (!sorted_once_ || builds_since_sort_ + 1 >= (uint64_t)prm.sort_interval);
  // Index-keyed transfer when nothing was reordered since the last build (the common case); else by ids.
  const bool same_indexing = !sort_now && !have_pending_ && !topology_changed_ && build_ids_ == p.id;
  std::vector<PairHistory> hist;
  if (!same_indexing) hist = have_pending_ ? std::move(pending_) : export_pair_histories();
  have_pending_ = false;
  pending_.clear();
  // Ids in the order wall_shear is stored in: that of the last build (or, before any, of the caller).
  const std::vector<uint64_t> ws_ids = build_ids_.empty() ? p.id : build_ids_;
  if (sort_now) {
    spatial_sort();
    builds_since_sort_ = 0;
    sorted_once_ = true;
  } else {
    ++builds_since_sort_;
  }
  if (mass_.size() != n || topology_changed_ || sort_now) {  // grains added, removed or moved: recompute masses
    mass_.resize(n);
    inertia_.resize(n);
    for (size_t k = 0; k < n; ++k) {
      const double m = grain_mass(k);
      mass_[k] = m;
      inertia_[k] = 0.4 * m * p.r[k] * p.r[k];
    }
  }
  // Cell list over the box spanned by the walls (grains slightly outside are clamped to edge cells).
  double rmax = 0;
  for (size_t k = 0; k < n; ++k) rmax = std::max(rmax, p.r[k]);
  // Cells of half the largest cutoff: with a wide grading (fines of a quarter of rmax) a grain need only scan
  // the cells within its own reach r_i + rmax + skin, about a quarter of the 27 cells of size 2 rmax + skin.
  const double cell = 0.5 * (2 * rmax + skin_);
  std::array<int, 3> nc;
  std::array<double, 3> lo;
  for (int a = 0; a < 3; ++a) {
    lo[a] = wall_pos[2 * a];
    nc[a] = std::max(1, std::min(512, (int)std::floor(length(a) / cell)));
  }
  auto cell_of = [&](double x, int a) {  // monotone in x
    const int c = (int)std::floor((x - lo[a]) / length(a) * nc[a]);
    return std::clamp(c, 0, nc[a] - 1);
  };
  auto cidx = [&](const Vec3& x, int a) { return cell_of(x[a], a); };
  const size_t ncell = (size_t)nc[0] * nc[1] * nc[2];
  std::vector<uint32_t> cstart(ncell + 1, 0), cpart(n), pc(n);
  for (size_t k = 0; k < n; ++k) {
    pc[k] = (uint32_t)((size_t)cidx(p.x[k], 0) + nc[0] * ((size_t)cidx(p.x[k], 1) + nc[1] * (size_t)cidx(p.x[k], 2)));
    cstart[pc[k] + 1]++;
  }
  std::partial_sum(cstart.begin(), cstart.end(), cstart.begin());
  {
    std::vector<uint32_t> fill(cstart.begin(), cstart.end() - 1);
    for (size_t k = 0; k < n; ++k) cpart[fill[pc[k]]++] = (uint32_t)k;
  }
  // Cell-ordered copies of positions and radii: a row of three x-cells is one contiguous range.
  std::vector<double> cxs(n), cys(n), czs(n), crs(n);
  for (size_t e = 0; e < n; ++e) {
    const uint32_t j = cpart[e];
    cxs[e] = p.x[j][0];
    cys[e] = p.x[j][1];
    czs[e] = p.x[j][2];
    crs[e] = p.r[j];
  }
  // Candidate search in parallel: thread t finds, for its block of grains, the partners with a higher id (its
  // own pairs, sorted by partner id) and those with a lower id (the owners of its incoming pairs, sorted by
  // owner id). The distance test is symmetric to the last bit, so both sides find the same pairs; the lists
  // are the same for any thread count.
  std::vector<uint32_t> old_start, old_j;
  std::vector<Vec3> old_shear;
  old_start.swap(pstart_);
  old_j.swap(pj_);
  old_shear.swap(pshear_);
  pstart_.assign(n + 1, 0);
  instart_.assign(n + 1, 0);
#ifdef _OPENMP
  const size_t maxt = (size_t)std::max(1, omp_get_max_threads());  // >= the region's team size
#else
  const size_t maxt = 1;
#endif
  std::vector<std::vector<uint32_t>> own(maxt), inc(maxt);
  size_t np = 0;
#pragma omp parallel
  {
    const int t = thread_id(), nt = thread_count();
    size_t i0, i1;
    block_of(n, t, nt, i0, i1);
    std::vector<uint32_t>& out = own[t];
    std::vector<uint32_t>& in = inc[t];
    std::vector<std::pair<uint64_t, uint32_t>> hi, lo_;
    for (size_t i = i0; i < i1; ++i) {
      hi.clear();
      lo_.clear();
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
            // Same expression as from j's side (symmetric to the last bit): both find the pair.
            const double rc = ri + crs[e] + skin;  // (r_i + r_j) + skin: commutative, so symmetric
            const double dx = xi - cxs[e], dy_ = yi - cys[e], dz_ = zi - czs[e];
            if (dx * dx + dy_ * dy_ + dz_ * dz_ < rc * rc) {
              const uint32_t j = cpart[e];
              if (j == i) continue;
              const uint64_t idj = p.id[j];
              (idj > idi ? hi : lo_).emplace_back(idj, j);
            }
          }
        }
      }
      std::sort(hi.begin(), hi.end());
      std::sort(lo_.begin(), lo_.end());
      for (auto& c : hi) out.push_back(c.second);
      for (auto& c : lo_) in.push_back(c.second);
      pstart_[i + 1] = (uint32_t)hi.size();
      instart_[i + 1] = (uint32_t)lo_.size();
    }
#pragma omp barrier
#pragma omp single
    {
      std::partial_sum(pstart_.begin(), pstart_.end(), pstart_.begin());
      std::partial_sum(instart_.begin(), instart_.end(), instart_.begin());
      np = pstart_[n];
      pj_.resize(np);
      pi_.resize(np);
      inpair_.resize(np);
      pshear_.assign(np, Vec3::Zero());
      pover_.assign(np, 0.0);
      pin_.assign(np, InContrib{});
      inslot_.assign(np, 0);
      pslide_.assign(np, 0);
    }
    // (implicit barrier) copy this block's lists into place
    std::copy(out.begin(), out.end(), pj_.begin() + pstart_[i0]);
    for (size_t i = i0; i < i1; ++i) std::fill(pi_.begin() + pstart_[i], pi_.begin() + pstart_[i + 1], (uint32_t)i);
    std::copy(in.begin(), in.end(), inpair_.begin() + instart_[i0]);  // owner indices for now
#pragma omp barrier
    // Owner index -> pair index: this grain's position in the owner's list (sorted by partner id).
    for (size_t i = i0; i < i1; ++i)
      for (uint32_t e = instart_[i]; e < instart_[i + 1]; ++e) {
        const uint32_t j = inpair_[e];
        const auto b0 = pj_.begin() + pstart_[j], b1 = pj_.begin() + pstart_[j + 1];
        const auto it = std::lower_bound(b0, b1, p.id[i], [&](uint32_t q, uint64_t id) { return p.id[q] < id; });
        inpair_[e] = (uint32_t)(it - pj_.begin());
        inslot_[inpair_[e]] = e;
      }
  }
  if (same_indexing) {
    transfer_histories(old_start, old_j, old_shear);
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
  // Wall candidates: grains closer than the skin to a wall. Wall shear histories follow the grain's id.
  std::vector<size_t> old_index;  // old position of each particle's wall shear (SIZE_MAX: new grain)
  if (ws_ids != p.id) {
    std::vector<std::pair<uint64_t, size_t>> m(ws_ids.size());
    for (size_t k = 0; k < ws_ids.size(); ++k) m[k] = {ws_ids[k], k};
    std::sort(m.begin(), m.end());
    old_index.assign(n, SIZE_MAX);
    for (size_t k = 0; k < n; ++k) {
      auto it = std::lower_bound(m.begin(), m.end(), std::make_pair(p.id[k], (size_t)0));
      if (it != m.end() && it->first == p.id[k]) old_index[k] = it->second;
    }
  }
  if (id_order_.size() != n || build_ids_ != p.id) {  // memory order changed since the last build
    id_order_.resize(n);
    std::iota(id_order_.begin(), id_order_.end(), 0u);
    if (!std::is_sorted(p.id.begin(), p.id.end()))
      std::sort(id_order_.begin(), id_order_.end(), [&](uint32_t a, uint32_t b) { return p.id[a] < p.id[b]; });
  }
  wk_.clear();
  wwl_.clear();
  for (int wl = 0; wl < 6; ++wl) {
    const int a = wl / 2;
    if (!old_index.empty() || wall_shear[wl].size() != n) {
      std::vector<Vec3> nw(n, Vec3::Zero());
      for (size_t k = 0; k < n; ++k) {
        const size_t o = old_index.empty() ? k : old_index[k];
        if (o != SIZE_MAX && o < wall_shear[wl].size()) nw[k] = wall_shear[wl][o];
      }
      wall_shear[wl].swap(nw);
    }
    wofs_[wl] = wk_.size();
    for (uint32_t k : id_order_) {  // id order: the wall force sums do not depend on memory order
      const double gap = (wl % 2 == 0) ? p.x[k][a] - wall_pos[wl] : wall_pos[wl] - p.x[k][a];
      if (wall_set.active[wl] && gap - p.r[k] < skin_) {
        wk_.push_back((uint32_t)k);
        wwl_.push_back((unsigned char)wl);
      }
    }
    wall_build_[wl] = wall_pos[wl];
  }
  wofs_[6] = wk_.size();
  const size_t nw = wk_.size();
  wf_.assign(nw, Vec3::Zero());
  wt_.assign(nw, Vec3::Zero());
  wfn_.assign(nw, 0.0);
  wkn_.assign(nw, 0.0);
  wover_.assign(nw, 0.0);
  wtouch_.assign(nw, 0);
  wslide_.assign(nw, 0);
  wgstart_.assign(n + 1, 0);
  for (size_t c = 0; c < nw; ++c) wgstart_[wk_[c] + 1]++;
  std::partial_sum(wgstart_.begin(), wgstart_.end(), wgstart_.begin());
  wgent_.assign(nw, 0);
  {
    std::vector<uint32_t> fill(wgstart_.begin(), wgstart_.end() - 1);
    for (size_t c = 0; c < nw; ++c) wgent_[fill[wk_[c]]++] = (uint32_t)c;  // wall order within a particle
  }
  x_build_ = p.x;
  build_ids_ = p.id;
  topology_changed_ = false;
  need_rebuild_ = false;
  ++rebuilds_;
}

// Same particles at the same indices: merge each owner's old and new partner lists (both sorted by partner id).
void Simulation::transfer_histories(const std::vector<uint32_t>& old_start, const std::vector<uint32_t>& old_j,
                                    const std::vector<Vec3>& old_shear) {
  const size_t n = p.size();
  if (old_start.size() != n + 1) return;
#pragma omp parallel for schedule(static, 256)
  for (size_t i = 0; i < n; ++i) {
    uint32_t o = old_start[i];
    const uint32_t oe = old_start[i + 1];
    for (uint32_t k = pstart_[i]; k < pstart_[i + 1] && o < oe; ++k) {
      const uint64_t jid = p.id[pj_[k]];
      while (o < oe && p.id[old_j[o]] < jid) ++o;
      if (o < oe && old_j[o] == pj_[k]) pshear_[k] = old_shear[o];
    }
  }
}

static inline double sgn(double v) { return (v > 0) - (v < 0); }

void Simulation::forces_and_integrate(bool integrate, bool update_history) {
  if (need_rebuild_ || pstart_.size() != p.size() + 1) build_neighbours();
  const size_t n = p.size(), nw = wk_.size();
  const double dt_ = dt;
  if (!law_ || law_->key != prm.contact_law) law_ = &contact_law(prm.contact_law);
  const ContactLawRow& law = *law_;
  // Per-material pair parameters (the law's: paper eqs 3-4 with mean G, nu by default) and wall parameters.
  const size_t nm = materials.size();
  pp_.resize(nm * nm);
  wp_.resize(nm);
  for (size_t a = 0; a < nm; ++a) {
    wp_[a] = law.wall_params(wall_params((int)a));
    for (size_t b = 0; b < nm; ++b)
      pp_[a * nm + b] = law.params(materials[a], effective_mu((int)a), materials[b], effective_mu((int)b));
  }
  std::array<Vec3, 6> wnrm, wvel;
  for (int wl = 0; wl < 6; ++wl) {
    wnrm[wl].setZero();
    wnrm[wl][wl / 2] = (wl % 2 == 0) ? 1.0 : -1.0;  // wall normal into the specimen
    wvel[wl].setZero();
    wvel[wl][wl / 2] = wall_vel[wl];
  }
  const double delta = prm.damping, h = dt, gz = prm.gravity, ds = prm.density_scale;
  double maxd2 = 0;
  constexpr size_t kOwnerChunk = 64;
  const PairKernel kernel = law.kernel[(int)kernel_isa_][nm == 1][update_history];
  const WallKernel wall_loop = law.wall_loop[update_history];
  static_assert(sizeof(InContrib) == 6 * sizeof(double));
  static_assert(sizeof(LawParams) == 3 * sizeof(double));  // read as triples
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  const PairKernelArgs ka{pi_.data(), pj_.data(), p.x.data()->data(), p.v.data()->data(), p.w.data()->data(), p.r.data(), p.mat.data(), pp_.data(), nm, dt_,
                          pshear_.data()->data()};
  const WallSet& ws = wall_set;
  Vec3* const whist[6] = {wall_shear[0].data(), wall_shear[1].data(), wall_shear[2].data(),
                          wall_shear[3].data(), wall_shear[4].data(), wall_shear[5].data()};
  const WallKernelArgs wka{wk_.data(), wwl_.data(), p.x.data(), p.v.data(), p.w.data(), p.r.data(), p.mat.data(),
                           wp_.data(), wnrm.data(), wvel.data(), wall_pos.data(), ws.nearer_only.data(),
                           ws.touch_at_zero.data(), whist, dt_, wf_.data(), wt_.data(), wfn_.data(), wkn_.data(),
                           wover_.data(), wtouch_.data(), wslide_.data()};
  const bool ext = (bool)external_force;
  const double t_now = time;
#ifdef _OPENMP
  scratch_.resize((size_t)std::max(1, omp_get_max_threads()));
#else
  scratch_.resize(1);
#endif
#pragma omp parallel
  {
    {  // this thread's pairs: those owned by its block of grains (the same partition as every other loop),
       // in chunks of owners, each summed over its own pairs while the chunk's pair outputs are in L1
      size_t g0, g1;
      block_of(n, thread_id(), thread_count(), g0, g1);
      for (size_t gb = g0; gb < g1; gb += kOwnerChunk) {
        const size_t ge = std::min(g1, gb + kOwnerChunk);
        std::vector<double>& out = scratch_[thread_id()];
        out.resize(8 * (size_t)(pstart_[ge] - pstart_[gb]));
        kernel(ka, pstart_[gb], pstart_[ge], out.data());
        for (size_t k = gb; k < ge; ++k) {
          const double rk = p.r[k];
          Vec3 Fo = Vec3::Zero(), To = Vec3::Zero();
          for (uint32_t q = pstart_[k]; q < pstart_[k + 1]; ++q) {
            const double* o = out.data() + 8 * (size_t)(q - pstart_[gb]);  // f[3], n x s[3], U, sliding
            InContrib& in = pin_[inslot_[q]];  // the partner's side, stored where its gather reads in order
            const double U = o[6];
            pover_[q] = U;
            pslide_[q] = o[7] != 0.0;
            if (U <= 0) {
              // Exact no-ops in the partner's sums F -= f, T += tj, whatever their signs: +0 and -0.
              for (int c = 0; c < 3; ++c) {
                in.f[c] = 0.0;
                in.tj[c] = -0.0;
              }
              continue;
            }
            const double li = rk - 0.5 * U;           // k is the owner
            const double lj = p.r[pj_[q]] - 0.5 * U;  // the partner's branch length
            for (int c = 0; c < 3; ++c) {
              Fo[c] += o[c];
              To[c] -= li * o[3 + c];
              in.f[c] = o[c];
              in.tj[c] = -lj * o[3 + c];
            }
          }
          p.f[k] = Fo;  // own-pair sums, completed by the gather below
          p.t[k] = To;
        }
      }
    }
    {  // this thread's block of wall entries, through the law's wall loop
      size_t c0, c1;
      block_of(nw, thread_id(), thread_count(), c0, c1);
      wall_loop(wka, c0, c1);
    }
#pragma omp barrier  // every pair and wall force is known
#pragma omp for schedule(static) reduction(max : maxd2) nowait  // the region's end is the barrier
    for (size_t k = 0; k < n; ++k) {
      // Fixed order (see the header): incoming pairs, own pairs, gravity, walls 0..5.
      Vec3 F = Vec3::Zero(), T = Vec3::Zero();
      for (uint32_t e = instart_[k]; e < instart_[k + 1]; ++e) {  // in order, written by the owners
        const InContrib& in = pin_[e];
        for (int c = 0; c < 3; ++c) {
          F[c] -= in.f[c];
          T[c] += in.tj[c];
        }
      }
      F += p.f[k];
      T += p.t[k];
      if (gz != 0) F[2] -= mass_[k] / ds * gz;
      for (uint32_t e = wgstart_[k]; e < wgstart_[k + 1]; ++e) {
        const uint32_t c = wgent_[e];
        if (wfn_[c] <= 0) continue;
        F += wf_[c];
        T += wt_[c];
      }
      if (ext) F += external_force(p.id[k], t_now);
      p.f[k] = F;
      p.t[k] = T;
      if (!integrate) continue;
      // Cundall local non-viscous damping, per degree of freedom: F_d = -delta |F| sign(v) (Cundall 1987),
      // using the half-step velocity (PFC centred-difference scheme).
      if (delta != 0)
        for (int c = 0; c < 3; ++c) {
          F[c] -= delta * std::abs(F[c]) * sgn(p.v[k][c]);
          T[c] -= delta * std::abs(T[c]) * sgn(p.w[k][c]);
        }
      p.v[k] += (h / mass_[k]) * F;
      p.w[k] += (h / inertia_[k]) * T;
      p.x[k] += h * p.v[k];
      maxd2 = std::max(maxd2, (p.x[k] - x_build_[k]).squaredNorm());
    }
  }
  // Serial, fixed-order wall sums: bit-identical for any thread count.
  for (int wl = 0; wl < 6; ++wl) {
    double fsum = 0, ksum = 0;
    for (size_t c = wofs_[wl]; c < wofs_[wl + 1]; ++c) {
      fsum += wfn_[c];
      ksum += wkn_[c];
    }
    wall_force[wl] = fsum;
    wall_stiff[wl] = ksum;
  }
  if (integrate && maxd2 > 0.25 * skin_ * skin_) need_rebuild_ = true;
  forces_current_ = !integrate;
}

void Simulation::compute_forces() { forces_and_integrate(false); }

void Simulation::setup_forces() { forces_and_integrate(false, false); }

// The integration loop of forces_and_integrate() on its own, with the forces of the last evaluation: the
// same arithmetic, so compute_forces() + advance() gives the bits of step().
void Simulation::advance() {
  const size_t n = p.size();
  const double delta = prm.damping, h = dt;
  double maxd2 = 0;
#pragma omp parallel for schedule(static) reduction(max : maxd2)
  for (size_t k = 0; k < n; ++k) {
    Vec3 F = p.f[k], T = p.t[k];
    if (delta != 0)
      for (int c = 0; c < 3; ++c) {
        F[c] -= delta * std::abs(F[c]) * sgn(p.v[k][c]);
        T[c] -= delta * std::abs(T[c]) * sgn(p.w[k][c]);
      }
    p.v[k] += (h / mass_[k]) * F;
    p.w[k] += (h / inertia_[k]) * T;
    p.x[k] += h * p.v[k];
    maxd2 = std::max(maxd2, (p.x[k] - x_build_[k]).squaredNorm());
  }
  if (maxd2 > 0.25 * skin_ * skin_) need_rebuild_ = true;
  forces_current_ = false;
  servo_and_move_walls();
  ++step_count;
  time += dt;
  if (hook) hook->after_step(*this);
  if (observer) observer(*this);
}

void Simulation::advance_prescribed() {
  if (need_rebuild_ || pstart_.size() != p.size() + 1) build_neighbours();
  const size_t n = p.size();
  const double h = dt;
  double maxd2 = 0;
#pragma omp parallel for schedule(static) reduction(max : maxd2)
  for (size_t k = 0; k < n; ++k) {
    p.x[k] += h * p.v[k];
    maxd2 = std::max(maxd2, (p.x[k] - x_build_[k]).squaredNorm());
  }
  if (maxd2 > 0.25 * skin_ * skin_) need_rebuild_ = true;
  forces_current_ = false;
  for (int wl = 0; wl < 6; ++wl) {
    wall_pos[wl] += wall_vel[wl] * dt;
    if (std::abs(wall_pos[wl] - wall_build_[wl]) > 0.5 * skin_) need_rebuild_ = true;
  }
  ++step_count;
  time += dt;
}

// LAMMPS velocity Verlet from (x0, v0): F0 at setup, v(1/2) = v0 + dt/2 F0/m, x1 = x0 + dt v(1/2); from then on
// crushprobe's leapfrog with half-step velocities is the same scheme.
void Simulation::start_from_full_step() {
  setup_forces();
  const size_t n = p.size();
  const double hh = 0.5 * dt, delta = prm.damping;
  for (size_t k = 0; k < n; ++k) {
    Vec3 F = p.f[k], T = p.t[k];
    if (delta != 0)  // Cundall damping with the signs of the full-step velocities (LAMMPS: fix external at setup)
      for (int c = 0; c < 3; ++c) {
        F[c] -= delta * std::abs(F[c]) * sgn(p.v[k][c]);
        T[c] -= delta * std::abs(T[c]) * sgn(p.w[k][c]);
      }
    p.v[k] += (hh / mass_[k]) * F;
    p.w[k] += (hh / inertia_[k]) * T;
  }
  advance_prescribed();
}

void Simulation::servo_and_move_walls() {
  for (int a = 0; a < 3; ++a) {
    const AxisControl& c = control[a];
    double vin = 0;  // inward speed of each wall of this axis
    if (c.mode == AxisControl::Mode::Strain) {
      vin = 0.5 * c.rate * length(a);
    } else if (c.mode == AxisControl::Mode::Velocity) {
      vin = c.speed;
    } else if (c.mode == AxisControl::Mode::Stress) {
      // PFC servo (model-parameters.md §6): v = g (sigma_target - sigma), g = alpha A / (k_c dt), with k_c the
      // summed contact stiffness of the axis' two walls; the speed is capped.
      const double vmax = 0.5 * (max_rate_override > 0 ? max_rate_override : prm.servo_max_rate) * length(a);
      const double err = c.target - wall_stress(a);
      const double kc = wall_stiff[2 * a] + wall_stiff[2 * a + 1];
      vin = kc > 0 ? prm.servo_alpha * 2.0 * area(a) * err / (kc * dt) : (err > 0 ? vmax : -vmax);
      vin = std::clamp(vin, -vmax, vmax);
    }
    wall_vel[2 * a] = vin;
    wall_vel[2 * a + 1] = -vin;
  }
  for (int wl = 0; wl < 6; ++wl) {
    wall_pos[wl] += wall_vel[wl] * dt;
    if (std::abs(wall_pos[wl] - wall_build_[wl]) > 0.5 * skin_) need_rebuild_ = true;
  }
}

void Simulation::step() {
  forces_and_integrate(true);
  servo_and_move_walls();
  ++step_count;
  time += dt;
  if (hook) hook->after_step(*this);
  if (observer) observer(*this);
}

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
  for (size_t c = 0; c < wk_.size(); ++c)  // wall by wall, each in id order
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

StageResult Simulation::run_stage(const Stage& st, const std::function<void(const Simulation&, const State&)>& on_check) {
  StageResult r;
  std::array<double, 3> start{};
  for (int a = 0; a < 3; ++a) start[a] = st.axis[a].start >= 0 ? st.axis[a].start : wall_stress(a);
  std::array<double, 3> L0{};
  for (int a = 0; a < 3; ++a) L0[a] = length(a);
  for (int a = 0; a < 3; ++a) r.peak_stress[a] = r.low_stress[a] = wall_stress(a);
  friction_override = st.friction_override;
  max_rate_override = st.max_rate;
  control = st.axis;
  const uint64_t check = std::max<uint64_t>(1, st.check_interval);
  uint64_t events_seen = hook ? hook->event_count() : 0;
  for (uint64_t k = 0; k < st.max_steps; ++k) {
    const double lam = st.ramp_steps > 0 ? std::min(1.0, double(k + 1) / double(st.ramp_steps)) : 1.0;
    for (int a = 0; a < 3; ++a)
      if (st.axis[a].mode == AxisControl::Mode::Stress) control[a].target = start[a] + lam * (st.axis[a].target - start[a]);
    step();
    ++r.steps;
    for (int a = 0; a < 3; ++a) {
      const double sa = wall_stress(a);
      r.peak_stress[a] = std::max(r.peak_stress[a], sa);
      r.low_stress[a] = std::min(r.low_stress[a], sa);
    }
    if (st.stop_stress > 0) {  // exact stop: tested every step (three wall forces, no measure())
      const double rate = st.axis[st.stop_axis].rate, sv = wall_stress(st.stop_axis);
      const double togo = (rate >= 0 ? st.stop_stress - sv : sv - st.stop_stress) / st.stop_stress;
      if (togo <= 0) {
        r.converged = true;
        r.reason = "stop stress reached";
        r.stop_value = sv;
        if (on_check) on_check(*this, measure());
        break;
      }
      if (st.stop_band > 0 && st.axis[st.stop_axis].mode == AxisControl::Mode::Strain)
        control[st.stop_axis].rate = rate * std::clamp(togo / st.stop_band, st.stop_min_rate, 1.0);
    }
    if ((k + 1) % check != 0) continue;
    if (st.max_particles > 0 && p.size() > st.max_particles) {
      r.reason = fmt::format("avalanche: {} particles exceed the stage's limit of {}", p.size(), st.max_particles);
      r.avalanche = true;
      break;
    }
    const State s = measure();
    if (on_check) on_check(*this, s);
    if (hook && hook->event_count() != events_seen) {
      events_seen = hook->event_count();
      r.last_event_step = k + 1;
    }
    if (st.stop_stress > 0) continue;
    if (k + 1 < st.min_steps || lam < 1.0) continue;
    if (st.quiet_steps > 0 && k + 1 - r.last_event_step < st.quiet_steps) continue;
    bool ok = s.ufr < st.ufr_tol;
    bool strain_done = st.strain_target <= 0;
    for (int a = 0; a < 3; ++a) {
      if (st.axis[a].mode == AxisControl::Mode::Stress) {
        const double t = st.axis[a].target;
        const double scale = std::max(std::abs(t), 1e-3 * std::max(1.0, std::abs(s.mean_stress())));
        ok = ok && std::abs(s.stress[a] - t) / scale < st.stress_tol;
      } else if (st.axis[a].mode == AxisControl::Mode::Strain && st.strain_target > 0) {
        if (std::abs((L0[a] - length(a)) / L0[a]) >= st.strain_target) strain_done = true;
      }
    }
    if (st.strain_target > 0 && strain_done) {
      r.converged = true;
      r.reason = "strain target reached";
      break;
    }
    if (st.strain_target <= 0 && ok) {
      r.converged = true;
      r.reason = st.quiet_steps > 0 ? "stress, unbalanced-force and quiescence criteria met" : "stress and unbalanced-force criteria met";
      break;
    }
  }
  if (!r.converged && r.reason.empty()) r.reason = "max_steps reached";
  friction_override = -1;
  max_rate_override = -1;
  for (int a = 0; a < 3; ++a) control[a] = AxisControl{};  // walls stop between stages
  wall_vel.fill(0);
  return r;
}

}  // namespace cp
