#include "solver/io/columns.hpp"

#include <regex>

namespace cp {

const std::vector<ColumnInfo>& column_dictionary() {
  // Strains compression positive; the Rendulic radial component dr = sqrt(2)/2 (dx + dy) (paper eqs 9-10).
  static const std::vector<ColumnInfo> d = {
      // probes and envelopes (envelope.csv, campaign tables)
      {"alpha_sigma_deg", "deg", false, "direction of the stress probe in the Rendulic plane (paper Fig. 3a)"},
      {"dsigma_[xyz]", "Pa", false, "stress increment of the probe on that axis"},
      // (names that a <m> pattern below would also match come first)
      {"eq15_error", "-", false, "|de_ref - de_ep - de_pure| / |de_ref| in the Rendulic plane (paper eq. 15)"},
      {"eq15_error_probed", "-", false, "|de_ref - de_ep - de_pure_probed| / |de_ref|: eq. 15 with the grains broken at sigma + ds "
                                       "(pure_crushing_probed)"},
      {"de_ratio_ref_e", "-", false, "|de_ref| / |de_e|: the probe's strain relative to the elastic one (paper Fig. 13)"},
      {"events_fraction_ref", "-", false, "crushing events of the reference probe per grain of the state"},
      {"avalanche_ref", "1", true, "1 if more than 1 % of the grains broke in the reference probe"},
      {"de_[xyz]_<m>", "-", false, "strain increment of the probe of model <m> on that axis"},
      {"de_[rz]_<m>", "-", false, "Rendulic strain increment of model <m>; pu = plastic-uncrushable (ep - e), pc = plastic-"
                                  "crushing (ref - ep, eq. 16), pc_lu = crushing residual of the load-unload probes (eq. 13)"},
      {"alpha_de_<m>_deg", "deg", false, "direction of the strain increment of model <m> in the Rendulic plane"},
      // deviatoric-plane envelopes and campaigns (envelope.plane, a campaign's probe.plane = "deviatoric";
      // probes/deviatoric.hpp): e1 = (-1,-1,2)/sqrt(6), e2 = (1,-1,0)/sqrt(2); Lode angles theta = atan2(v.e2, v.e1),
      // 0 = axial (z) compression, 120 x, 240 y
      {"theta_sigma_deg", "deg", false, "Lode angle theta of the stress probe in the deviatoric plane (fixed p): 0 axial (z) "
                                        "compression (= Rendulic alpha 125.26), 120 x compression, 240 y compression, 180 axial extension"},
      {"dsigma_mean", "Pa", false, "mean of the probe's stress increments (dsx + dsy + dsz) / 3: zero to round-off for a deviatoric probe"},
      {"de_d[12]_<m>", "-", false, "strain increment of model <m> projected on e1 = (-1,-1,2)/sqrt(6) or e2 = (1,-1,0)/sqrt(2) of the "
                                   "deviatoric plane"},
      {"de_dev_<m>", "-", false, "magnitude of the projection of model <m>'s strain increment on the deviatoric plane, hypot(d1, d2)"},
      {"theta_de_<m>_deg", "deg", false, "direction of that projection in the deviatoric plane (the convention of theta_sigma_deg)"},
      {"de_vol_<m>", "-", false, "volumetric part dex + dey + dez of model <m>'s strain increment (compression positive)"},
      {"events_<m>", "1", true, "crushing events during the probe of model <m>"},
      {"mass_lost_<m>", "-", false, "solid mass lost in splits during the probe, as a fraction of the solid mass"},
      {"equilibrated_<m>", "1", true, "1 if the probe ended in equilibrium (stress error and unbalanced force within tolerance)"},
      {"overshoot_<m>", "1", true, "1 if the probe's stress passed its target by more than the stop band"},
      {"steps_<m>", "1", true, "time steps the probe took"},
      {"faulted_<m>", "1", true, "1 if the campaign task of model <m> stopped with a diagnosed fault (tables/faulted_tasks.csv): its "
                                "row is NaN where the probe measured nothing (-1 in events, steps, overshoot) and the fits leave it "
                                "out (only in tables with one)"},
      // the energy ledger of the probes (probe.energy_ledger; solver/energy.hpp), per model <m>
      {"work_<m>", "J", false, "boundary work of the probe: the walls' normal forces times their inward moves, summed per step"},
      {"d_elastic_<m>", "J", false, "change of the elastic energy stored in the contacts (Hertz 2/5 F_n U + tangential spring |F_t|^2/(2 k_t))"},
      {"d_kinetic_<m>", "J", false, "change of the kinetic energy (translational + rotational, the integration's masses)"},
      {"friction_<m>", "J", false, "energy dissipated by sliding: removed by the Coulomb cap at sliding contacts (grains and walls)"},
      {"damping_<m>", "J", false, "energy removed by the local (Cundall) damping term"},
      {"crushing_<m>", "J", false, "energy removed by breakages: stored and kinetic energy of the broken grains minus the fragments'"},
      {"tangential_history_<m>", "J", false, "energy the incremental tangential law creates (+) or destroys (-) at fixed history: k_t "
                                             "changing with the overlap, contacts opening with a shear force"},
      {"dissipated_<m>", "J", false, "friction + damping + crushing of model <m>; dissipated_pc: reference minus non-crushable"},
      {"efficiency_<m>", "-", false, "share of the boundary work stored as elastic energy (d_elastic / work)"},
      {"closure_<m>", "-", false, "energy closure error (work + tangential_history - d_elastic - d_kinetic - dissipated) / |work|"},
      {"residual_[rz]_<m>", "-", false, "Rendulic residual strain after load and unload (paper §3.2)"},
      {"unload_events_<m>", "1", true, "crushing events during the unloading half of a load-unload probe"},
      // envelope_summary.csv and a campaign's tables/campaign_summary.csv (one row per state x study x component)
      {"state", "1", true, "campaign summary: index of the initial state ([[state]] order; names in the attributes state_<i>)"},
      {"study", "1", true, "campaign summary: index of the study (names in the attributes study_<i>)"},
      {"component", "1", true, "strain component of the row: 0 total (ref), 1 elastic (e), 2 plastic-uncrushable (ep - e), 3 "
                               "plastic-crushing (ref - ep); campaign summaries also 4 plastic (ref - e), 5 plastic-crushing of the "
                               "load-unload probes (residual lu_ref - lu_ep), 6 pure crushing, 7 pure crushing at sigma + ds (names in the "
                               "attributes component_<i>)"},
      {"fit_A", "-", false, "truncated-cosine fit |de| = A cos(alpha - alpha0) + B: amplitude"},
      {"fit_A_err", "-", false, "standard error of fit_A"},
      {"fit_alpha0_deg", "deg", false, "truncated-cosine fit: direction of the largest strain"},
      {"fit_alpha0_err_deg", "deg", false, "standard error of fit_alpha0_deg"},
      {"fit_B", "-", false, "truncated-cosine fit: offset"},
      {"fit_B_err", "-", false, "standard error of fit_B"},
      {"flow_direction_deg", "deg", false, "mean direction of the component's strain increments over the probes (flow)"},
      {"flow_scatter_deg", "deg", false, "standard deviation of those directions"},
      {"flow_probes_used", "1", true, "probes with a nonzero strain of that component"},
      {"flow_vol_ratio", "-", false, "deviatoric-plane summaries: volumetric part over deviatoric magnitude of the component's strain, "
                                     "summed over the probes of its flow direction (> 0: contractant)"},
      // paths (oedometer_path.csv, radial paths) and triaxial.csv
      {"s[xyz]", "Pa", false, "wall stress on that axis (compression positive)"},
      {"e[xyz]", "-", false, "strain on that axis from the reference lengths (compression positive)"},
      {"porosity", "-", false, "porosity of the retained spheres"},
      {"porosity_mc", "-", false, "porosity with the mass lost in splits counted as solid (fines filling voids, paper §2.4)"},
      {"grading_index", "-", false, "grading index I_G (Einav), retained grains plus the fractal complement of the lost mass"},
      {"particles", "1", true, "number of grains"},
      {"events", "1", true, "crushing events: cumulative on a path, since the probe's start in probe histories"},
      {"ea", "-", false, "axial strain (compression positive)"},
      {"ev", "-", false, "volumetric strain 1 - V/V0 (compression positive)"},
      {"q", "Pa", false, "deviatoric stress s1 - s3"},
      {"p", "Pa", false, "mean stress (s1 + 2 s3) / 3"},
      {"s1", "Pa", false, "axial stress"},
      {"s3", "Pa", false, "lateral (cell) stress, the mean of the two lateral walls"},
      {"q_over_p", "-", false, "stress ratio q / p"},
      {"phi_mob_deg", "deg", false, "mobilised friction angle asin((s1 - s3) / (s1 + s3))"},
      // campaign paths/<state>.csv (radial paths, Fig. 16) and tables/states.csv (Table 4)
      {"increment", "1", true, "radial path: increments of p done since the confinement (0: the confined state)"},
      {"state_name", "-", false, "name of the campaign state ([[state]] name)", true},
      {"eta_path", "-", false, "stress ratio q/p of the radial path that prepared the state (-1: a state read from a checkpoint)"},
      {"dsigma", "Pa", false, "magnitude |ds| of the state's probes ([probe] magnitude and magnitude_of; paper Table 4)"},
      {"particles_gen[1-9]", "1", true, "grains of that generation (1: never broken, 2: fragments of those, ...; 9: the 9th and later)"},
      {"mass_lost_fraction", "-", false, "solid mass lost in splits since the specimen was made, as a fraction of its solid mass"},
      // history.csv: the macroscopic state at every stage check (solver/io/history.cpp)
      {"stage", "-", false, "name of the stage the row belongs to (compaction, hold, oedometer_to_A, ...)", true},
      {"coordination", "-", false, "coordination number 2 C / N (grain-grain contacts C per grain)"},
      {"mech_coordination", "-", false, "mechanical coordination number (2 C - N1) / (N - N0 - N1), without rattlers (N0, N1: grains "
                                        "with no or one contact)"},
      {"ufr", "-", false, "unbalanced force ratio: mean |net force| per grain over mean |contact force| (grain and wall contacts)"},
      {"kinetic", "J", false, "kinetic energy of the grains, translational plus rotational"},
      {"contacts", "1", true, "grain-grain contacts (overlap > 0) of the last force evaluation"},
      {"sliding", "1", true, "grain-grain contacts sliding (at the Coulomb limit) in the last force evaluation"},
      // crushing events and per-grain tables
      {"step", "1", true, "time step (from the run's start; from the probe's start in probe tables)"},
      {"time", "s", false, "simulated time"},
      {"id", "1", true, "grain id (LAMMPS files add 1)"},
      {"generation", "1", true, "breakage generation: 0 original grains, 1 their fragments, ..."},
      {"[xyz]", "m", false, "grain centre"},
      {"radius", "m", false, "grain radius"},
      {"force", "N", false, "the contact force that broke the grain (paper eq. 5)"},
      {"limit_force", "N", false, "the grain's limit force at that contact (paper eqs 1, 6-7)"},
      {"mass_lost", "kg", false, "solid mass removed by the split (the mother's mass minus its fragments')"},
      {"order", "1", true, "breakage order within its probe (1 = first)"},
      {"model", "1", true, "probe model: 0 reference, 1 non-crushable, 2 elastic (campaigns: 3 load-unload reference, 4 load-unload "
                           "non-crushable, 5 pure crushing, 6 pure crushing at sigma + ds)"},
      // a campaign's tables/faulted_tasks.csv (probes/campaign.hpp faulted_tasks())
      {"key", "-", false, "campaign task key <state>/<study>/a<NN>|t<NN>/<model tag>", true},
      {"direction", "1", true, "campaign task: index of the probe direction (0 = first_deg)"},
      {"fault_step", "1", true, "time step at which the probe's fault was diagnosed (from the run's start)"},
      {"fault_grain", "1", true, "grain the diagnosis names (-1: none)"},
      {"diagnosis", "-", false, "the fault's one-line diagnosis (solver/guards.hpp)", true},
      {"d", "-", false, "proximity: proportional increase of all contact forces that breaks the grain, 1/max_c(F_c/F_lim,c) - 1 "
                        "(gsd tables: the sieve size in m, stated in their own metadata)"},
      {"ratio", "-", false, "max over the grain's contacts of F_c / F_lim,c (paper eqs 1, 5-7)"},
      // proximity --split-test (solver/crushing/split_test.hpp): one grain broken alone, forces evaluated with nothing moved
      {"pattern", "1", true, "split test: index of the split pattern (the table's metadata names them)"},
      {"ratio_before", "-", false, "split test: the broken grain's max F/F_lim before its split"},
      {"fragments", "1", true, "split test: fragments of the pattern (0: deletion)"},
      {"fragments_failing", "1", true, "split test: its fragments at F >= F_lim right after the split"},
      {"others_failing", "1", true, "split test: other grains newly at F >= F_lim right after the split (they were below before)"},
      {"max_ratio_others", "-", false, "split test: largest F/F_lim over the other grains right after the split"},
      {"fragments_failing_window", "1", true, "split test: fragments at F >= F_lim at any step of the hold after the split"},
      {"others_failing_window", "1", true, "split test: other grains newly at F >= F_lim at any step of the hold (check_interval 1)"},
      {"others_failing_end", "1", true, "split test: other grains newly at F >= F_lim at the hold's last step"},
      // gsd_*.csv
      {"passing", "-", false, "mass fraction finer than d: retained grains plus the lost mass on its fractal complement"},
      {"passing_retained", "-", false, "mass fraction finer than d among the retained grains alone"},
      {"passing_limit", "-", false, "the limiting fractal grading (d / d_max)^(3 - D)"},
      // calibration_trials.csv (crushprobe calibrate): one row per trial; a rerun reads it back
      {"index", "1", true, "calibration trial: its number (its folder trial_NN)"},
      {"loss", "-", false, "calibration trial: weighted mean of the squared normalised residuals against the targets"},
      {"met", "1", true, "calibration trial: 1 if every target is met within its tolerance"},
      {"wall_s", "s", false, "calibration trial: wall-clock time"},
      {"[A-Z].events", "1", false, "calibration trial: crushing events of the path at that point (NaN: point not reached)"},
      {"[A-Z].N", "1", false, "calibration trial: grains at that point (NaN: point not reached)"},
      {"[A-Z].gen[123]", "1", false, "calibration trial: grains of that generation at the point (1 = never broken; NaN: not reached)"},
      {"[A-Z].s[xyz]", "Pa", false, "calibration trial: wall stress on that axis at the point"},
      {"[A-Z].K0", "-", false, "calibration trial: (sx + sy) / (2 sz) at the point"},
      {"[A-Z].n", "-", false, "calibration trial: porosity of the retained spheres at the point"},
      {"[A-Z].n_mc", "-", false, "calibration trial: porosity with the lost mass counted as solid at the point"},
      {"[A-Z].ig", "-", false, "calibration trial: grading index I_G at the point"},
      {"[A-Z].mass_lost", "-", false, "calibration trial: solid mass lost in splits by the point, as a fraction of the solid mass"},
      {"[A-Z].overshoot", "-", false, "calibration trial: largest excursion of sz past the point's target over its leg and hold, / target"},
      {"<key>", "(the key's)", false, "calibration trial: the trial's value of a calibrated parameter, named by its job key (its unit "
                                      "and meaning are the key's, docs/keys.md, and given in the table's metadata)"},
  };
  return d;
}

namespace {
std::regex to_regex(const std::string& pattern) {
  std::string r;
  for (size_t k = 0; k < pattern.size(); ++k) {
    if (pattern.compare(k, 3, "<m>") == 0) {
      r += "[a-z][a-z0-9_]*?";
      k += 2;
    } else if (pattern.compare(k, 5, "<key>") == 0) {  // a job-file key, section.key
      r += "[a-z][a-z0-9_]*\\.[a-z][a-z0-9_]*";
      k += 4;
    } else if (pattern[k] == '[') {
      const size_t e = pattern.find(']', k);
      r += pattern.substr(k, e - k + 1);
      k = e;
    } else {
      r += std::isalnum((unsigned char)pattern[k]) || pattern[k] == '_' ? std::string(1, pattern[k]) : "\\" + std::string(1, pattern[k]);
    }
  }
  return std::regex(r);
}
}  // namespace

std::optional<ColumnInfo> find_column(const std::string& name) {
  static const std::vector<std::regex> re = [] {
    std::vector<std::regex> v;
    for (const auto& c : column_dictionary()) v.push_back(to_regex(c.pattern));
    return v;
  }();
  const auto& d = column_dictionary();
  for (size_t k = 0; k < d.size(); ++k)
    if (std::regex_match(name, re[k])) return d[k];
  return std::nullopt;
}

std::string columns_markdown() {
  std::string s =
      "# Result tables: the columns\n\n"
      "Generated from `solver/io/columns.cpp` (the table that writes the files; `tests/test_columns.cpp` checks that this\n"
      "file is current: rerun it with `CRUSHPROBE_UPDATE_DOCS=1` after a change). Every table (envelope, envelope_summary,\n"
      "probe_histories, probe_crushing_events, oedometer_path, crushing_events, gsd_*, proximity_*, history, triaxial,\n"
      "campaign tables, calibration_trials) is written three ways: `<stem>.csv` (a plain header line, read by numpy `genfromtxt(names=True)`\n"
      "and pandas `read_csv` with default options), `<stem>.json` (the table's metadata, and each column's unit, type and\n"
      "meaning) and `<stem>.h5` (one dataset per column with `units` and `description` attributes; counts, ids, steps and\n"
      "flags as int64, names as strings; file attributes `format`, `format_version`, `crushprobe_version` (version and git\n"
      "commit) and the table's own). `paper_figures/crushprobe_io.py` reads any of them into pandas with the units;\n"
      "`tests/check_outputs.py` checks real outputs against this table. Checkpoints (`point_A.h5`, ...) give every dataset\n"
      "`units` and `description` too, and label each entry of `/extra/crushing` (attributes `labels`, `units`).\n\n"
      "Strains are compression positive; the Rendulic radial component is dr = sqrt(2)/2 (dx + dy) (paper eqs 9-10).\n"
      "Model tags `<m>`: `ref` reference, `ep` non-crushable, `e` elastic, `pu` plastic-uncrushable, `pc`\n"
      "plastic-crushing, and the campaign's load-unload and pure-crushing tags. `<key>` is a job-file key (`section.key`):\n"
      "`calibration_trials` has one column per calibrated parameter, with that key's unit (docs/keys.md) in its metadata;\n"
      "its point columns `A.events`, ... are the trial's Table-2 values at each point of the path.\n\n"
      "| column | unit | type | meaning |\n|---|---|---|---|\n";
  for (const auto& c : column_dictionary())
    s += "| `" + c.pattern + "` | " + c.unit + " | " + c.type() + " | " + c.description + " |\n";
  return s;
}

}  // namespace cp
