#include "probes/decomposition.hpp"

#include <algorithm>
#include <cmath>

namespace cp {

ProbeColumns ProbeColumns::of(const ProbeResult& r) {
  return {r.dstrain, (double)r.crush_events, r.mass_lost_fraction, (double)r.equilibrated, (double)r.overshoot, (double)r.steps,
          r.has_energy, r.energy};
}

bool has_energy_ledger(const std::vector<ProbeColumns>& rows) {
  return std::any_of(rows.begin(), rows.end(), [](const ProbeColumns& p) { return p.has_energy; }) &&
         std::all_of(rows.begin(), rows.end(), [](const ProbeColumns& p) { return p.has_energy || p.faulted; });
}

void add_model_columns(ResultsTable& t, const std::string& tag, const std::vector<ProbeColumns>& rows) {
  auto col = [&](const std::string& name, auto fn) {
    std::vector<double> v;
    for (const ProbeColumns& p : rows) v.push_back(fn(p));
    t.add(name, v);
  };
  col("de_x_" + tag, [](const ProbeColumns& p) { return p.de[0]; });
  col("de_y_" + tag, [](const ProbeColumns& p) { return p.de[1]; });
  col("de_z_" + tag, [](const ProbeColumns& p) { return p.de[2]; });
  col("de_r_" + tag, [](const ProbeColumns& p) { return Rendulic::of(p.de).r; });
  col("alpha_de_" + tag + "_deg", [](const ProbeColumns& p) { return Rendulic::of(p.de).angle_deg(); });
  col("events_" + tag, [](const ProbeColumns& p) { return p.events; });
  col("mass_lost_" + tag, [](const ProbeColumns& p) { return p.mass_lost; });
  col("equilibrated_" + tag, [](const ProbeColumns& p) { return p.equilibrated; });
  col("overshoot_" + tag, [](const ProbeColumns& p) { return p.overshoot; });
  col("steps_" + tag, [](const ProbeColumns& p) { return p.steps; });
  if (std::any_of(rows.begin(), rows.end(), [](const ProbeColumns& p) { return p.faulted; }))
    col("faulted_" + tag, [](const ProbeColumns& p) { return p.faulted ? 1.0 : 0.0; });
  if (!has_energy_ledger(rows)) return;
  col("work_" + tag, [](const ProbeColumns& p) { return p.energy.work; });
  col("d_elastic_" + tag, [](const ProbeColumns& p) { return p.energy.d_elastic; });
  col("d_kinetic_" + tag, [](const ProbeColumns& p) { return p.energy.d_kinetic; });
  col("friction_" + tag, [](const ProbeColumns& p) { return p.energy.friction; });
  col("damping_" + tag, [](const ProbeColumns& p) { return p.energy.damping; });
  col("crushing_" + tag, [](const ProbeColumns& p) { return p.energy.crushing; });
  col("tangential_history_" + tag, [](const ProbeColumns& p) { return p.energy.tangential_history; });
  col("dissipated_" + tag, [](const ProbeColumns& p) { return p.energy.dissipated(); });
  // The share of the boundary work stored as recoverable (elastic) energy.
  col("efficiency_" + tag, [](const ProbeColumns& p) { return p.energy.work != 0 ? p.energy.d_elastic / p.energy.work : NAN; });
  col("closure_" + tag, [](const ProbeColumns& p) { return p.energy.closure_relative(); });
}

void add_difference_columns(ResultsTable& t, const std::string& name, const std::vector<std::array<double, 3>>& a,
                            const std::vector<std::array<double, 3>>& b) {
  std::vector<double> r, z;
  for (size_t k = 0; k < a.size(); ++k) {
    const Rendulic d = Rendulic::of({a[k][0] - b[k][0], a[k][1] - b[k][1], a[k][2] - b[k][2]});
    r.push_back(d.r);
    z.push_back(d.z);
  }
  t.add("de_r_" + name, r);
  t.add("de_z_" + name, z);
}

void add_deviatoric_columns(ResultsTable& t, const std::string& tag, const std::vector<std::array<double, 3>>& de) {
  std::vector<double> d1, d2, mag, theta, vol;
  for (const auto& v : de) {
    const Deviatoric d = Deviatoric::of(v);
    d1.push_back(d.d1), d2.push_back(d.d2), mag.push_back(d.norm()), theta.push_back(d.angle_deg()), vol.push_back(d.vol);
  }
  t.add("de_d1_" + tag, d1);
  t.add("de_d2_" + tag, d2);
  t.add("de_dev_" + tag, mag);
  t.add("theta_de_" + tag + "_deg", theta);
  t.add("de_vol_" + tag, vol);
}

ResultsTable parallel_table(const ParallelRows& d) {
  ResultsTable t;
  const size_t n = d.angle_deg.size();
  auto col = [&](const std::string& name, auto fn) {
    std::vector<double> v;
    for (size_t k = 0; k < n; ++k) v.push_back(fn(k));
    t.add(name, v);
  };
  const bool deviatoric = d.plane == "deviatoric";
  if (deviatoric) {  // true-triaxial probes: all three increments, and their mean (zero to round-off: fixed p)
    col("theta_sigma_deg", [&](size_t k) { return d.angle_deg[k]; });
    col("dsigma_x", [&](size_t k) { return d.dsigma[k][0]; });
    col("dsigma_y", [&](size_t k) { return d.dsigma[k][1]; });
    col("dsigma_z", [&](size_t k) { return d.dsigma[k][2]; });
    col("dsigma_mean", [&](size_t k) { return (d.dsigma[k][0] + d.dsigma[k][1] + d.dsigma[k][2]) / 3; });
  } else {
    col("alpha_sigma_deg", [&](size_t k) { return d.angle_deg[k]; });
    col("dsigma_x", [&](size_t k) { return d.dsigma[k][0]; });
    col("dsigma_z", [&](size_t k) { return d.dsigma[k][2]; });
  }
  auto strains = [](const std::vector<ProbeColumns>& rows) {
    std::vector<std::array<double, 3>> v;
    for (const ProbeColumns& p : rows) v.push_back(p.de);
    return v;
  };
  auto minus = [](const std::vector<ProbeColumns>& a, const std::vector<ProbeColumns>& b) {  // eq 16
    std::vector<std::array<double, 3>> v;
    for (size_t k = 0; k < a.size(); ++k) v.push_back({a[k].de[0] - b[k].de[0], a[k].de[1] - b[k].de[1], a[k].de[2] - b[k].de[2]});
    return v;
  };
  const bool pu = d.has_ep && d.has_e, pc = d.has_ref && d.has_ep;
  if (d.has_ref) add_model_columns(t, "ref", d.ref);
  if (d.has_ep) add_model_columns(t, "ep", d.ep);
  if (d.has_e) add_model_columns(t, "e", d.e);
  if (pu) add_difference_columns(t, "pu", strains(d.ep), strains(d.e));  // eq 16: de_ep - de_e
  if (pc) add_difference_columns(t, "pc", strains(d.ref), strains(d.ep));  // eq 16: de - de_ep
  if (deviatoric) {
    if (d.has_ref) add_deviatoric_columns(t, "ref", strains(d.ref));
    if (d.has_ep) add_deviatoric_columns(t, "ep", strains(d.ep));
    if (d.has_e) add_deviatoric_columns(t, "e", strains(d.e));
    if (pu) add_deviatoric_columns(t, "pu", minus(d.ep, d.e));
    if (pc) add_deviatoric_columns(t, "pc", minus(d.ref, d.ep));
  }
  // Probe quality (paper Fig. 13, §4.5): the reference strain relative to the elastic one, and the share of the
  // grains broken (an avalanche: more than 1 %).
  auto norm = [](const std::array<double, 3>& e) { return std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]); };
  if (d.has_ref && d.has_e)
    col("de_ratio_ref_e", [&](size_t k) { return norm(d.e[k].de) > 0 ? norm(d.ref[k].de) / norm(d.e[k].de) : NAN; });
  if (d.has_ref) {
    col("events_fraction_ref", [&](size_t k) { return d.grains ? d.ref[k].events / d.grains : 0.0; });
    col("avalanche_ref", [&](size_t k) { return (double)(d.grains && d.ref[k].events > 0.01 * d.grains); });
  }
  // Energy by mechanism (issue 17; paper §5 "no attempt has been made to evaluate the energy balance"): the
  // dissipation the crushing causes, reference minus non-crushable (the decomposition of eq 16 applied to the
  // dissipated energy: it includes the extra sliding and damping that the breakages set off).
  if (pc && has_energy_ledger(d.ref) && has_energy_ledger(d.ep))
    col("dissipated_pc", [&](size_t k) { return d.ref[k].energy.dissipated() - d.ep[k].energy.dissipated(); });
  if (deviatoric) {
    t.attrs["plane"] = "deviatoric";
    t.attrs["angle_convention"] = Deviatoric::kConvention;
  } else {
    t.attrs["angle_convention"] = d.convention + " (rendulic: alpha = atan(dz/dr), dr = sqrt(2) dx, paper eqs 9-10; xz: atan(dz/dx))";
  }
  t.attrs["strain_sign"] = "compression positive";
  return t;
}

}  // namespace cp
