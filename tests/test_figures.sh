#!/usr/bin/env bash
# paper_figures/ scripts on synthetic crushprobe outputs (paper_figures/synthetic.py writes files with the exact
# names, columns and JSON sidecars crushprobe writes): every plot script must produce a non-empty PNG and
# table2.py its Markdown tables. Debian's /usr/bin/python3 (matplotlib, numpy, h5py). About 10 s.
set -euo pipefail
PY=/usr/bin/python3
FIG="$(cd "$(dirname "$0")/../paper_figures" && pwd)"
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
png() {  # png FILE: exists, non-empty, PNG signature
  [ -s "$1" ] || fail "$1 not written"
  [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] || fail "$1 is not a PNG"
  echo "ok: $(basename "$1") ($(stat -c %s "$1") bytes)"
}
export MPLBACKEND=Agg MPLCONFIGDIR="$T/mpl"

"$PY" "$FIG/synthetic.py" "$T"
"$PY" "$FIG/plot_envelope.py" "$T/env/envelope.csv" "$T/envelope.png"; png "$T/envelope.png"
"$PY" "$FIG/plot_flow.py" "$T/env/envelope.csv" "$T/flow.png" --loading-deg 45; png "$T/flow.png"
"$PY" "$FIG/plot_flow.py" "$T/tables/eta0.3_IG1__split14.csv" "$T/flow_campaign.png"; png "$T/flow_campaign.png"
"$PY" "$FIG/plot_oedometer.py" "$T/small/oedometer_path.csv" "$T/mid/oedometer_path.csv" --points 31.5,50,31.5 \
  --paper -o "$T/oedometer.png"; png "$T/oedometer.png"
"$PY" "$FIG/plot_oedometer.py" "$T/mid/oedometer_path.csv" --void-ratio -o "$T/oedometer_e.png"; png "$T/oedometer_e.png"
"$PY" "$FIG/plot_campaign.py" "$T/tables" "$T/campaign.png" --cols 2 --same-scale; png "$T/campaign.png"
# Fig. 17's grid with two of the twelve states stored (the others blank panels)
mkdir -p "$T/t4"
for x in csv json; do cp "$T/tables/eta0_IG1__split14.$x" "$T/t4/A0__base.$x"; cp "$T/tables/eta1_IG1__split14.$x" "$T/t4/B1__base.$x"; done
"$PY" "$FIG/plot_campaign.py" "$T/t4" "$T/fig17.png" --table4; png "$T/fig17.png"

"$PY" "$FIG/plot_energy.py" "$T/env/envelope.csv" "$T/energy.png"; png "$T/energy.png"
# Deviatoric-plane envelope: the flows the script prints are the summary's, and the same when it computes them itself
# (no summary beside the table); a Rendulic-plane table is refused.
"$PY" "$FIG/plot_deviatoric.py" "$T/dev/envelope.csv" "$T/deviatoric.png" > "$T/dev.txt"; png "$T/deviatoric.png"
grep -q '^pc: flow theta 5.0 deg, volumetric/deviatoric 0.600$' "$T/dev.txt" && grep -q '^pu: flow theta 20.0 deg, volumetric/deviatoric 0.200$' "$T/dev.txt" \
  || fail "plot_deviatoric.py flows: $(cat "$T/dev.txt")"
mkdir "$T/dev_alone" && cp "$T/dev/envelope.csv" "$T/dev/envelope.json" "$T/dev_alone/"
"$PY" "$FIG/plot_deviatoric.py" "$T/dev_alone/envelope.csv" "$T/deviatoric2.png" > "$T/dev2.txt"; png "$T/deviatoric2.png"
cmp -s "$T/dev.txt" "$T/dev2.txt" || fail "plot_deviatoric.py without a summary: $(cat "$T/dev2.txt")"
! "$PY" "$FIG/plot_deviatoric.py" "$T/env/envelope.csv" "$T/no.png" 2> /dev/null || fail "plot_deviatoric.py drew a Rendulic table"
"$PY" "$FIG/plot_crushing_events.py" "$T/env/probe_crushing_events.csv" "$T/events.png"; png "$T/events.png"
"$PY" "$FIG/plot_probe_history.py" "$T/env/probe_histories.csv" "$T/env/probe_histories.csv" "$T/history.png" \
  --label mid --label large; png "$T/history.png"
"$PY" "$FIG/plot_proximity.py" "$T/mid/proximity_A.csv" "$T/proximity.png" --label A; png "$T/proximity.png"
"$PY" "$FIG/plot_triaxial.py" "$T/tx/triaxial.csv" "$T/triaxial.png"; png "$T/triaxial.png"
"$PY" "$FIG/plot_damping.py" 0.05="$T/env/envelope.csv" 0.6="$T/env/envelope.csv" "$T/damping.png" --alpha 90; png "$T/damping.png"
[ "$(wc -l < "$T/damping.csv")" = 3 ] || fail "plot_damping.py: its CSV should hold a header and 2 rows"
"$PY" "$FIG/plot_gsd.py" "$T/mid/gsd_start.csv" "$T/mid/gsd_A.csv" "$T/mid/gsd_B.csv" "$T/gsd.png" --retained; png "$T/gsd.png"
"$PY" "$FIG/plot_radial.py" "$T/camp" "$T/radial.png"; png "$T/radial.png"
"$PY" "$FIG/plot_flow_summary.py" "$T/camp" "$T/flow22.png"; png "$T/flow22.png"
# Table 4: the synthetic states A0, B0, A075 matched to the paper's rows by name, the paper's numbers beside them
"$PY" "$FIG/table4.py" "$T/camp" "$T/table4.csv" > "$T/table4.md"
[ "$(grep -c '^| A0 \|^| B0 \|^| A075 ' "$T/table4.md")" = 3 ] && grep -q '^A075,0.75,0.75,0.75,' "$T/table4.csv" \
  && grep -q '^B0,0,.*,52183,' "$T/table4.csv" || fail "table4.py: $(cat "$T/table4.md" "$T/table4.csv")"
