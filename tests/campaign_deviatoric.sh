#!/usr/bin/env bash
# Deviatoric-plane campaigns with the energy ledger, end to end (issue 17): a campaign with probe.plane = "deviatoric"
# on a prepared 150-grain state (confined only, with [crushing]: the states table of a state without a crushing record)
# x 3 Lode angles x 3 models writes in tables/S__base.csv the bytes of envelope.csv of an envelope job with
# envelope.plane = "deviatoric" on the same checkpoint (every column and value as written), energy columns included, and
# in campaign_summary.csv the envelope summary's rows (flow_vol_ratio last); the tables describe themselves
# (tests/check_outputs.py); plot_deviatoric.py and plot_energy.py draw the campaign table. A Rendulic campaign with the
# ledger has the table of one without it plus the energy columns (every other column the same bytes). Rendulic-only
# models, a Rendulic convention and an unknown plane are refused with one line naming the key, exit 2. --gather-only
# computes nothing and gathers the complete states only.
# About 30 s on 2 cores. Usage: campaign_deviatoric.sh CRUSHPROBE
set -euo pipefail
EXE="$(realpath "$1")"
SRC="$(cd "$(dirname "$0")/.." && pwd)"
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
export OMP_WAIT_POLICY=PASSIVE MPLBACKEND=Agg MPLCONFIGDIR="$T/mpl"
PROBE='magnitude = 0.3
ramp_steps = 500
max_hold_steps = 8000
energy_ledger = true'
CRUSH='[crushing]
sigma_lim0 = 5e8
var = 0.35
truncation = 0.0
min_diameter = 0.0'
# campaign FILE NAME PLANE MODELS DIRECTIONS LEDGER
campaign() {
  cat > "$1" <<TOML
[campaign]
name = "$2"
output = "$2_out"
threads = 2
[[state]]
name = "S"
checkpoint = "S.h5"
[state.prepare]
grains = 150
seed = 5
[probe]
plane = "$3"
directions = $5
models = $4
$(echo "$PROBE" | sed "s/energy_ledger = true/energy_ledger = $6/")
$CRUSH
TOML
}
campaign "$T/dev.toml" dev deviatoric '["reference", "noncrushable", "elastic"]' 3 true
"$EXE" campaign "$T/dev.toml" > "$T/dev.log" 2>&1 || fail "deviatoric campaign: $(tail -3 "$T/dev.log")"
[ -s "$T/dev_out/tables/states.csv" ] || fail "no states table"
cat > "$T/job.toml" <<TOML
[job]
kind = "envelope"
threads = 2
checkpoint = "$T/S.h5"
[envelope]
plane = "deviatoric"
directions = 3
[probe]
$PROBE
$CRUSH
TOML
"$EXE" run "$T/job.toml" -o "$T/env" > "$T/env.log" 2>&1 || fail "envelope job: $(tail -3 "$T/env.log")"

/usr/bin/python3 - "$T" <<'PY' || fail "the deviatoric campaign's tables"
import csv, json, math, os, sys
import numpy as np
T = sys.argv[1]
rows = lambda p: list(csv.reader(open(p)))
env, cam = rows(f"{T}/env/envelope.csv"), rows(f"{T}/dev_out/tables/S__base.csv")
assert cam[0] == env[0], ("columns differ", sorted(set(cam[0]) ^ set(env[0])))
for k, (a, b) in enumerate(zip(env[1:], cam[1:])):
    diff = [n for n, x, y in zip(env[0], a, b) if x != y]
    assert not diff, (f"row {k}: values differ", diff)
assert len(cam) == len(env) == 4, len(cam)
for m in ("ref", "ep", "e"):
    for c in ("work", "d_elastic", "friction", "damping", "crushing", "dissipated", "efficiency", "closure"):
        assert f"{c}_{m}" in cam[0], f"{c}_{m}"
assert "dissipated_pc" in cam[0] and "alpha_sigma_deg" not in cam[0]
t = np.genfromtxt(f"{T}/dev_out/tables/S__base.csv", delimiter=",", names=True)
assert list(t["theta_sigma_deg"]) == [0.0, 120.0, 240.0], t["theta_sigma_deg"]
ds = np.column_stack([t["dsigma_x"], t["dsigma_y"], t["dsigma_z"]])
mag = np.linalg.norm(ds, axis=1)
assert np.all(np.abs(t["dsigma_mean"]) <= 1e-15 * mag), t["dsigma_mean"]
e1 = np.array([-1, -1, 2]) / math.sqrt(6); e2 = np.array([1, -1, 0]) / math.sqrt(2)
th = np.mod(np.degrees(np.arctan2(ds @ e2, ds @ e1)), 360)
assert np.allclose(th, [0, 120, 240], atol=1e-9), th
closure = max(np.abs(t[f"closure_{m}"]).max() for m in ("ref", "ep", "e"))
assert closure < 0.01, f"energy closure {closure}"
# the summary: state, study, then the envelope summary's columns; its rows for components 0-3 are the envelope's
es, cs = rows(f"{T}/env/envelope_summary.csv"), rows(f"{T}/dev_out/tables/campaign_summary.csv")
assert cs[0] == ["state", "study"] + es[0] and cs[0][-1] == "flow_vol_ratio", cs[0]
assert [r[2:] for r in cs[1:5]] == es[1:5], "summary rows differ"
for f in ("S__base", "campaign_summary"):
    assert json.load(open(f"{T}/dev_out/tables/{f}.json"))["attributes"]["plane"] == "deviatoric", f
