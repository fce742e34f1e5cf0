#include "probes/decomposition.hpp"

#include <algorithm>
#include <cmath>

namespace cp {

ProbeColumns ProbeColumns::of(const ProbeResult& r) {
  return {r.dstrain, (double)r.crush_events, r.mass_lost_fraction, (double)r.equilibrated, (double)r.overshoot, (double)r.steps,
          r.has_energy, r.energy};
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
  if (rows.empty() || !std::all_of(rows.begin(), rows.end(), [](const ProbeColumns& p) { return p.has_energy; })) return;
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

}  // namespace cp
