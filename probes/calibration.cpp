#include "probes/calibration.hpp"
#include "solver/io/results_table.hpp"

#include <fmt/core.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_multimin.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <thread>

#include "solver/io/io_util.hpp"
#include "solver/types.hpp"

namespace cp {

double CalibParameter::to_value(double u) const {
  return log ? std::exp(std::log(lo) + u * (std::log(hi) - std::log(lo))) : lo + u * (hi - lo);
}
double CalibParameter::to_unit(double v) const {
  return log ? (std::log(v) - std::log(lo)) / (std::log(hi) - std::log(lo)) : (v - lo) / (hi - lo);
}

namespace {
double transform(const CalibTarget& t, double y) { return t.relative ? std::log1p(std::max(y, 0.0)) : y; }
double scale(const CalibTarget& t) { return t.relative ? std::log1p(t.tol) : t.tol; }
}  // namespace

double CalibTarget::residual(double y) const {
  if (!std::isfinite(y)) return 1e3;
  return (transform(*this, y) - transform(*this, value)) / scale(*this);
}

void CalibrationSpec::validate() const {
  if (params.empty()) throw InputError("calibration: no parameters");
  if (targets.empty()) throw InputError("calibration: no targets");
  for (const auto& p : params) {
    if (!(p.hi > p.lo)) throw InputError("calibration: parameter '" + p.key + "': need lo < hi");
    if (p.log && !(p.lo > 0)) throw InputError("calibration: parameter '" + p.key + "': log scale needs lo > 0");
  }
  for (const auto& t : targets) {
    if (!(t.tol > 0)) throw InputError("calibration: target '" + t.name + "': tol must be > 0");
    if (!(t.weight >= 0)) throw InputError("calibration: target '" + t.name + "': weight must be >= 0");
  }
  if (max_trials < 1) throw InputError("calibration: max_trials must be >= 1");
  if (parallel < 1) throw InputError("calibration: parallel must be >= 1");
}

double calibration_loss(const CalibrationSpec& s, const std::map<std::string, double>& out, bool* all_met) {
  double sum = 0, wsum = 0;
  bool met = true;
  for (const auto& t : s.targets) {
    const auto it = out.find(t.name);
    const double r = t.residual(it == out.end() ? std::numeric_limits<double>::quiet_NaN() : it->second);
    sum += t.weight * r * r;
    wsum += t.weight;
    met = met && std::abs(r) <= 1.0;
  }
  if (all_met) *all_met = met;
  return wsum > 0 ? sum / wsum : 0.0;
}

// ------------------------------------------------------------------------------------------- surfaces
int ResponseSurface::terms(int order, int p) {
  if (order <= 1) return 1 + p;
  if (order == 2) return 1 + 2 * p;
  return 1 + p + p * (p + 1) / 2;
}

namespace {
std::vector<double> features(int order, const std::vector<double>& u) {
  const int p = (int)u.size();
  std::vector<double> f{1.0};
  for (double v : u) f.push_back(v - 0.5);  // centred: better conditioned
  if (order == 2)
    for (double v : u) f.push_back((v - 0.5) * (v - 0.5));
  if (order >= 3)
    for (int i = 0; i < p; ++i)
      for (int j = i; j < p; ++j) f.push_back((u[i] - 0.5) * (u[j] - 0.5));
  return f;
}
}  // namespace

double ResponseSurface::eval(const std::vector<double>& u) const {
  const std::vector<double> f = features(order, u);
  double s = 0;
  for (size_t k = 0; k < f.size() && k < coef.size(); ++k) s += coef[k] * f[k];
  return s;
}

ResponseSurface ResponseSurface::fit(const std::vector<std::vector<double>>& u, const std::vector<double>& y, int order) {
  ResponseSurface r;
  r.order = order;
  const size_t n = u.size(), m = terms(order, u.empty() ? 0 : (int)u[0].size());
  if (n < m) throw InputError(fmt::format("response surface: {} trials for {} terms", n, m));
  gsl_matrix* X = gsl_matrix_alloc(n, m);
  gsl_vector* Y = gsl_vector_alloc(n);
  gsl_vector* c = gsl_vector_alloc(m);
  gsl_matrix* cov = gsl_matrix_alloc(m, m);
  for (size_t i = 0; i < n; ++i) {
    const std::vector<double> f = features(order, u[i]);
    for (size_t k = 0; k < m; ++k) gsl_matrix_set(X, i, k, f[k]);
    gsl_vector_set(Y, i, y[i]);
  }
  gsl_multifit_linear_workspace* w = gsl_multifit_linear_alloc(n, m);
  double chisq = 0;
  size_t rank = 0;
  // SVD solution with singular values below 1e-10 of the largest dropped (a design that does not determine
  // every term still gives a usable minimum-norm surface).
  gsl_multifit_linear_tsvd(X, Y, 1e-10, c, cov, &chisq, &rank, w);
  r.coef.resize(m);
  for (size_t k = 0; k < m; ++k) r.coef[k] = gsl_vector_get(c, k);
  r.rms = std::sqrt(chisq / n);
  gsl_multifit_linear_free(w);
  gsl_matrix_free(X);
  gsl_matrix_free(cov);
  gsl_vector_free(Y);
  gsl_vector_free(c);
  return r;
}

// --------------------------------------------------------------------------------------------- driver
namespace {

struct Model {
  const CalibrationSpec* spec;
  std::vector<ResponseSurface> surf;  // one per target (transformed output)
  double loss(const std::vector<double>& u_in) const {
    std::vector<double> u(u_in);
    double pen = 0;
    for (double& v : u) {
      if (v < 0) pen += v * v, v = 0;
      if (v > 1) pen += (v - 1) * (v - 1), v = 1;
    }
    double s = 0, ws = 0;
    for (size_t t = 0; t < spec->targets.size(); ++t) {
      const CalibTarget& g = spec->targets[t];
      const double r = (surf[t].eval(u) - (g.relative ? std::log1p(g.value) : g.value)) / (g.relative ? std::log1p(g.tol) : g.tol);
      s += g.weight * r * r;
      ws += g.weight;
    }
    return (ws > 0 ? s / ws : 0) + 1e3 * pen;
  }
};

double model_f(const gsl_vector* x, void* p) {
  const Model& m = *static_cast<const Model*>(p);
  std::vector<double> u(x->size);
  for (size_t i = 0; i < x->size; ++i) u[i] = gsl_vector_get(x, i);
  return m.loss(u);
}

std::vector<double> clamp01(std::vector<double> u) {
  for (double& v : u) v = std::clamp(v, 0.0, 1.0);
  return u;
}

std::vector<double> minimise(const Model& m, const std::vector<std::vector<double>>& starts, double* best_loss) {
  const size_t p = starts.at(0).size();
  const gsl_multimin_fminimizer_type* T = gsl_multimin_fminimizer_nmsimplex2;
  gsl_multimin_fminimizer* s = gsl_multimin_fminimizer_alloc(T, p);
  gsl_vector* x = gsl_vector_alloc(p);
  gsl_vector* step = gsl_vector_alloc(p);
  gsl_multimin_function F{&model_f, p, const_cast<Model*>(&m)};
  std::vector<double> best;
  double bl = std::numeric_limits<double>::infinity();
  for (const auto& st : starts) {
    for (size_t i = 0; i < p; ++i) gsl_vector_set(x, i, st[i]), gsl_vector_set(step, i, 0.1);
    gsl_multimin_fminimizer_set(s, &F, x, step);
    for (int it = 0; it < 2000; ++it) {
      if (gsl_multimin_fminimizer_iterate(s)) break;
      if (gsl_multimin_test_size(gsl_multimin_fminimizer_size(s), 1e-5) == GSL_SUCCESS) break;
    }
    std::vector<double> u(p);
    for (size_t i = 0; i < p; ++i) u[i] = gsl_vector_get(s->x, i);
    u = clamp01(u);
    const double l = m.loss(u);
    if (l < bl) bl = l, best = u;
  }
  gsl_vector_free(x);
  gsl_vector_free(step);
  gsl_multimin_fminimizer_free(s);
  if (best_loss) *best_loss = bl;
  return best;
}

double dist(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

std::vector<std::vector<double>> initial_design(int p) {
  std::vector<std::vector<double>> d{std::vector<double>(p, 0.5)};
  const int full = p <= 3 ? p : p - 1;  // half fraction beyond three parameters: last sign = product of the others
  for (int k = 0; k < (1 << full); ++k) {
    std::vector<double> u(p);
    int prod = 1;
    for (int i = 0; i < full; ++i) {
      const int sgn = (k >> i) & 1 ? 1 : -1;
      prod *= sgn;
      u[i] = 0.5 + 0.3 * sgn;
    }
    if (full < p) u[p - 1] = 0.5 + 0.3 * prod;
    d.push_back(u);
  }
  return d;
}

}  // namespace

CalibrationResult run_calibration(const CalibrationSpec& spec, const CalibRunner& run,
                                  const std::function<void(const std::string&)>& log_fn) {
  spec.validate();
  auto say = [&](const std::string& s) { if (log_fn) log_fn(s); };
  const int P = (int)spec.params.size();
  CalibrationResult res;
  if (!spec.log_csv.empty()) res.trials = read_calibration_log(spec, spec.log_csv);
  if (!res.trials.empty()) say(fmt::format("calibration: {} trials reused from {}", res.trials.size(), spec.log_csv));
  auto unit = [&](const CalibTrial& t) {
    std::vector<double> u(P);
    for (int i = 0; i < P; ++i) u[i] = spec.params[i].to_unit(t.params[i]);
    return u;
  };
  auto score = [&](CalibTrial& t) { t.loss = calibration_loss(spec, t.outputs, &t.met); };
  for (auto& t : res.trials) score(t);
  auto best_index = [&] {
    int b = -1;
    for (int i = 0; i < (int)res.trials.size(); ++i)
      if (b < 0 || res.trials[i].loss < res.trials[b].loss) b = i;
    return b;
  };
  auto near_existing = [&](const std::vector<double>& u, const std::vector<std::vector<double>>& extra) {
    for (const auto& t : res.trials)
      if (dist(unit(t), u) < spec.min_distance) return true;
    for (const auto& e : extra)
      if (dist(e, u) < spec.min_distance) return true;
    return false;
  };
  // Runs a batch concurrently (the runner must be thread-safe), appends it, rewrites the log.
  auto run_batch = [&](const std::vector<std::vector<double>>& batch) {
    std::vector<CalibTrial> out(batch.size());
    std::vector<std::thread> th;
    std::vector<std::string> err(batch.size());
    int next = 0;
    for (const auto& t : res.trials) next = std::max(next, t.index + 1);
    for (size_t b = 0; b < batch.size(); ++b) {
      out[b].index = next + (int)b;
      for (int i = 0; i < P; ++i) out[b].params.push_back(spec.params[i].to_value(batch[b][i]));
      th.emplace_back([&, b] {
        const auto t0 = std::chrono::steady_clock::now();
        try {
          out[b].outputs = run(out[b].index, out[b].params);
        } catch (const std::exception& e) {
          err[b] = e.what();
        }
        out[b].wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      });
    }
    for (auto& t : th) t.join();
    for (size_t b = 0; b < batch.size(); ++b)
      if (!err[b].empty()) throw InputError("calibration trial " + std::to_string(out[b].index) + ": " + err[b]);
    for (auto& t : out) {
      score(t);
      std::string ps;
      for (int i = 0; i < P; ++i) ps += fmt::format("{}{} = {:.5g}", i ? ", " : "", spec.params[i].key, t.params[i]);
      say(fmt::format("calibration: trial {} ({}) -> loss {:.3f}{} ({:.0f} s)", t.index, ps, t.loss, t.met ? ", every target met" : "",
                      t.wall_s));
      res.trials.push_back(t);
    }
    if (!spec.log_csv.empty()) write_calibration_log(spec, res.trials, spec.log_csv);
  };

  // 1. Initial design, where no trial lies yet.
  {
    std::vector<std::vector<double>> todo;
    for (const auto& u : initial_design(P))
      if (!near_existing(u, todo)) todo.push_back(u);
    auto met = [&] { return !res.trials.empty() && res.trials[best_index()].met; };
    while (!todo.empty() && (int)res.trials.size() < spec.max_trials && !met()) {
      const size_t k = std::min<size_t>({(size_t)spec.parallel, todo.size(), (size_t)(spec.max_trials - (int)res.trials.size())});
      run_batch(std::vector<std::vector<double>>(todo.begin(), todo.begin() + k));
      todo.erase(todo.begin(), todo.begin() + k);
    }
  }
  // 2.-4. Fit, minimise, propose.
  double prev_best = std::numeric_limits<double>::infinity();
  int stalls = 0;
  res.stop_reason = "max_trials reached";
  while (true) {
    res.best = best_index();
    const CalibTrial& b = res.trials[res.best];
    if (b.met) {
      res.stop_reason = "every target met";
      break;
    }
    if (b.loss < prev_best * 0.99) stalls = 0; else ++stalls;
    prev_best = std::min(prev_best, b.loss);
    if (stalls >= 2) {
      res.stop_reason = "no improvement in two rounds";
      break;
    }
    std::vector<std::vector<double>> U;
    for (const auto& t : res.trials) U.push_back(unit(t));
    const int n = (int)U.size();
    std::vector<int> orders;
    for (int o : {3, 2, 1})
      if (n >= ResponseSurface::terms(o, P) + 1) orders.push_back(o);
    if (orders.empty()) orders.push_back(1);
    std::vector<std::vector<double>> starts{U[res.best], std::vector<double>(P, 0.5)};
    std::vector<std::vector<double>> props;
    for (size_t oi = 0; oi < orders.size() && (int)props.size() < spec.parallel; ++oi) {
      Model m{&spec, {}};
      for (const auto& t : spec.targets) {
        std::vector<double> y;
        for (const auto& tr : res.trials) {
          const auto it = tr.outputs.find(t.name);
          y.push_back(it == tr.outputs.end() ? 0.0 : (t.relative ? std::log1p(std::max(it->second, 0.0)) : it->second));
        }
        m.surf.push_back(ResponseSurface::fit(U, y, orders[oi]));
      }
      double pl = 0;
      std::vector<double> u = minimise(m, starts, &pl);
      if (oi == 0) {
        res.predicted_best.clear();
        for (int i = 0; i < P; ++i) res.predicted_best.push_back(spec.params[i].to_value(u[i]));
        res.predicted_loss = pl;
        std::string ps;
        for (int i = 0; i < P; ++i) ps += fmt::format("{}{} = {:.5g}", i ? ", " : "", spec.params[i].key, res.predicted_best[i]);
        say(fmt::format("calibration: surface (order {}, {} trials) predicts loss {:.3f} at {}", orders[oi], n, pl, ps));
      }
      if (near_existing(u, props)) {
        // The surface's minimum is a known point: probe the best of the 2P axis neighbours at twice min_distance.
        double bl = std::numeric_limits<double>::infinity();
        std::vector<double> bu;
        for (int i = 0; i < P; ++i)
          for (double sg : {-1.0, 1.0}) {
            std::vector<double> v(u);
            v[i] = std::clamp(v[i] + sg * 2 * spec.min_distance, 0.0, 1.0);
            if (near_existing(v, props)) continue;
            const double l = m.loss(v);
            if (l < bl) bl = l, bu = v;
          }
        if (bu.empty()) continue;
        u = bu;
      }
      props.push_back(u);
    }
    if (props.empty() || (int)res.trials.size() >= spec.max_trials) {
      if (props.empty()) res.stop_reason = "no new point to try";
      break;
    }
    props.resize(std::min<size_t>(props.size(), spec.max_trials - res.trials.size()));
    run_batch(props);
  }
  res.best = best_index();
  return res;
}

// ------------------------------------------------------------------------------------------------ log
void write_calibration_log(const CalibrationSpec& s, const std::vector<CalibTrial>& trials, const std::string& path) {
  std::set<std::string> outs;
  for (const auto& t : trials)
    for (const auto& [k, v] : t.outputs) outs.insert(k);
  ResultsTable tab;
  std::vector<double> col;
  auto column = [&](const std::string& name, auto value) {
    col.clear();
    for (const CalibTrial& t : trials) col.push_back(value(t));
    tab.add(name, col);
  };
  column("index", [](const CalibTrial& t) { return (double)t.index; });
  for (size_t i = 0; i < s.params.size(); ++i) {
    const CalibParameter& p = s.params[i];
    tab.meaning[p.key] = {p.unit.empty() ? "-" : p.unit,
                          "calibrated parameter: the trial's value of job key " + p.key + (p.description.empty() ? "" : " (" + p.description + ")")};
    column(p.key, [i](const CalibTrial& t) { return t.params[i]; });
  }
  column("loss", [](const CalibTrial& t) { return t.loss; });
  column("met", [](const CalibTrial& t) { return t.met ? 1.0 : 0.0; });
  column("wall_s", [](const CalibTrial& t) { return t.wall_s; });
  for (const std::string& k : outs)  // NaN: the trial did not reach that point
    column(k, [&k](const CalibTrial& t) {
      const auto it = t.outputs.find(k);
      return it == t.outputs.end() ? std::nan("") : it->second;
    });
  std::string keys;
  for (const auto& p : s.params) keys += (keys.empty() ? "" : " ") + p.key;
  tab.attrs["parameters"] = keys;
  tab.attrs["trials"] = std::to_string(trials.size());
  const std::string stem = path.size() > 4 && path.compare(path.size() - 4, 4, ".csv") == 0 ? path.substr(0, path.size() - 4) : path;
  tab.write(stem);
}

std::vector<CalibTrial> read_calibration_log(const CalibrationSpec& s, const std::string& path) {
  std::ifstream in(path);
  if (!in) return {};
  std::string line;
  if (!std::getline(in, line)) return {};
  auto split = [](const std::string& l) {
    std::vector<std::string> v;
    std::stringstream ss(l);
    std::string tok;
    while (std::getline(ss, tok, ',')) v.push_back(tok);
    return v;
  };
  const std::vector<std::string> head = split(line);
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < head.size(); ++i) col[head[i]] = i;
  for (const auto& p : s.params)
    if (!col.count(p.key))
      throw InputError(path + ": calibration log lacks parameter column '" + p.key + "' (another calibration? move it away)");
  std::vector<CalibTrial> out;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> v = split(line);
    if (v.size() != head.size()) throw InputError(path + ": malformed calibration log row");
    CalibTrial t;
    t.index = std::stoi(v[col.at("index")]);
    for (const auto& p : s.params) t.params.push_back(std::stod(v[col.at(p.key)]));
    t.wall_s = std::stod(v[col.at("wall_s")]);
    std::set<std::string> fixed{"index", "loss", "met", "wall_s"};
    for (const auto& p : s.params) fixed.insert(p.key);
    for (size_t i = 0; i < head.size(); ++i)
      if (!fixed.count(head[i])) t.outputs[head[i]] = std::stod(v[i]);
    out.push_back(t);
  }
  return out;
}

}  // namespace cp
