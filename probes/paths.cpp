#include "probes/paths.hpp"

#include "solver/crushing/split_test.hpp"

#include <fmt/core.h>
#include <cstdlib>
#include <fstream>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "solver/crushing/proximity.hpp"
#include "solver/io/checkpoint.hpp"
#include "solver/io/io_util.hpp"

namespace cp {

std::string Table2Row::header() {
  return "point      N0        N   1st gen   2nd gen   3rd gen  events   sz[MPa] sx[MPa] sy[MPa]  sx/sz      n   n_mc      I_G  mass lost";
}

std::string Table2Row::format() const {
  auto g = [&](size_t k) { return k < by_generation.size() ? by_generation[k] : 0; };
  return fmt::format("{:<6} {:>6} {:>8} {:>9} {:>9} {:>9} {:>7} {:>9.2f} {:>7.2f} {:>7.2f} {:>6.3f} {:>7.3f} {:>6.3f} {:>7.3f} {:>8.3f}%",
                     point, n0, n, g(0), g(1), g(2), events, sz * 1e-6, sx * 1e-6, sy * 1e-6, sz > 0 ? 0.5 * (sx + sy) / sz : 0,
                     porosity, porosity_mc, grading_index, 100 * mass_lost_fraction);
}

double porosity_mass_conserving(const Simulation& sim, double porosity, double mass_lost) {
  const double v = sim.length(0) * sim.length(1) * sim.length(2);
  return porosity - mass_lost / sim.materials[0].density / v;
}

Table2Row table2_row(const Simulation& sim, const CrushModel* crush, const std::string& point, const GradingParams& gp) {
  Table2Row r;
  r.point = point;
  r.n = sim.p.size();
  r.by_generation = particles_by_generation(sim.p);
  const double lost = crush ? crush->mass_lost() : 0.0;
  if (crush) {
    r.events_by_generation = crush->events_by_generation();
    r.events = crush->total_events();
  }
  // N0: grains never broken + the original grains that broke (1 -> 14 keeps N = N0 + 13 events for "14").
  r.n0 = (r.by_generation.empty() ? 0 : r.by_generation[0]) + (r.events_by_generation.empty() ? 0 : r.events_by_generation[0]);
  const State s = sim.measure();
  r.sx = s.stress[0], r.sy = s.stress[1], r.sz = s.stress[2], r.porosity = s.porosity;
  r.porosity_mc = porosity_mass_conserving(sim, s.porosity, lost);
  r.grading_index = grading_index(sim, lost, gp);
  const double m = solid_mass(sim);
  r.mass_lost_fraction = lost / (m + lost);
  return r;
}

std::vector<uint64_t> write_proximity(const Simulation& sim, const CrushModel& crush, const std::string& stem) {
  const std::vector<GrainProximity> g = crushing_proximity(sim, crush);
  ResultsTable t;
  std::vector<double> col[8];
  for (const GrainProximity& e : g) {
    const double v[8] = {(double)e.id, e.d, e.ratio, e.radius, (double)e.generation, e.x[0], e.x[1], e.x[2]};
    for (int k = 0; k < 8; ++k) col[k].push_back(v[k]);
  }
  const char* names[8] = {"id", "d", "ratio", "radius", "generation", "x", "y", "z"};
  for (int k = 0; k < 8; ++k) t.add(names[k], col[k]);
  t.attrs["d"] = "proportional increase of all contact forces that breaks the grain: 1/max_c(F_c/F_lim,c) - 1 [-]";
  t.attrs["ratio"] = "max_c F_c/F_lim,c (paper eqs 1, 5-7) [-]";
  t.attrs["units"] = "radius, x, y, z [m]";
  t.write(stem);
  return proximity_counts(g, kProximityLevels);
}

std::vector<BranchingMeans> write_split_branching(const Simulation& sim, const CrushParams& prm,
                                          const std::vector<SplitVariant>& patterns, size_t n, uint64_t steps,
                                          const std::string& stem) {
  ResultsTable t;
  std::vector<double> col[11];
  std::vector<BranchingMeans> means;
  for (size_t pi = 0; pi < patterns.size(); ++pi) {
    CrushParams q = prm;
    q.split = patterns[pi].split;
    q.fragment_inset = patterns[pi].inset;
    const std::vector<SplitBranching> b = split_branching(sim, CrushModel(q), n, steps);
    BranchingMeans sum;
    for (const SplitBranching& e : b) {
      const double v[10] = {(double)pi, (double)e.id, e.radius, e.ratio_before, (double)e.fragments_failing,
                            (double)e.others_failing, e.max_ratio_others, (double)split_pattern(q.split).frags.size(),
                            (double)e.fragments_failing_window, (double)e.others_failing_window};
      for (int k = 0; k < 10; ++k) col[k].push_back(v[k]);
      col[10].push_back(e.others_failing_end);
      sum.at_once += e.others_failing, sum.within_hold += e.others_failing_window, sum.at_hold_end += e.others_failing_end;
    }
    const double nb = b.empty() ? 1.0 : double(b.size());
    means.push_back({sum.at_once / nb, sum.within_hold / nb, sum.at_hold_end / nb});
  }
  const char* names[11] = {"pattern", "id", "radius", "ratio_before", "fragments_failing", "others_failing",
                           "max_ratio_others", "fragments", "fragments_failing_window", "others_failing_window",
                           "others_failing_end"};
  for (int k = 0; k < 11; ++k) t.add(names[k], col[k]);
  std::string list;
  for (size_t pi = 0; pi < patterns.size(); ++pi) list += fmt::format("{}{} = {} (fragment_inset {})", pi ? ", " : "", pi, patterns[pi].split, patterns[pi].inset);
  t.attrs["pattern"] = "index of the split pattern: " + list;
  t.attrs["others_failing"] = "grains other than the fragments at F >= F_lim right after this one split, that were below it before [-]";
  t.attrs["others_failing_window"] = fmt::format("the same, counted once over every step of a {}-step hold after the split (no crushing) [-]", steps);
  t.attrs["others_failing_end"] = "the same, at the hold's last step only [-]";
  t.attrs["method"] = "one grain broken alone, forces evaluated once with nothing moved (solver/crushing/split_test.hpp)";
  t.attrs["units"] = "radius [m]; ratios F/F_lim [-]";
  t.write(stem);
  return means;
}

void write_gsd(const Simulation& sim, double lost_mass, const GradingParams& gp, const std::string& stem) {
  const GradingCurve c = current_grading(sim, lost_mass, gp);
  const double dmax = c.d_max, beta = 3 - gp.fractal_D;
  std::vector<double> d, pass, ret, lim;
  for (int i = 0; i < 200; ++i) {
    const double di = dmax * std::pow(10.0, -3.0 + 3.0 * i / 199.0);  // 3 decades below d_max
    d.push_back(di);
    pass.push_back(passing_at(sim, lost_mass, di, gp));
    ret.push_back(lost_mass > 0 ? (pass.back() * (c.retained_mass + lost_mass) -
                                   lost_mass * (di >= c.d_split ? 1.0 : std::pow(di / c.d_split, beta))) / c.retained_mass
                                : pass.back());
    lim.push_back(std::min(1.0, std::pow(di / dmax, beta)));
  }
  ResultsTable t;
  t.add("d", d), t.add("passing", pass), t.add("passing_retained", ret), t.add("passing_limit", lim);
  t.meaning["d"] = {"m", "sieve size"};
  t.attrs["units"] = "d [m]; passing fractions by mass [-]";
  t.attrs["fractal_D"] = fmt::format("{}", gp.fractal_D);
  t.attrs["lost_mass_fraction"] = fmt::format("{}", lost_mass / (c.retained_mass + lost_mass));
  t.attrs["grading_index"] = fmt::format("{}", grading_index(sim, lost_mass, gp));
  t.write(stem);
}

std::string format_proximity(const std::vector<uint64_t>& counts, size_t grains) {
  std::string s = "grains within ";
  for (size_t k = 0; k < counts.size() && k < kProximityLevels.size(); ++k)
    s += fmt::format("{}{:g} %: {}", k ? ", " : "", 100 * kProximityLevels[k], counts[k]);
  return s + fmt::format(" (of {})", grains);
}

namespace {
// How far a stage's stress on `axis` went past `target` in the direction of travel from `from`, / target.
double past_target(const StageResult& r, int axis, double from, double target) {
  return from <= target ? (r.peak_stress[axis] - target) / target : (target - r.low_stress[axis]) / target;
}
}  // namespace

std::vector<std::string> OedometerSpec::point_names(size_t n) {
  std::vector<std::string> v;
  for (size_t k = 0; k < n; ++k) v.push_back(std::string(1, char('A' + k)));
  return v;
}

std::vector<OedometerPoint> run_oedometer(Simulation& sim, CrushModel* crush, const OedometerSpec& o, const GradingParams& gp,
                                          const std::string& out, const std::map<std::string, std::string>& provenance,
                                          ResultsTable* path, const std::function<void(const Simulation&, const State&)>& progress,
                                          OedometerResume* resume) {
  OedometerResume local;
  OedometerResume& rs = resume ? *resume : local;
  std::vector<OedometerPoint> pts = rs.done;
  auto& col = rs.cols;
  auto record = [&](const Simulation& s, const State& m) {
    if (progress) progress(s, m);
    const double lost = crush ? crush->mass_lost() : 0.0;
    col[0].push_back(m.stress[2]), col[1].push_back(m.stress[0]), col[2].push_back(m.stress[1]);
    col[3].push_back(m.porosity), col[4].push_back(crush ? (double)crush->total_events() : 0.0);
    col[5].push_back(grading_index(s, lost, gp)), col[6].push_back((double)m.particles), col[7].push_back(m.strain[2]);
    col[8].push_back(porosity_mass_conserving(s, m.porosity, lost));
  };
  if (rs.next_point == 0 && rs.in_stage == 0) {  // the path's start (a resumed path keeps its strain reference, from the checkpoint)
    sim.reset_reference_lengths();
    write_gsd(sim, crush ? crush->mass_lost() : 0.0, gp, out + "/gsd_start");
    rs.start_particles = sim.p.size();
  }
  const uint64_t max_n = (uint64_t)(o.avalanche_factor * (double)rs.start_particles);
  for (size_t k = rs.next_point; k < o.points.size(); ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const double target = o.points[k];
    // Leg: strain-controlled z at the path rate until sz reaches the target (tested every step: exact stop),
    // lateral walls fixed.
    // A point continued from a periodic checkpoint (rs.in_stage > 0) goes on in its leg or hold.
    const int continued = k == rs.next_point ? rs.in_stage : 0;
    const double from = continued ? rs.leg_from : sim.wall_stress(2);
    const bool loading = from < target;
    rs.next_point = k;
    rs.leg_from = from;
    if (!continued) rs.stage = StageProgress{};
    rs.stage.after_check = [&rs](const StageProgress&) {
      if (rs.on_check) rs.on_check(rs);
    };
    Stage leg;
    leg.name = "oedometer_to_" + o.names[k];
    leg.axis[2].mode = AxisControl::Mode::Strain;
    leg.axis[2].rate = loading ? o.rate : -o.rate;
    leg.stop_stress = target;
    leg.stop_axis = 2;
    leg.max_steps = o.max_steps;
    leg.check_interval = std::max<uint64_t>(1, o.check_interval / 4);
    leg.max_particles = max_n;
    leg.must_reach = true;
    rs.in_stage = 1;
    StageResult r1 = continued == 2 ? rs.leg : sim.run_stage(leg, record, &rs.stage);
    rs.leg = r1;
    // Hold: servo on z at the stress reached (never unloading below it on a loading leg, nor reloading above it
    // on an unloading one) until equilibrium and quiescence (no crushing event for quiet_steps steps).
    const double reached = r1.converged ? r1.stop_value : sim.wall_stress(2);
    const double hold_at = loading ? std::max(target, reached) : std::min(target, reached);
    Stage hold;
    hold.name = "hold_" + o.names[k];
    hold.axis[2].mode = AxisControl::Mode::Stress;
    hold.axis[2].target = hold.axis[2].start = hold_at;
    hold.ufr_tol = o.hold_ufr;
    hold.max_steps = o.max_steps;
    hold.check_interval = leg.check_interval;
    hold.quiet_steps = crush ? o.quiet_steps : 0;
    // The servo may move the wall at least as fast as the leg did: the stress relaxes when the wall stops, and a
    // slower servo would let it dip below the point (an unloading) before it catches up.
    hold.max_rate = std::max(sim.prm.servo_max_rate, 2 * o.rate);
    hold.stress_tol = o.hold_stress_tol;
    hold.max_particles = max_n;
    hold.must_reach = true;
    rs.in_stage = 2;
    StageResult r2 = r1.avalanche ? StageResult{} : sim.run_stage(hold, record, &rs.stage);
    rs.in_stage = 0;
    rs.stage.after_check = nullptr;
    OedometerPoint p;
    p.name = o.names[k];
    p.checkpoint = out + "/point_" + p.name + ".h5";
    std::vector<CheckpointArray> extra;
    if (crush) extra.push_back(CrushModel::saved_array(crush->save()));
    std::map<std::string, std::string> prov = provenance;
    prov["point"] = p.name;
    write_checkpoint(sim, p.checkpoint, prov, extra);
    p.row = table2_row(sim, crush, p.name, gp);
    write_gsd(sim, crush ? crush->mass_lost() : 0.0, gp, out + "/gsd_" + p.name);
    if (crush) {
      p.proximity = out + "/proximity_" + p.name;
      p.proximity_counts = write_proximity(sim, *crush, p.proximity);
    }
    p.target = target;
    p.overshoot = std::max(past_target(r1, 2, from, target), past_target(r2, 2, from, target));
    p.hold_steps = r2.steps;
    p.hold_low = r2.low_stress[2];
    p.hold_high = r2.peak_stress[2];
    p.hold_converged = r2.converged;
    p.wall_clock_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (r1.avalanche || r2.avalanche) p.failed = r1.avalanche ? r1.reason : r2.reason;
    fmt::print(stderr, "[oedometer] point {} ({:.1f} MPa): {} / {} after {} hold steps; overshoot {:.4f} %; {:.0f} s\n", p.name,
               target * 1e-6, r1.reason, r2.reason, r2.steps, 100 * p.overshoot, p.wall_clock_s);
    if (crush) fmt::print(stderr, "[oedometer] point {} proximity to crushing: {}\n", p.name, format_proximity(p.proximity_counts, sim.p.size()));
    pts.push_back(p);
    rs.next_point = k + 1;
    rs.done = pts;
    if (rs.on_point && p.failed.empty()) rs.on_point(rs);
    if (!p.failed.empty()) {
      fmt::print(stderr, "[oedometer] path stopped before point {}: {}\n", p.name, p.failed);
      break;
    }
  }
  if (path) {
    const char* names[9] = {"sz", "sx", "sy", "porosity", "events", "grading_index", "particles", "ez", "porosity_mc"};
    for (int k = 0; k < 9; ++k) path->add(names[k], col[k]);
    path->attrs["density_scale"] = fmt::format("{}", sim.prm.density_scale);
  }
  return pts;
}

void OedometerResume::save(const std::string& file) const {
  auto num = [](double v) { return fmt::format("{:.17g}", v); };
  std::string t = fmt::format("crushprobe-oedometer-resume 2\nnext_point {}\nstart_particles {}\nlast_checkpoint {}\n", next_point,
                              start_particles, last_checkpoint);
  for (const auto& c : cols) {
    t += fmt::format("col {}", c.size());
    for (double v : c) t += " " + num(v);
    t += "\n";
  }
  t += fmt::format("points {}\n", done.size());
  for (const OedometerPoint& p : done) {  // the name, the numbers printed in the path's summary, the proximity counts
    t += fmt::format("{} {} {} {} {} {} {} {} {}", p.name, num(p.target), num(p.overshoot), p.hold_steps, (int)p.hold_converged,
                     num(p.hold_low), num(p.hold_high), num(p.wall_clock_s), p.proximity_counts.size());
    for (uint64_t n : p.proximity_counts) t += fmt::format(" {}", n);
    t += "\n";
  }
  t += "end\n";
  io::write_text_atomic(file, t, "path resume record");
}

void OedometerResume::load(const std::string& file) {
  std::ifstream in(file);
  auto bad = [&](const std::string& what) { return InputError(file + ": cannot resume the path: " + what); };
  if (!in) throw bad("cannot open");
  std::string word, magic;
  int version = 0;
  if (!(in >> magic >> version) || magic != "crushprobe-oedometer-resume" || (version != 1 && version != 2))
    throw bad("not a path resume record");
  if (!(in >> word >> next_point) || word != "next_point") throw bad("next_point");
  if (!(in >> word >> start_particles) || word != "start_particles") throw bad("start_particles");
  last_checkpoint = 0;  // version 1 did not keep it: unknown
  if (version >= 2 && (!(in >> word >> last_checkpoint) || word != "last_checkpoint")) throw bad("last_checkpoint");
  in_stage = 0;
  auto real = [&](double& v) {
    std::string w;
    if (!(in >> w)) throw bad("truncated");
    char* end = nullptr;
    v = std::strtod(w.c_str(), &end);
    if (end == w.c_str() || *end) throw bad("'" + w + "' is not a number");
  };
  for (auto& c : cols) {
    size_t n = 0;
    if (!(in >> word >> n) || word != "col") throw bad("columns");
    c.resize(n);
    for (double& v : c) real(v);
  }
  size_t np = 0;
  if (!(in >> word >> np) || word != "points") throw bad("points");
  done.assign(np, OedometerPoint{});
  for (OedometerPoint& p : done) {
    int conv = 0;
    size_t nc = 0;
    if (!(in >> p.name)) throw bad("truncated");
    real(p.target), real(p.overshoot);
    if (!(in >> p.hold_steps >> conv)) throw bad("truncated");
    real(p.hold_low), real(p.hold_high), real(p.wall_clock_s);
    if (!(in >> nc)) throw bad("truncated");
    p.hold_converged = conv != 0;
    p.proximity_counts.resize(nc);
    for (uint64_t& n : p.proximity_counts)
      if (!(in >> n)) throw bad("truncated");
  }
  if (!(in >> word) || word != "end") throw bad("no end line (torn)");
}

namespace {
// "resume_path": format version 1. Each entry (label, unit) in this order; a stage result is 11 entries.
constexpr int kPathRecordVersion = 1;
void put_result(CheckpointArray& a, const std::string& pre, const StageResult& r) {
  auto add = [&](const std::string& l, const char* u, double v) {
    a.labels.push_back(pre + l), a.units.push_back(u), a.values.push_back(v);
  };
  add("converged", "1", r.converged), add("steps", "1", (double)r.steps);
  for (int q = 0; q < 3; ++q) add(std::string("peak_s") + "xyz"[q], "Pa", r.peak_stress[q]);
  for (int q = 0; q < 3; ++q) add(std::string("low_s") + "xyz"[q], "Pa", r.low_stress[q]);
  add("stop_value", "Pa", r.stop_value), add("last_event_step", "1", (double)r.last_event_step), add("avalanche", "1", r.avalanche);
}
StageResult get_result(const double*& v) {
  StageResult r;
  r.converged = *v++ != 0, r.steps = (uint64_t)*v++;
  for (int q = 0; q < 3; ++q) r.peak_stress[q] = *v++;
  for (int q = 0; q < 3; ++q) r.low_stress[q] = *v++;
  r.stop_value = *v++, r.last_event_step = (uint64_t)*v++, r.avalanche = *v++ != 0;
  // The reason is only printed; a leg that a hold follows stopped at its stress (or ran out of steps unguarded).
  r.reason = r.converged ? "stop stress reached" : "max_steps reached";
  return r;
}
}  // namespace

std::vector<CheckpointArray> OedometerResume::arrays() const {
  CheckpointArray a;
  a.name = "resume_path";
  a.description = "the oedometric path in progress at this checkpoint (crushprobe run --resume continues it): the point and "
                  "stage running, the stage's progress, the finished leg; counts stored as doubles (exact below 2^53)";
  auto add = [&](const std::string& l, const char* u, double v) {
    a.labels.push_back(l), a.units.push_back(u), a.values.push_back(v);
  };
  add("format_version", "1", kPathRecordVersion), add("next_point", "1", (double)next_point);
  add("start_particles", "1", (double)start_particles), add("last_checkpoint", "1", (double)last_checkpoint);
  add("in_stage", "1", in_stage), add("leg_from", "Pa", leg_from), add("table_rows", "1", (double)cols[0].size());
  add("stage_steps", "1", (double)stage.steps);
  for (int q = 0; q < 3; ++q) add(std::string("stage_start_s") + "xyz"[q], "Pa", stage.start[q]);
  for (int q = 0; q < 3; ++q) add(std::string("stage_length0_") + "xyz"[q], "m", stage.length0[q]);
  add("stage_events_seen", "1", (double)stage.events_seen);
  put_result(a, "stage_", stage.result);
  put_result(a, "leg_", leg);
  CheckpointArray t;
  t.name = "resume_path_table";
  t.description = "the oedometric path table so far (oedometer_path.csv's columns one after the other, table_rows each: sz, sx, "
                  "sy, porosity, events, grading_index, particles, ez, porosity_mc)";
  for (const auto& c : cols) t.values.insert(t.values.end(), c.begin(), c.end());
  return {a, t};
}

bool OedometerResume::read_arrays(const std::string& checkpoint) {
  if (!has_checkpoint_extra(checkpoint, "resume_path")) return false;
  const std::vector<double> a = read_checkpoint_extra(checkpoint, "resume_path");
  const std::vector<double> t = read_checkpoint_extra(checkpoint, "resume_path_table");
  auto bad = [&](const std::string& what) { return InputError(checkpoint + ": cannot resume the path: extra/resume_path: " + what); };
  constexpr size_t kEntries = 15 + 2 * 11;
  if (a.empty() || a[0] != kPathRecordVersion) throw bad("not format version 1");
  if (a.size() != kEntries) throw bad(fmt::format("{} entries, not {}", a.size(), kEntries));
  for (double v : a)
    if (!std::isfinite(v)) throw bad("a value is not finite");
  const double* v = a.data() + 1;
  next_point = (size_t)*v++, start_particles = (uint64_t)*v++, last_checkpoint = (uint64_t)*v++;
  in_stage = (int)*v++, leg_from = *v++;
  const size_t rows = (size_t)*v++;
  if (in_stage < 0 || in_stage > 2) throw bad("in_stage must be 0, 1 or 2");
  if (t.size() != 9 * rows) throw bad(fmt::format("resume_path_table has {} values, not 9 x {}", t.size(), rows));
  stage = StageProgress{};
  stage.steps = (uint64_t)*v++;
  for (int q = 0; q < 3; ++q) stage.start[q] = *v++;
  for (int q = 0; q < 3; ++q) stage.length0[q] = *v++;
  stage.events_seen = (uint64_t)*v++;
  stage.result = get_result(v);
  stage.result.reason.clear();
  leg = get_result(v);
  for (int k = 0; k < 9; ++k) cols[k].assign(t.begin() + k * rows, t.begin() + (k + 1) * rows);
  return true;
}

void RadialPathSpec::validate() const {
  if (!(eta >= 0 && eta < 3)) throw InputError("radial path: eta must be in [0, 3) (sigma_x = p (1 - eta/3) > 0)");
  if (!(p_stop > 0) && !(ig_stop > 0)) throw InputError("radial path: needs p_stop > 0 or ig_stop > 0");
  if (!(dp_fraction > 0 && dp_fraction <= 1)) throw InputError("radial path: dp_fraction must be in (0, 1]");
}

RadialPathResult run_radial_path(Simulation& sim, const CrushModel* crush, const RadialPathSpec& spec, const GradingParams& gp,
                                 const std::function<void(const RadialPathResult&)>& progress) {
  spec.validate();
  RadialPathResult r;
  auto ig_now = [&] { return grading_index(sim, crush ? crush->mass_lost() : 0.0, gp); };
  double p = sim.measure().mean_stress();
  std::array<double, 3> last_target{p, p, p};
  auto targets = [&](double pn) {  // sigma_x = sigma_y, sigma_z at mean stress pn
    return std::array<double, 3>{pn * (1 - spec.eta / 3), pn * (1 - spec.eta / 3), pn * (1 + 2 * spec.eta / 3)};
  };
  if (spec.resume_target_p > 0) {  // going on from an increment's end: a stop met there ends the increments
    last_target = targets(spec.resume_target_p);
    r.target_p = spec.resume_target_p;
    const State s0 = sim.measure();
    r.p = p;
    r.q = s0.stress[2] - 0.5 * (s0.stress[0] + s0.stress[1]);
    r.grading_index = ig_now();
    if (spec.ig_stop > 0 && r.grading_index >= spec.ig_stop) {
      r.reached = true;
      r.reason = "I_G reached";
    } else if (spec.p_stop > 0 && spec.resume_target_p >= spec.p_stop) {
      r.reached = true;
      r.reason = "p reached";
    }
  }
  for (r.increments = 0; !r.reached && r.increments < spec.max_increments;) {
    double pn = p * (1 + spec.dp_fraction);
    if (spec.p_stop > 0) pn = std::min(pn, spec.p_stop);
    Stage st;
    st.name = "radial";
    const std::array<double, 3> tg = targets(pn);
    for (int a = 0; a < 3; ++a) {
      st.axis[a].mode = AxisControl::Mode::Stress;
      st.axis[a].target = tg[a];
    }
    st.ramp_steps = spec.ramp_steps;
    st.max_steps = spec.ramp_steps + spec.max_hold_steps;
    st.ufr_tol = spec.ufr_tol;
    st.stress_tol = spec.stress_tol;
    std::array<double, 3> from{};
    for (int a = 0; a < 3; ++a) from[a] = sim.wall_stress(a);
    const StageResult res = sim.run_stage(st);
    for (int a = 0; a < 3; ++a) {
      last_target[a] = st.axis[a].target;
      r.overshoot = std::max(r.overshoot, past_target(res, a, from[a], st.axis[a].target));
    }
    ++r.increments;
    r.target_p = pn;
    const State s = sim.measure();
    p = s.mean_stress();
    r.p = p;
    r.q = s.stress[2] - 0.5 * (s.stress[0] + s.stress[1]);
    r.grading_index = ig_now();
    if (progress) progress(r);
    if (spec.ig_stop > 0 && r.grading_index >= spec.ig_stop) {
      r.reached = true;
      r.reason = "I_G reached";
      break;
    }
    if (spec.p_stop > 0 && pn >= spec.p_stop) {
      r.reached = true;
      r.reason = "p reached";
      break;
    }
  }
  if (!r.reached) r.reason = "max_increments reached";
  if (crush && spec.quiet_steps > 0) {  // the state handed to probes: held until no grain has broken for a while
    Stage hold;
    hold.name = "radial_hold";
    for (int a = 0; a < 3; ++a) {
      hold.axis[a].mode = AxisControl::Mode::Stress;
      hold.axis[a].target = hold.axis[a].start = last_target[a];
    }
    hold.max_steps = spec.max_hold_steps + spec.quiet_steps;
    hold.ufr_tol = spec.ufr_tol;
    hold.stress_tol = spec.stress_tol;
    hold.quiet_steps = spec.quiet_steps;
    const StageResult hr = sim.run_stage(hold);
    for (int a = 0; a < 3; ++a) r.overshoot = std::max(r.overshoot, std::abs(hr.peak_stress[a] - last_target[a]) / last_target[a]);
    const State s = sim.measure();
    r.p = s.mean_stress();
    r.q = s.stress[2] - 0.5 * (s.stress[0] + s.stress[1]);
    r.grading_index = ig_now();
    r.quiescent = hr.converged;
  }
  return r;
}

}  // namespace cp
