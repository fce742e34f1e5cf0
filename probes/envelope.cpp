#include "probes/envelope.hpp"
#include "probes/probe_store.hpp"

#include <fmt/core.h>

#include "probes/decomposition.hpp"

#include <exception>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_multifit_nlinear.h>

#include <algorithm>
#include <cmath>
#include <gsl/gsl_errno.h>

namespace cp {

namespace {
struct FitData {
  const std::vector<double>* a;
  const std::vector<double>* y;
};
double model(const gsl_vector* x, double a) {
  const double A = gsl_vector_get(x, 0), a0 = gsl_vector_get(x, 1), B = gsl_vector_get(x, 2);
  return std::max(0.0, A * std::cos(a - a0) + B);
}
int fit_f(const gsl_vector* x, void* p, gsl_vector* f) {
  auto* d = static_cast<FitData*>(p);
  for (size_t i = 0; i < d->a->size(); ++i) gsl_vector_set(f, i, model(x, (*d->a)[i]) - (*d->y)[i]);
  return GSL_SUCCESS;
}
int fit_df(const gsl_vector* x, void* p, gsl_matrix* J) {
  auto* d = static_cast<FitData*>(p);
  const double A = gsl_vector_get(x, 0), a0 = gsl_vector_get(x, 1), B = gsl_vector_get(x, 2);
  for (size_t i = 0; i < d->a->size(); ++i) {
    const double a = (*d->a)[i], on = (A * std::cos(a - a0) + B) > 0 ? 1.0 : 0.0;
    gsl_matrix_set(J, i, 0, on * std::cos(a - a0));
    gsl_matrix_set(J, i, 1, on * A * std::sin(a - a0));
    gsl_matrix_set(J, i, 2, on);
  }
  return GSL_SUCCESS;
}
}  // namespace

CosineFit fit_truncated_cosine(const std::vector<double>& alpha_deg, const std::vector<double>& y) {
  CosineFit out;
  const size_t n = y.size();
  if (n < 4 || *std::max_element(y.begin(), y.end()) <= 0) return out;  // nothing to fit (e.g. no crushing)
  gsl_set_error_handler_off();  // GSL reports through status codes; never abort the campaign
  std::vector<double> a(n);
  for (size_t i = 0; i < n; ++i) a[i] = alpha_deg[i] * kPi / 180.0;
  // Start: amplitude and phase of the first Fourier harmonic.
  double c = 0, s = 0, m = 0;
  for (size_t i = 0; i < n; ++i) c += y[i] * std::cos(a[i]), s += y[i] * std::sin(a[i]), m += y[i];
  double x0[3] = {2 * std::hypot(c, s) / n, std::atan2(s, c), m / n - std::hypot(c, s) / n};
  FitData d{&a, &y};
  gsl_multifit_nlinear_fdf fdf;
  fdf.f = fit_f;
  fdf.df = fit_df;
  fdf.fvv = nullptr;
  fdf.n = n;
  fdf.p = 3;
  fdf.params = &d;
  gsl_multifit_nlinear_parameters prm = gsl_multifit_nlinear_default_parameters();
  gsl_multifit_nlinear_workspace* w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &prm, n, 3);
  gsl_vector_view xv = gsl_vector_view_array(x0, 3);
  gsl_multifit_nlinear_init(&xv.vector, &fdf, w);
  int info = 0;
  const int status = gsl_multifit_nlinear_driver(200, 1e-10, 1e-10, 1e-10, nullptr, nullptr, &info, w);
  gsl_matrix* J = gsl_multifit_nlinear_jac(w);
  gsl_matrix* cov = gsl_matrix_alloc(3, 3);
  const int cstat = gsl_multifit_nlinear_covar(J, 0.0, cov);
  double chi = gsl_blas_dnrm2(gsl_multifit_nlinear_residual(w));
  const double dof = n > 3 ? double(n - 3) : 1.0, scale = chi * chi / dof;
  const gsl_vector* x = gsl_multifit_nlinear_position(w);
  out.A = gsl_vector_get(x, 0);
  out.a0_deg = std::fmod(gsl_vector_get(x, 1) * 180.0 / kPi + 720.0, 360.0);
  out.B = gsl_vector_get(x, 2);
  if (out.A < 0) {  // same curve, positive amplitude
    out.A = -out.A;
    out.a0_deg = std::fmod(out.a0_deg + 180.0, 360.0);
  }
  out.sA = std::sqrt(std::max(0.0, scale * gsl_matrix_get(cov, 0, 0)));
  out.sa0_deg = std::sqrt(std::max(0.0, scale * gsl_matrix_get(cov, 1, 1))) * 180.0 / kPi;
  out.sB = std::sqrt(std::max(0.0, scale * gsl_matrix_get(cov, 2, 2)));
  out.ok = status == GSL_SUCCESS && cstat == GSL_SUCCESS;
  if (cstat != GSL_SUCCESS) out.sA = out.sa0_deg = out.sB = std::nan("");
  gsl_matrix_free(cov);
  gsl_multifit_nlinear_free(w);
  return out;
}

