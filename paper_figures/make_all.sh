#!/bin/bash
# Redraws every stored figure of paper_figures/results/ from the tables stored next to it (issue 11): one line per
# figure, skipped with a note when a result has not landed yet (e.g. a campaign still running). Debian's
# /usr/bin/python3. Usage: bash paper_figures/make_all.sh [RESULTS_DIR]   (default: paper_figures/results)
set -u
F="$(cd "$(dirname "$0")" && pwd)"
R="$(cd "${1:-$F/results}" && pwd)"
export MPLBACKEND=Agg
PY=/usr/bin/python3
ok=0 skipped=0 failed=0
# draw "FIGURE" INPUT... -- SCRIPT ARGS...: runs the script in the figure's folder when all inputs exist.
draw() {
  local fig=$1; shift
  local inputs=()
  while [ "$1" != "--" ]; do inputs+=("$1"); shift; done
  shift
  for i in "${inputs[@]}"; do
    if [ ! -e "$R/$i" ]; then echo "skipped: $fig ($i not stored)"; skipped=$((skipped + 1)); return; fi
  done
  local dir=$R/$(dirname "$fig")
  if (cd "$dir" && "$PY" "$F/$1" "${@:2}" > /dev/null); then echo "ok: $fig"; ok=$((ok + 1)); else echo "FAILED: $fig"; failed=$((failed + 1)); fi
}
# Fig. 5a-c: triaxial tests and oedometric paths
for t in small_triaxial_dr03 small_triaxial_dr07; do
  draw $t/triaxial.png $t/triaxial.csv -- plot_triaxial.py triaxial.csv triaxial.png
done
draw rev_small_mid_large/fig05c_rev_paths.png small_oedometer_ABC/oedometer_path.csv -- \
  plot_oedometer.py ../small_oedometer_ABC/oedometer_path.csv ../mid_oedometer_ABC/seed12345/oedometer_path.csv ../large_point_A/oedometer_path.csv --points 31.5,50,31.5 --paper --label small --label mid --label large -o fig05c_rev_paths.png
draw rev_small_mid_large/fig05d_gsd_A.png small_oedometer_ABC/gsd_A.csv large_point_A/gsd_A.csv -- plot_gsd.py ../small_oedometer_ABC/gsd_A.csv ../mid_point_B/gsd_A.csv \
  ../large_point_A/gsd_A.csv fig05d_gsd_A.png --label "small, A" --label "mid, A" --label "large, A"
draw mid_oedometer_ABC/fig05bc_oedometer.png mid_oedometer_ABC/seed12345/oedometer_path.csv -- \
  plot_oedometer.py seed12345/oedometer_path.csv seed2/oedometer_path.csv seed3/oedometer_path.csv --points 31.5,50,31.5 --paper -o fig05bc_oedometer.png
# Figs 6-7, 12-13 at A (mid and large)
for s in mid_point_A large_point_A; do
  draw $s/fig06_envelope.png $s/envelope.csv -- plot_envelope.py envelope.csv fig06_envelope.png
  draw $s/fig07_flow.png $s/envelope.csv $s/envelope_summary.csv -- plot_flow.py envelope.csv fig07_flow.png envelope_summary.csv
  draw $s/fig12_crushing_events_DC.png $s/probe_crushing_events.csv -- plot_crushing_events.py probe_crushing_events.csv fig12_crushing_events_DC.png --alpha 125.26
done
draw mid_point_A/fig13_probe_history_DC.png mid_point_A/probe_histories.csv -- plot_probe_history.py probe_histories.csv fig13_probe_history_DC.png
draw large_point_A/fig13_probe_history_DC_mid_large.png mid_point_A/probe_histories.csv large_point_A/probe_histories.csv -- \
  plot_probe_history.py ../mid_point_A/probe_histories.csv probe_histories.csv fig13_probe_history_DC_mid_large.png --label mid --label large
# Fig. 14: damping
draw mid_A_damping/fig14_damping_DC.png mid_A_damping/A__damping0.05.csv mid_point_A/envelope.csv -- \
  plot_damping.py 0.05=A__damping0.05.csv 0.3=A__damping0.3.csv 0.6=../mid_point_A/envelope.csv 0.8=A__damping0.8.csv fig14_damping_DC.png
# Fig. 15: B and C
for p in B C; do
  s=mid_point_$p
  draw $s/fig15_envelope_$p.png $s/envelope.csv -- plot_envelope.py envelope.csv fig15_envelope_$p.png
  draw $s/fig15_flow_$p.png $s/envelope.csv $s/envelope_summary.csv -- plot_flow.py envelope.csv fig15_flow_$p.png envelope_summary.csv
