#include "solver/crushing/split_test.hpp"

#include <algorithm>
#include <unordered_map>
#include <unordered_set>

namespace cp {

std::vector<SplitBranching> split_branching(const Simulation& sim, const CrushModel& crush, size_t n, uint64_t steps) {
  const std::vector<CrushModel::Worst> before = crush.worst_contacts(sim, false);
  std::unordered_map<uint64_t, double> ratio0;
  for (size_t k = 0; k < sim.p.size(); ++k) ratio0[sim.p.id[k]] = before[k].ratio;
  std::vector<size_t> order(sim.p.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return before[a].ratio != before[b].ratio ? before[a].ratio > before[b].ratio : sim.p.id[a] < sim.p.id[b];
  });
  order.resize(std::min(n, order.size()));
  // An old grain at F >= F_lim now that was below it before the split (or had no record).
  auto newly_failing = [&](uint64_t id, double r) {
    const auto it = ratio0.find(id);
    return r >= 1 && (it == ratio0.end() || it->second < 1);
  };
  std::vector<SplitBranching> out;
  for (size_t k : order) {
    if (!(before[k].ratio > 0)) break;  // no loaded contact: nothing to learn
    Simulation s = sim;
    CrushModel c = crush;
    const uint64_t first_new = s.next_id;
    c.break_grains(s, {sim.p.id[k]});
    s.compute_forces();
    const std::vector<CrushModel::Worst> after = c.worst_contacts(s, false);
    SplitBranching b;
    b.id = sim.p.id[k];
    b.radius = sim.p.r[k];
    b.ratio_before = before[k].ratio;
    for (size_t q = 0; q < s.p.size(); ++q) {
      const double r = after[q].ratio;
      if (s.p.id[q] >= first_new) {
        b.fragments_failing += r >= 1;
        continue;
      }
      b.max_ratio_others = std::max(b.max_ratio_others, r);
      b.others_failing += newly_failing(s.p.id[q], r);
    }
    if (steps > 0) {  // the hold: every grain that reaches F >= F_lim at any step, once
      std::unordered_set<uint64_t> failed;
      auto scan = [&](const std::vector<CrushModel::Worst>& w) {
        for (size_t q = 0; q < s.p.size(); ++q) {
          if (w[q].ratio < 1 || !failed.insert(s.p.id[q]).second) continue;
          if (s.p.id[q] >= first_new) {
            ++b.fragments_failing_window;
          } else {
            b.others_failing_window += newly_failing(s.p.id[q], w[q].ratio);
          }
        }
      };
      scan(after);
      for (uint64_t t = 0; t < steps; ++t) {
        s.step();
        const std::vector<CrushModel::Worst> w = c.worst_contacts(s, false);
        scan(w);
        if (t + 1 < steps) continue;
        for (size_t q = 0; q < s.p.size(); ++q)
          if (s.p.id[q] < first_new) b.others_failing_end += newly_failing(s.p.id[q], w[q].ratio);
      }
    }
    out.push_back(b);
  }
  return out;
}

}  // namespace cp