print(f"deviatoric campaign = envelope job: {len(cam[0])} columns, {int(t['events_ref'].sum())} events, closure <= {closure:.2g}")
PY
/usr/bin/python3 "$SRC/tests/check_outputs.py" "$SRC/docs/outputs.md" "$T/dev_out/tables" || fail "the campaign's tables do not describe themselves"
/usr/bin/python3 "$SRC/paper_figures/plot_deviatoric.py" "$T/dev_out/tables/S__base.csv" "$T/dev.png" > /dev/null || fail "plot_deviatoric.py"
/usr/bin/python3 "$SRC/paper_figures/plot_energy.py" "$T/dev_out/tables/S__base.csv" "$T/energy.png" > /dev/null || fail "plot_energy.py"
[ -s "$T/dev.png" ] && [ -s "$T/energy.png" ] || fail "figures not drawn"

# Rendulic: the ledger adds its columns and changes nothing else.
for on in true false; do
  mkdir -p "$T/r_$on"
  cp "$T/S.h5" "$T/r_$on/S.h5"
  campaign "$T/r_$on/c.toml" rendulic rendulic '["reference", "noncrushable", "elastic"]' 2 "$on"
  "$EXE" campaign "$T/r_$on/c.toml" > "$T/r_$on.log" 2>&1 || fail "Rendulic campaign ($on): $(tail -3 "$T/r_$on.log")"
done
/usr/bin/python3 - "$T" <<'PY' || fail "Rendulic campaign with the ledger"
import csv, sys
T = sys.argv[1]
on, off = (list(csv.reader(open(f"{T}/r_{x}/rendulic_out/tables/S__base.csv"))) for x in ("true", "false"))
energy = ("work_", "d_elastic_", "d_kinetic_", "friction_", "damping_", "crushing_", "tangential_history_", "dissipated_",
          "efficiency_", "closure_")
assert not [n for n in off[0] if n.startswith(energy)], "energy columns without the ledger"
added = [n for n in on[0] if n not in off[0]]
assert added and all(n.startswith(energy) for n in added) and "dissipated_pc" == on[0][-1], added
keep = [on[0].index(n) for n in off[0]]
assert [[r[k] for k in keep] for r in on] == off, "the ledger changed a column"
print(f"Rendulic campaign: the ledger adds {len(added)} columns, the other {len(off[0])} are the same bytes")
PY

# --gather-only computes nothing: with every task done it writes the tables; with one missing it says which state.
"$EXE" campaign "$T/dev.toml" --gather-only > "$T/g1.txt" 2>&1 || fail "--gather-only: $(cat "$T/g1.txt")"
grep -q "^wrote 1 table(s) and their campaign_summary under .*dev_out/tables (and states.csv)$" "$T/g1.txt" || fail "--gather-only: $(cat "$T/g1.txt")"
rm "$T/dev_out/results/S__base__t01__e.csv"
"$EXE" campaign "$T/dev.toml" --gather-only > "$T/g2.txt" 2>&1 || fail "--gather-only, one task missing: $(cat "$T/g2.txt")"
grep -q "^wrote 0 table(s) under" "$T/g2.txt" && grep -q "^1 not complete yet: S__base$" "$T/g2.txt" || fail "--gather-only: $(cat "$T/g2.txt")"
[ ! -e "$T/dev_out/results/S__base__t01__e.csv" ] || fail "--gather-only computed a task"

# Refusals: one line naming the file and the key, exit 2, nothing written.
refuse() {  # refuse KEY FILE
  local rc=0
  "$EXE" campaign "$2" > "$T/refused.txt" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] || fail "$1: exit $rc: $(cat "$T/refused.txt")"
  [ "$(wc -l < "$T/refused.txt")" -eq 1 ] && grep -q "^crushprobe: error: $2: line [0-9]*: key '$1'" "$T/refused.txt" \
    || fail "$1: $(cat "$T/refused.txt")"
}
campaign "$T/bad1.toml" bad1 deviatoric '["reference", "load_unload_reference"]' 3 false
refuse probe.models "$T/bad1.toml"
campaign "$T/bad2.toml" bad2 lode '["reference"]' 3 false
refuse probe.plane "$T/bad2.toml"
campaign "$T/bad3.toml" bad3 deviatoric '["reference"]' 3 false
sed -i 's/^directions = 3$/directions = 3\nconvention = "xz"/' "$T/bad3.toml"
refuse probe.convention "$T/bad3.toml"
for b in bad1 bad2 bad3; do [ ! -e "$T/${b}_out" ] || fail "$b: wrote $T/${b}_out"; done
echo "campaign_deviatoric: ok"
