// The columns of the decomposition tables (paper eqs 12-16), written once for envelopes (probes/envelope.cpp) and
// campaigns (probes/campaign.cpp): per direction, the strain of each model, and the Rendulic components of the
// differences between models (plastic uncrushable pu = ep - e, plastic crushing pc = ref - ep, eq 16).
#pragma once
#include <array>
#include <string>
#include <vector>

#include "probes/deviatoric.hpp"
#include "probes/probe.hpp"
#include "solver/io/results_table.hpp"

namespace cp {

// What the tables show of one probe.
struct ProbeColumns {
  std::array<double, 3> de{};
  double events = 0, mass_lost = 0, equilibrated = 0, overshoot = 0, steps = 0;
  bool has_energy = false;  // the probe's energy ledger (ProbeSpec::energy_ledger)
  EnergyBalance energy{};
  bool faulted = false;     // a campaign task that stopped with a RunFault: NaN where it measured nothing
  static ProbeColumns of(const ProbeResult& r);
};

// de_x_<tag>, de_y_<tag>, de_z_<tag>, de_r_<tag>, alpha_de_<tag>_deg, events_<tag>, mass_lost_<tag>,
// equilibrated_<tag>, overshoot_<tag>, steps_<tag>, and faulted_<tag> when a row faulted: one row per direction;
// when every row that did not fault has its energy ledger
// also work_<tag>, d_elastic_<tag>, d_kinetic_<tag>, friction_<tag>, damping_<tag>, crushing_<tag>,
// tangential_history_<tag>, dissipated_<tag>, efficiency_<tag>, closure_<tag> (solver/energy.hpp).
void add_model_columns(ResultsTable& t, const std::string& tag, const std::vector<ProbeColumns>& rows);
// Every row that did not fault has its energy ledger (and there is one).
bool has_energy_ledger(const std::vector<ProbeColumns>& rows);
// de_r_<name>, de_z_<name>: the Rendulic components of a - b, one row per direction.
void add_difference_columns(ResultsTable& t, const std::string& name, const std::vector<std::array<double, 3>>& a,
                            const std::vector<std::array<double, 3>>& b);
// de_d1_<tag>, de_d2_<tag>, de_dev_<tag>, theta_de_<tag>_deg, de_vol_<tag>: the deviatoric-plane coordinates of
// each strain increment, their magnitude and direction (Lode angle), and its volumetric part (probes/deviatoric.hpp).
void add_deviatoric_columns(ResultsTable& t, const std::string& tag, const std::vector<std::array<double, 3>>& de);

// The parallel probes of every direction of an envelope, or of a deviatoric-plane campaign study.
struct ParallelRows {
  std::string plane = "rendulic";   // "deviatoric": the angles are Lode angles theta
  std::string convention;           // of Rendulic angles (ProbeSpec::convention), for the table's attribute
  std::vector<double> angle_deg;    // one per direction
  std::vector<std::array<double, 3>> dsigma;
  std::vector<ProbeColumns> ref, ep, e;  // one per direction of each model run
  bool has_ref = true, has_ep = true, has_e = true;  // a model not run has no columns, nor do its differences
  size_t grains = 0;                // of the probed state (avalanche threshold: 1 % of them)
};
// The table of envelope.csv: direction columns (alpha_sigma_deg, dsigma_x, dsigma_z; deviatoric: theta_sigma_deg,
// dsigma_x/y/z, dsigma_mean), add_model_columns of ref, ep, e, the differences pu and pc (eq 16), in the deviatoric
// plane add_deviatoric_columns of ref, ep, e, pu, pc, then de_ratio_ref_e, events_fraction_ref, avalanche_ref and,
// with the ledger in ref and ep, dissipated_pc; attributes plane, angle_convention, strain_sign.
ResultsTable parallel_table(const ParallelRows& d);

}  // namespace cp
