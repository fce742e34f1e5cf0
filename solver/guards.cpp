// Run-time guards: see guards.hpp.
#include "solver/guards.hpp"

#include <fmt/core.h>

#include <cmath>
#include <csignal>

#include "solver/simulation.hpp"

namespace cp {

namespace {
std::atomic<int> g_interrupt{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_signal(int sig) {
  g_interrupt.store(sig, std::memory_order_relaxed);
  std::signal(sig, SIG_DFL);  // a second Ctrl-C kills at once
}

bool finite3(const Vec3& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }
}  // namespace

void request_interrupt(int sig) { g_interrupt.store(sig, std::memory_order_relaxed); }
int interrupt_requested() { return g_interrupt.load(std::memory_order_relaxed); }
void clear_interrupt() { g_interrupt.store(0, std::memory_order_relaxed); }

void install_interrupt_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

void check_physical(const Simulation& sim, const State& s) {
  const GuardLimits& g = sim.guard;
  if (!g.enabled) return;
  auto fault = [&](uint64_t grain, const std::string& quantity, const std::string& what) {
    throw RunFault(fmt::format("numerical blow-up at step {} (t = {:.6e} s): {}", sim.step_count, sim.time, what), sim.step_count,
                   grain, quantity);
  };
  if (!(std::isfinite(sim.dt) && sim.dt > 0)) fault(UINT64_MAX, "dt", fmt::format("time step {} s", sim.dt));
  const bool box = sim.wall_set.is_default();
  for (size_t k = 0; k < sim.p.size(); ++k) {
    const uint64_t id = sim.p.id[k];
    const char* bad = !finite3(sim.p.x[k])   ? "position"
                      : !finite3(sim.p.v[k]) ? "velocity"
                      : !finite3(sim.p.w[k]) ? "angular velocity"
                      : !finite3(sim.p.f[k]) ? "force"
                                             : nullptr;
    if (bad) fault(id, bad, fmt::format("grain {} has a non-finite {}", id, bad));
    if (!box) continue;
    for (int a = 0; a < 3; ++a) {
      const double x = sim.p.x[k][a], r = sim.p.r[k];
      if (x < sim.wall_pos[2 * a] - r || x > sim.wall_pos[2 * a + 1] + r)
        fault(id, "escape", fmt::format("grain {} has left the box through a {} wall ({} = {:.6e} m, walls {:.6e} .. {:.6e} m)", id,
                                        "xyz"[a], "xyz"[a], x, sim.wall_pos[2 * a], sim.wall_pos[2 * a + 1]));
    }
  }
  for (int w = 0; w < 6; ++w)
    if (!std::isfinite(sim.wall_pos[w]) || !std::isfinite(sim.wall_vel[w]) || !std::isfinite(sim.wall_force[w]))
      fault(UINT64_MAX, "wall", fmt::format("wall {} position/velocity/force not finite", w));
  for (int a = 0; a < 3; ++a) {
    const bool acting = sim.wall_set.active[2 * a] && sim.wall_set.active[2 * a + 1];
    if (acting && !(sim.length(a) > 0))
      fault(UINT64_MAX, "box", fmt::format("the box has inverted along {} (length {} m)", "xyz"[a], sim.length(a)));
    if (!(s.stress[a] <= g.max_stress))
      fault(UINT64_MAX, "stress", fmt::format("wall stress s{} = {:.4g} Pa (limit {:.3g} Pa: the specimen has collapsed)", "xyz"[a],
                                              s.stress[a], g.max_stress));
  }
  if (!sim.contact_lists_valid()) {  // lists stale after a topology change (crushing): checked at the next check
    if (box && !(s.porosity > 0 && s.porosity < 1)) fault(UINT64_MAX, "porosity", fmt::format("porosity {} outside (0, 1)", s.porosity));
    return;
  }
  double worst = 0;
  size_t wi = 0, wj = 0;
  sim.for_each_contact([&](const Simulation::ContactView& c) {
    const double q = c.overlap / std::min(sim.p.r[c.i], sim.p.r[c.j]);
    if (q > worst) worst = q, wi = c.i, wj = c.j;
  });
  if (worst > g.max_overlap)
    fault(sim.p.id[wi], "overlap", fmt::format("grains {} and {} overlap by {:.3g} of the smaller radius (limit {})", sim.p.id[wi],
                                               sim.p.id[wj], worst, g.max_overlap));
  sim.for_each_wall_contact([&](const Simulation::WallContactView& c) {
    const double q = c.overlap / sim.p.r[c.i];
    if (q > g.max_overlap)
      fault(sim.p.id[c.i], "overlap", fmt::format("grain {} overlaps wall {} by {:.3g} of its radius (limit {})", sim.p.id[c.i], c.wall,
                                                  q, g.max_overlap));
  });
  if (box && !(s.porosity > 0 && s.porosity < 1))
    fault(UINT64_MAX, "porosity", fmt::format("porosity {} outside (0, 1)", s.porosity));
}

}  // namespace cp