[ "$(grep -c ',plastic crushing,' "$T/flow22.csv")" = 1 ] || fail "plot_flow_summary.py: components without probes must not be drawn"
"$PY" "$FIG/plot_methods.py" "$T/env/envelope.csv" "$T/camp/tables/A__base.csv" "$T/methods"
png "$T/methods/fig08_load_unload.png"; png "$T/methods/fig09_pure_crushing.png"
# both pure-crushing variants: the probed one (1.01/0.99 x ref - ep in the synthetic table) closer than the initial one
/usr/bin/python3 -c "import pandas as p, sys; d = p.read_csv(sys.argv[1]).dropna(subset=['eq15_error']); e, f = d.eq15_error_probed, d.eq15_error; sys.exit(0 if (e <= f).all() and (e < f).any() else 1)" \
  "$T/methods/methods_comparison.csv" || fail "plot_methods.py: eq15_error_probed should be below eq15_error on the synthetic table"
"$PY" "$FIG/plot_split.py" "$T/env/envelope.csv" 57="$T/camp/tables/A__split57.csv" delete="$T/camp/tables/A__splitdelete.csv" "$T/split.png"
png "$T/split.png"
# Table 3 from the synthetic numbers: mass lost 4e-4 and 1e-4 x events (6 at most) for delete and 57
grep -q '^delete,0.24,' "$T/split.csv" && grep -q '^57,0.06,' "$T/split.csv" || fail "plot_split.py table: $(cat "$T/split.csv")"
# §5 checks on the synthetic campaign: built so that the eta = 0 uncrushable peaks do not grow (equal) and all else holds
# (checks 5 and 6: the synthetic uncrushable flows are the more deviatoric and turn with eta)
"$PY" "$FIG/check_section5.py" "$T/camp" > "$T/s5.md"
grep -q '^6 of 7 checks hold (0 not judged)' "$T/s5.md" && grep -q '^| 0.75 | 5 uncrushable flow more deviatoric than crushing | A075 | .* | yes |$' "$T/s5.md" \
  && grep -q '^| 0 | 6 uncrushable flow more deviatoric as eta grows | A0, A075 | .* | yes |$' "$T/s5.md" && grep -q '^| 0 | 2 uncrushable magnitude grows with I_G | .* | no |$' "$T/s5.md" \
  || fail "check_section5.py: $(cat "$T/s5.md")"
# A flow direction with 50 deg of scatter is not defined: A075's check 4 is not judged, check 5 not made, and its
# uncrushable flow leaves check 6 (one state left: no row)
cp -r "$T/camp" "$T/camp_scatter"
/usr/bin/python3 - "$T/camp_scatter/tables/campaign_summary.csv" <<'PY'
import sys
p = sys.argv[1]
lines = open(p).read().split("\n")
head = next(i for i, l in enumerate(lines) if l.startswith("state,"))
cols = lines[head].split(",")
for i in range(head + 1, len(lines)):
    f = lines[i].split(",")
    if len(f) == len(cols) and f[cols.index("state")] == "2" and f[cols.index("component")] == "2":
        f[cols.index("flow_scatter_deg")] = "50"
        lines[i] = ",".join(f)
open(p, "w").write("\n".join(lines))
PY
"$PY" "$FIG/check_section5.py" "$T/camp_scatter" > "$T/s5b.md"
grep -q '^3 of 4 checks hold (1 not judged)' "$T/s5b.md" && grep -q '^| 0.75 | 4 crushing flow closer to the stress path | A075 | .*not judged | n/a |$' "$T/s5b.md" \
  || fail "check_section5.py with an undefined direction: $(cat "$T/s5b.md")"
echo "ok: check_section5.py"
/usr/bin/python3 -c "from PIL import Image; import sys; m = Image.open(sys.argv[1]).text; assert 'Source' in m, m" "$T/triaxial.png" \
  || fail "provenance missing from the PNG metadata"

"$PY" "$FIG/table2.py" paper > "$T/paper.md"
grep -q '^| mid | B | 10397 | 21785 | 9583 | 11334 | 868 | 876 | 50.0 | 22.0 | 22.0 | 0.440 | 0.268 |$' "$T/paper.md" \
  || fail "table2.py paper: row mid B wrong"
"$PY" "$FIG/table2.py" compare "$T/table2.txt" > "$T/cmp.md"
[ "$(grep -c '^| point_' "$T/cmp.md")" = 42 ] || fail "table2.py compare: expected 3 rows x 14 quantities"
grep -q '^| point_B.h5 B | mid, B | N | 21785 | 21400 | -1.8% |$' "$T/cmp.md" || fail "table2.py compare: N of B"
"$PY" "$FIG/table2.py" compare "$T/oedometer_stdout.txt" --sample large > "$T/cmp2.md"
grep -q '^| mid A | large, A | porosity n | 0.324 | 0.322 | -0.6% |$' "$T/cmp2.md" || fail "table2.py compare: job stdout"
echo "ok: table2.py"
"$PY" "$(dirname "$0")/test_figlib.py" || fail "figlib truncated-cosine fit"
echo "all figure scripts ok"
