#include "solver/crushing/crushing.hpp"

#include <numeric>

#include <algorithm>
#include <cmath>

#include "solver/crushing/criterion.hpp"
#include "solver/parallel.hpp"

namespace cp {

void CrushParams::validate() const {
  if (!(sigma_lim0 > 0)) throw InputError("crushing.sigma_lim0 must be > 0");
  if (!(d0 > 0)) throw InputError("crushing.d0 must be > 0");
  if (!(m > 0)) throw InputError("crushing.m must be > 0");
  if (!(var >= 0)) throw InputError("crushing.var must be >= 0");
  if (!(truncation >= 0)) throw InputError("crushing.truncation must be >= 0");
  if (!(min_diameter >= 0)) throw InputError("crushing.min_diameter must be >= 0");
  if (check_interval == 0) throw InputError("crushing.check_interval must be >= 1");
  if (!(fragment_inset >= 0 && fragment_inset < 0.5)) throw InputError("crushing.fragment_inset must be in [0, 0.5)");
  if (max_breaks_per_step == 0) throw InputError("crushing.max_breaks_per_step must be >= 1");
  split_pattern(split);
}

CrushModel::CrushModel(CrushParams prm) : prm_(std::move(prm)) {
  prm_.validate();
  pattern_ = &split_pattern(prm_.split);
}

double CrushModel::draw(const Simulation& sim, uint64_t id, double radius) const {
  return draw_strength(sim.prm.seed, id, mean_strength(prm_.sigma_lim0, 2 * radius, prm_.d0, prm_.m), prm_.var,
                       prm_.truncation);
}

void CrushModel::assign_strengths(Simulation& sim) const {
  for (size_t k = 0; k < sim.p.size(); ++k)
    if (sim.p.strength[k] <= 0) sim.p.strength[k] = draw(sim, sim.p.id[k], sim.p.r[k]);
}

void CrushModel::after_step(Simulation& sim) {
  if (sim.prm.mode != ModelMode::Reference) return;
  if (!assigned_) {
    assign_strengths(sim);
    assigned_ = true;
  }
  if (sim.step_count % prm_.check_interval != 0) return;
  const Particles& p = sim.p;
  std::vector<Candidate> cand;
  for (const auto& [k, w] : failing_contacts(sim)) cand.push_back({p.id[k], k, w.force, w.limit});
  if (cand.empty()) return;
  if (cand.size() > prm_.max_breaks_per_step) {
    std::sort(cand.begin(), cand.end(), [](const Candidate& a, const Candidate& b) {
      const double ra = a.force / a.limit, rb = b.force / b.limit;
      return ra != rb ? ra > rb : a.id < b.id;
    });
    cand.resize(prm_.max_breaks_per_step);
  }
  apply(sim, std::move(cand));
}

std::vector<CrushModel::Worst> CrushModel::worst_contacts(const Simulation& sim, bool only_failing) const {
  const Particles& p = sim.p;
  const size_t n = p.size();
  std::vector<Worst> worst(n);
  // The largest (ratio, force, limit) in this total order: the same whatever the order of the contacts.
  auto consider = [&](size_t k, double F, double lim) {
    if (only_failing && !(F >= lim)) return;
    const double r = F / lim;
    const Worst& w = worst[k];
    if (r > w.ratio || (r == w.ratio && (F > w.force || (F == w.force && lim > w.limit)))) worst[k] = {r, F, lim};
  };
  auto crushable = [&](size_t k) { return 2 * p.r[k] >= prm_.min_diameter; };
  // Normal force of a pair (owner c.i): the same expression from either side, so both grains see one value.
  auto pair_test = [&](const Simulation::ContactView& c, size_t k) {
    const Vec3 nrm = (p.x[c.i] - p.x[c.j]).normalized();
    const double F = c.force.dot(nrm);
    if (!(F > 0)) return;
    const double rp = CrushCriterion::r_prime(p.r[c.i], p.r[c.j]);
    const double ep = CrushCriterion::e_prime(sim.materials[p.mat[c.i]], sim.materials[p.mat[c.j]]);
    consider(k, F, CrushCriterion::limit_force(p.strength[k], rp, ep));
  };
  auto wall_test = [&](const Simulation::WallContactView& c) {
    if (!(c.fn > 0)) return;
    const double ep = CrushCriterion::e_prime_wall(sim.materials[p.mat[c.i]], sim.wall_material);
    consider(c.i, c.fn, CrushCriterion::limit_force(p.strength[c.i], p.r[c.i], ep));
  };
  if (sim.prm.threads > 1 && sim.contact_lists_valid()) {
    // Per grain in parallel: each grain tests only its own contacts (no races; each contact is evaluated from
    // both sides, so this pays only with threads). One thread (e.g. concurrent probes): one pass over contacts.
#pragma omp parallel for schedule(static)
    for (size_t k = 0; k < n; ++k) {
      if (!crushable(k)) continue;
      sim.for_each_contact_of(k, [&](const Simulation::ContactView& c) { pair_test(c, k); });
      if (prm_.walls_crush) sim.for_each_wall_contact_of(k, wall_test);
    }
  } else {
    sim.for_each_contact([&](const Simulation::ContactView& c) {
      if (crushable(c.i)) pair_test(c, c.i);
      if (crushable(c.j)) pair_test(c, c.j);
    });
    if (prm_.walls_crush)
      sim.for_each_wall_contact([&](const Simulation::WallContactView& c) {
        if (crushable(c.i)) wall_test(c);
      });
  }
  return worst;
}

std::vector<std::pair<size_t, CrushModel::Worst>> CrushModel::failing_contacts(const Simulation& sim) const {
  // The same expressions as worst_contacts (pair_test, wall_test), evaluated in the same order: the same bits.
  const Particles& p = sim.p;
  using Entry = std::pair<size_t, Worst>;
  if (!sim.contact_lists_valid()) {  // (no incoming lists for this particle set yet): the dense test
    const std::vector<Worst> w = worst_contacts(sim, true);
    std::vector<Entry> out;
    for (size_t k = 0; k < w.size(); ++k)
      if (w[k].ratio > 0) out.push_back({k, w[k]});
    return out;
  }
  const size_t nm = sim.materials.size();
  std::vector<double> ep(nm * nm);  // E' of each pair of materials (eq 7)
  for (size_t a = 0; a < nm; ++a)
    for (size_t b = 0; b < nm; ++b) ep[a * nm + b] = CrushCriterion::e_prime(sim.materials[a], sim.materials[b]);
  const double dmin = prm_.min_diameter;
  auto test = [&](std::vector<Entry>& out, size_t k, double F, double rp, double e) {
    if (!(2 * p.r[k] >= dmin)) return;  // too fine to crush
    const double lim = CrushCriterion::limit_force(p.strength[k], rp, e);
    if (F >= lim) out.push_back({k, Worst{F / lim, F, lim}});
  };
  auto pairs = [&](std::vector<Entry>& out, size_t k0, size_t k1) {
    sim.for_each_contact_by_partner(k0, k1, [&](size_t i, size_t j, const Vec3& force) {
      const Vec3 nrm = (p.x[i] - p.x[j]).normalized();
      const double F = force.dot(nrm);
      if (!(F > 0)) return;
      const double rp = CrushCriterion::r_prime(p.r[i], p.r[j]);
      const double e = ep[(size_t)p.mat[i] * nm + (size_t)p.mat[j]];
      test(out, i, F, rp, e);
      test(out, j, F, rp, e);
    });
  };
  const size_t n = p.size();
  std::vector<Entry> found;
#ifdef _OPENMP
  const int nt = sim.prm.threads > 1 ? sim.prm.threads : 1;
#else
  const int nt = 1;
#endif
  if (nt > 1) {
    std::vector<std::vector<Entry>> part(nt);
#pragma omp parallel num_threads(nt)
    {
      const size_t t = (size_t)par::thread_id(), m = (size_t)par::thread_count();
      pairs(part[t], n * t / m, n * (t + 1) / m);
    }
    for (const std::vector<Entry>& v : part) found.insert(found.end(), v.begin(), v.end());
  } else {
    pairs(found, 0, n);
  }
  if (prm_.walls_crush)
    sim.for_each_wall_contact([&](const Simulation::WallContactView& c) {
      if (!(c.fn > 0)) return;
      const double e = CrushCriterion::e_prime_wall(sim.materials[p.mat[c.i]], sim.wall_material);
      test(found, c.i, c.fn, p.r[c.i], e);
    });
  // Per grain the largest (ratio, force, limit) in worst_contacts' total order: the same in any order found.
  auto worse = [](const Worst& a, const Worst& b) {
    return a.ratio > b.ratio || (a.ratio == b.ratio && (a.force > b.force || (a.force == b.force && a.limit > b.limit)));
  };
  std::sort(found.begin(), found.end(), [&](const Entry& a, const Entry& b) {
    return a.first != b.first ? a.first < b.first : worse(a.second, b.second);
  });
  found.erase(std::unique(found.begin(), found.end(), [](const Entry& a, const Entry& b) { return a.first == b.first; }),
              found.end());
  return found;
}

size_t CrushModel::break_grains(Simulation& sim, const std::vector<uint64_t>& ids) {
  if (!assigned_) {
    assign_strengths(sim);
    assigned_ = true;
  }
  std::vector<uint64_t> want(ids);
  std::sort(want.begin(), want.end());
  want.erase(std::unique(want.begin(), want.end()), want.end());
  std::vector<Candidate> cand;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (size_t k = 0; k < sim.p.size(); ++k)
    if (std::binary_search(want.begin(), want.end(), sim.p.id[k])) cand.push_back({sim.p.id[k], k, nan, nan});
  const size_t nb = cand.size();
  if (nb) apply(sim, std::move(cand));
  return nb;
}

void CrushModel::apply(Simulation& sim, std::vector<Candidate> cand) {
  std::sort(cand.begin(), cand.end(), [](const Candidate& a, const Candidate& b) { return a.id < b.id; });
  const Particles& p = sim.p;
  const double shrink = 1.0 - prm_.fragment_inset;  // exactly 1 by default: the same bits as without the option
  const double keep = pattern_->retained_volume() * shrink * shrink * shrink;
  Particles add;
  std::vector<uint64_t> gone;
  for (const Candidate& c : cand) {
    const size_t k = c.index;
    gone.push_back(c.id);
    CrushEvent e;
    e.step = sim.step_count;
    e.time = sim.time;
    e.id = c.id;
    e.generation = p.gen[k];
    e.x = p.x[k];
    e.radius = p.r[k];
    e.force = c.force;
    e.limit_force = c.limit;
    e.mother_mass = sim.true_mass(k);
    e.mass_lost = e.mother_mass * (1.0 - keep);
    e.rotation = split_rotation(prm_.orientation, sim.prm.seed, c.id);
    const Eigen::Matrix3d R = e.rotation.toRotationMatrix();
    for (const Fragment& f : pattern_->frags) {
      const uint64_t nid = sim.next_id++;
      const double rs = p.r[k] * shrink;
      const size_t q = add.add(nid, p.x[k] + rs * (R * f.x), rs * f.r, p.mat[k]);
      add.v[q] = p.v[k];
      add.w[q] = p.w[k];
      add.gen[q] = p.gen[k] + 1;
      add.strength[q] = draw(sim, nid, add.r[q]);
    }
    if ((size_t)e.generation >= by_gen_.size()) by_gen_.resize(e.generation + 1, 0);
    by_gen_[e.generation]++;
    ++total_events_;
    mass_lost_ += e.mass_lost;
    events_.push_back(e);
  }
  sim.replace_particles(gone, add);
}

std::vector<double> CrushModel::save() const {
  std::vector<double> s{2.0, assigned_ ? 1.0 : 0.0, double(total_events_), mass_lost_, double(by_gen_.size())};
  for (uint64_t c : by_gen_) s.push_back(double(c));
  for (double v : {prm_.sigma_lim0, prm_.d0, prm_.m, prm_.var, prm_.truncation}) s.push_back(v);
  return s;
}

namespace {
constexpr size_t kStrengthLawSize = 5;
bool well_formed(const std::vector<double>& s) {
  if (s.size() < 5 || (s[0] != 1.0 && s[0] != 2.0) || !(s[4] >= 0)) return false;
  return s.size() == 5 + (size_t)s[4] + (s[0] == 2.0 ? kStrengthLawSize : 0);
}
}  // namespace

bool CrushModel::saved_strength_law(const std::vector<double>& s, CrushParams& out) {
  if (!well_formed(s) || s[0] != 2.0) return false;
  const double* q = s.data() + 5 + (size_t)s[4];
  out.sigma_lim0 = q[0], out.d0 = q[1], out.m = q[2], out.var = q[3], out.truncation = q[4];
  return true;
}

CheckpointArray CrushModel::saved_array(const std::vector<double>& s) {
  CheckpointArray a{"crushing", s, {}, {}, "crushing counters and the strength law the grains' strengths were drawn with (CrushModel::save)"};
  if (!well_formed(s)) return a;
  auto put = [&](std::string label, const char* unit) { a.labels.push_back(std::move(label)), a.units.push_back(unit); };
  put("layout_version", "1");
  put("strengths_assigned", "1");
  put("total_events", "1");
  put("mass_lost", "kg");
  put("generations", "1");
  for (size_t g = 0; g < (size_t)s[4]; ++g) put("events_of_generation_" + std::to_string(g), "1");
  if (s[0] == 2.0) {
    put("sigma_lim0", "Pa");
    put("d0", "m");
    put("m", "-");
    put("var", "-");
    put("truncation", "-");
  }
  return a;
}

void CrushModel::restore(const std::vector<double>& s) {
  if (!well_formed(s)) throw InputError("crushing state: malformed or unknown version");
  assigned_ = s[1] != 0;
  total_events_ = (uint64_t)s[2];
  mass_lost_ = s[3];
  by_gen_.assign((size_t)s[4], 0);
  for (size_t g = 0; g < by_gen_.size(); ++g) by_gen_[g] = (uint64_t)s[5 + g];
  events_.clear();
}

std::vector<uint64_t> particles_by_generation(const Particles& p) {
  std::vector<uint64_t> c;
  for (size_t k = 0; k < p.size(); ++k) {
    if ((size_t)p.gen[k] >= c.size()) c.resize(p.gen[k] + 1, 0);
    c[p.gen[k]]++;
  }
  return c;
}

bool apply_fragment_mass_scaling(Simulation& sim, const CrushingSpec& c) {
  if (!c.enabled || !c.fragment_mass_scaling || sim.prm.mass_floor_radius > 0 || sim.p.size() == 0) return false;
  sim.prm.mass_floor_radius = *std::min_element(sim.p.r.begin(), sim.p.r.end());
  return true;
}

double solid_mass(const Simulation& sim) {
  // Summed in id order: the memory order (spatial sort) differs between a run and the same run resumed from a
  // checkpoint, and a sum in memory order differed in its last bit (tests/cli_resume.sh found it).
  std::vector<uint32_t> order(sim.p.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return sim.p.id[a] < sim.p.id[b]; });
  double m = 0;
  for (const uint32_t k : order) m += sim.true_mass(k);
  return m;
}

}  // namespace cp