FlowDirection flow_direction(const std::vector<double>& der, const std::vector<double>& dez, double threshold) {
  FlowDirection f;
  double mx = 0;
  for (size_t i = 0; i < der.size(); ++i) mx = std::max(mx, std::hypot(der[i], dez[i]));
  if (mx <= 0) return f;
  double C = 0, S = 0, W = 0;
  for (size_t i = 0; i < der.size(); ++i) {
    const double m = std::hypot(der[i], dez[i]);
    if (m < threshold * mx) continue;
    C += der[i];  // magnitude-weighted unit vectors = the vectors themselves
    S += dez[i];
    W += m;
    ++f.used;
  }
  f.mean_deg = angle_deg(S, C);
  const double R = std::min(1.0, std::hypot(C, S) / W);
  f.scatter_deg = std::sqrt(-2.0 * std::log(std::max(R, 1e-300))) * 180.0 / kPi;  // circular std
  return f;
}

std::vector<double> EnvelopeSpec::angles() const {
  std::vector<double> a;
  for (int d = 0; d < directions; ++d) a.push_back(std::fmod(first_deg + 360.0 * d / directions, 360.0));
  for (double e : extra_deg) a.push_back(std::fmod(std::fmod(e, 360.0) + 360.0, 360.0));
  std::sort(a.begin(), a.end());
  return a;
}

Envelope run_envelope(const Simulation& start, const EnvelopeSpec& spec, const CrushModel* crush, const ProbeProgress& progress) {
  if (spec.directions < 1) throw InputError("envelope.directions must be >= 1");
  if (spec.plane != "rendulic" && spec.plane != "deviatoric") throw InputError("envelope.plane must be rendulic or deviatoric");
  Envelope env;
  env.plane = spec.plane;
  const std::vector<double> angles = spec.angles();
  env.grains = start.p.size();
  env.probes.resize(angles.size());
  const ModelMode modes[3] = {ModelMode::Reference, ModelMode::NonCrushable, ModelMode::Elastic};
  const bool on[3] = {spec.run_reference, spec.run_noncrushable, spec.run_elastic};
  std::vector<std::pair<int, int>> jobs;  // (direction, model)
  for (int d = 0; d < (int)angles.size(); ++d)
    for (int m = 0; m < 3; ++m)
      if (on[m]) jobs.emplace_back(d, m);
  int done = 0;
  // An exception may not leave an OpenMP region: the first (a fault, an interrupt) is kept and rethrown; the
  // other threads stop at their next step (an interrupt) or finish their probe.
  std::exception_ptr first_error;
#pragma omp parallel for schedule(dynamic, 1) num_threads(spec.threads)
  for (size_t j = 0; j < jobs.size(); ++j) {
    const auto [d, m] = jobs[j];
    ProbeSpec ps = spec.probe;
    ps.alpha_deg = angles[d];
    if (spec.plane == "deviatoric") ps.convention = "deviatoric";  // angles are Lode angles theta
    ProbeResult r;
    bool failed = false;
#pragma omp critical(envelope_error)
    failed = first_error != nullptr;
    if (failed) continue;
    const std::string kept = spec.store.empty() ? "" : fmt::format("{}/d{:03d}_m{}.txt", spec.store, d, m);
    try {
      if (kept.empty() || !load_probe(kept, r)) {
        r = run_probe(start, ps, modes[m], crush);
        if (!kept.empty()) save_probe(kept, r);
      }
    } catch (...) {
#pragma omp critical(envelope_error)
      if (!first_error) first_error = std::current_exception();
      continue;
    }
#pragma omp critical
    {
      ParallelProbe& pp = env.probes[d];
      (m == 0 ? pp.ref : m == 1 ? pp.ep : pp.el) = std::move(r);
      ++done;
      if (progress) progress(done, (int)jobs.size());
    }
  }
  if (first_error) std::rethrow_exception(first_error);
  return env;
}