done
draw mid_point_B/fig15a_gsd_AB.png mid_point_B/gsd_B.csv -- plot_gsd.py gsd_start.csv gsd_A.csv gsd_B.csv fig15a_gsd_AB.png
draw mid_point_C/fig15a_gsd_ABC.png mid_point_C/gsd_C.csv mid_point_B/gsd_B.csv -- \
  plot_gsd.py ../mid_point_B/gsd_start.csv ../mid_point_B/gsd_A.csv ../mid_point_B/gsd_B.csv gsd_C.csv fig15a_gsd_ABC.png \
  --label start --label A --label B --label C
# Beyond the paper (issue 17 item 4): deviatoric envelope + energy at Table-4 state A0 (probes/campaigns/deviatoric_A0.toml)
draw deviatoric_A0/deviatoric_A0.png deviatoric_A0/A0__base.csv -- plot_deviatoric.py A0__base.csv deviatoric_A0.png campaign_summary.csv
draw deviatoric_A0/energy_A0.png deviatoric_A0/A0__base.csv -- plot_energy.py A0__base.csv energy_A0.png
# Beyond the paper (issue 17): the deviatoric-plane envelope at A (paper_figures/jobs/mid_A_deviatoric.toml)
draw mid_A_deviatoric/deviatoric_A.png mid_A_deviatoric/envelope.csv -- plot_deviatoric.py envelope.csv deviatoric_A.png
# Figs 8-9: load-unload and pure crushing at A; Figs 10-11 and Table 3: post-breakage rules
draw mid_A_methods/fig08_load_unload.png mid_A_methods/A__base.csv mid_point_A/envelope.csv -- \
  plot_methods.py ../mid_point_A/envelope.csv A__base.csv .
draw mid_A_split/fig11_split.png mid_A_split/A__split57.csv mid_A_split/A__splitdelete.csv mid_point_A/envelope.csv -- \
  plot_split.py ../mid_point_A/envelope.csv 57=A__split57.csv delete=A__splitdelete.csv fig11_split.png
# Fig. 11 with the criterion checked every 100 steps (the 57-ball avalanche study)
draw mid_A_split_check100/fig11_split_check100.png mid_point_A/envelope.csv mid_A_split_check100/A__split57.csv -- \
  plot_split.py ../mid_point_A/envelope.csv "14, every 100 steps=A__split14.csv" "57, every 100 steps=A__split57.csv" fig11_split_check100.png
draw mid_oedometer_split/fig10_oedometer_split.png mid_oedometer_split/split57/oedometer_path.csv mid_oedometer_split/splitdelete/oedometer_path.csv -- \
  plot_oedometer.py split14/oedometer_path.csv split57/oedometer_path.csv splitdelete/oedometer_path.csv --points 31.5,50 \
  --label "14-ball split" --label "57-ball split (avalanche at 30.8 MPa)" --label deletion -o fig10_oedometer_split.png
# The same with the crushing criterion checked every 100 steps (the 57-ball avalanche study, results/mid_A_split_test)
draw mid_oedometer_split/fig10_oedometer_split_check100.png mid_oedometer_split/split57_check100/oedometer_path.csv mid_oedometer_split/split14_check100/oedometer_path.csv -- \
  plot_oedometer.py split14/oedometer_path.csv split14_check100/oedometer_path.csv split57_check100/oedometer_path.csv split57/oedometer_path.csv \
  --points 31.5,50 --label "14-ball split, check every step" --label "14-ball split, check every 100 steps" \
  --label "57-ball split, check every 100 steps" --label "57-ball split, check every step (avalanche)" -o fig10_oedometer_split_check100.png
# Beyond the paper (issue 17): the energy balance of the probes at A (small); Fig. 9 with both pure-crushing variants
draw small_A_energy/energy.png small_A_energy/envelope.csv -- plot_energy.py envelope.csv energy.png
draw mid_A_pure/fig09_pure_crushing.png mid_A_pure/A__base.csv mid_point_A/envelope.csv -- plot_methods.py ../mid_point_A/envelope.csv A__base.csv .
# Figs 16-22: the Table-4 campaign
T=table4_mid
draw $T/fig16_radial_paths.png $T/paths $T/tables/states.csv -- plot_radial.py . fig16_radial_paths.png
draw $T/table4.csv $T/tables/states.csv -- table4.py . table4.csv
draw $T/fig17_envelopes.png $T/tables/A0__base.csv -- plot_campaign.py tables fig17_envelopes.png --table4
draw $T/tables/section5_checks.csv $T/tables/campaign_summary.csv $T/tables/states.csv -- check_section5.py ..
draw $T/fig22_flow_directions.png $T/tables/campaign_summary.csv $T/tables/states.csv -- plot_flow_summary.py . fig22_flow_directions.png
for eta in 0 03 075 1; do
  for lvl in A B C; do
    draw $T/fig18_21_flow_$lvl$eta.png $T/tables/$lvl${eta}__base.csv -- plot_flow.py tables/$lvl${eta}__base.csv fig18_21_flow_$lvl$eta.png
  done
done
echo "make_all: $ok redrawn, $skipped skipped (not stored yet), $failed failed"
[ "$failed" -eq 0 ]