ResultsTable Envelope::table() const {
  ParallelRows d;
  d.plane = plane;
  d.convention = probes.empty() ? "" : probes[0].ref.convention;
  d.grains = grains;
  for (const ParallelProbe& p : probes) {
    d.angle_deg.push_back(p.ref.alpha_deg);
    d.dsigma.push_back(p.ref.dsigma);
    d.ref.push_back(ProbeColumns::of(p.ref)), d.ep.push_back(ProbeColumns::of(p.ep)), d.e.push_back(ProbeColumns::of(p.el));
  }
  return parallel_table(d);
}

ResultsTable summary_rows(const std::vector<double>& a, const std::vector<SummaryComponent>& comps, const std::string& plane) {
  const bool deviatoric = plane == "deviatoric";
  ResultsTable t;
  std::vector<double> A, sA, a0, sa0, B, sB, flow, sflow, used, kind, vol_ratio;
  for (const SummaryComponent& c : comps) {
    // (r, z) of the Rendulic plane, or (d1, d2) of the deviatoric plane with the volumetric parts
    std::vector<double> mag, r, z, vol, at;
    for (size_t k = 0; k < c.de.size(); ++k) {
      const auto& v = c.de[k];
      // A campaign's faulted probe has no strain (NaN): the fits and flows are those of the others.
      if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) continue;
      at.push_back(a[k]);
      if (deviatoric) {
        const Deviatoric e = Deviatoric::of(v);
        r.push_back(e.d1), z.push_back(e.d2), mag.push_back(e.norm()), vol.push_back(e.vol);
      } else {
        const Rendulic e = Rendulic::of(v);
        r.push_back(e.r), z.push_back(e.z), mag.push_back(e.norm());
      }
    }
    const CosineFit f = fit_truncated_cosine(at, mag);
    const FlowDirection fd = flow_direction(r, z);
    if (deviatoric) {  // over the probes flow_direction used (its default threshold, 10 % of the largest)
      const double mx = mag.empty() ? 0.0 : *std::max_element(mag.begin(), mag.end());
      double sv = 0, sm = 0;
      for (size_t k = 0; k < mag.size(); ++k)
        if (mx > 0 && mag[k] >= 0.1 * mx) sv += vol[k], sm += mag[k];
      vol_ratio.push_back(sm > 0 ? sv / sm : NAN);
    }
    kind.push_back(c.code);
    A.push_back(f.A), sA.push_back(f.sA), a0.push_back(f.a0_deg), sa0.push_back(f.sa0_deg), B.push_back(f.B), sB.push_back(f.sB);
    flow.push_back(fd.mean_deg), sflow.push_back(fd.scatter_deg), used.push_back(fd.used);
    t.attrs[std::string("component_") + std::to_string(c.code)] = c.name;
  }
  t.add("component", kind);
  t.add("fit_A", A), t.add("fit_A_err", sA), t.add("fit_alpha0_deg", a0), t.add("fit_alpha0_err_deg", sa0);
  t.add("fit_B", B), t.add("fit_B_err", sB);
  t.add("flow_direction_deg", flow), t.add("flow_scatter_deg", sflow), t.add("flow_probes_used", used);
  if (deviatoric) {
    t.add("flow_vol_ratio", vol_ratio);
    t.attrs["plane"] = "deviatoric";
    t.attrs["angle_convention"] = Deviatoric::kConvention;
  }
  return t;
}

ResultsTable Envelope::summary() const {
  std::vector<double> a;
  std::vector<SummaryComponent> c = {{0, "total", {}}, {1, "elastic", {}}, {2, "plastic_uncrushable", {}}, {3, "plastic_crushing", {}}};
  for (const auto& p : probes) {
    a.push_back(p.ref.alpha_deg);
    const std::array<double, 3> v[4] = {p.de(), p.de_e(), p.de_pu(), p.de_pc()};
    for (int k = 0; k < 4; ++k) c[k].de.push_back(v[k]);
  }
  return summary_rows(a, c, plane);
}

}  // namespace cp
