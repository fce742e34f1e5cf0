#!/usr/bin/env bash
# A deviatoric-plane envelope end to end (issue 17): the tiny specimen of tests/golden/probe.toml loaded
# oedometrically with crushing to 25 MPa, then probed at fixed p in 3 Lode angles (0, 120, 240 deg) x 3 models,
# |ds| = 10 % of sigma_1, short ramps. envelope.csv carries the deviatoric columns (theta_sigma_deg, dsigma_y,
# dsigma_mean, de_d1/d2/dev/vol_<m>, theta_de_<m>_deg for ref, ep, e, pu, pc) and they agree with its de_x/y/z columns;
# every applied increment keeps p; theta 0 is axisymmetric axial compression; the summary has flow_vol_ratio and the
# plane; probe_histories is keyed by theta; plot_deviatoric.py drew envelope.png; every table describes itself
# (tests/check_outputs.py against docs/outputs.md). Probe quality is not checked: on 300 grains at this |ds| the servo
# overshoots (flagged), as in the golden Rendulic case. About a minute on 2 cores. Usage: cli_deviatoric.sh CRUSHPROBE
set -euo pipefail
EXE="$1"
SRC="$(cd "$(dirname "$0")/.." && pwd)"
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cat > "$T/job.toml" <<'TOML'
[job]
kind = "envelope"
threads = 2
[specimen]
preset = "tiny"
[crushing]
[oedometer]
points = [25e6]
[envelope]
plane = "deviatoric"
directions = 3
[probe]
magnitude = 0.1
ramp_steps = 1500
max_hold_steps = 20000
TOML
"$EXE" run "$T/job.toml" -o "$T/out" > "$T/stdout.txt" 2> "$T/stderr.txt" || fail "run failed: $(tail -3 "$T/stderr.txt")"
grep -q 'peak at theta = ' "$T/stdout.txt" || fail "the summary lines do not name theta: $(grep -m1 'fit A' "$T/stdout.txt")"
grep -q 'wrote .*/envelope.png' "$T/stdout.txt" || fail "plot_deviatoric.py did not draw envelope.png: $(grep 'plot skipped' "$T/stderr.txt")"
/usr/bin/python3 - "$T/out" <<'PY' || fail "deviatoric columns"
import json, math, os, sys
import numpy as np
d = sys.argv[1]
t = np.genfromtxt(os.path.join(d, "envelope.csv"), delimiter=",", names=True)
assert "alpha_sigma_deg" not in t.dtype.names
assert list(t["theta_sigma_deg"]) == [0.0, 120.0, 240.0], t["theta_sigma_deg"]
ds = np.column_stack([t["dsigma_x"], t["dsigma_y"], t["dsigma_z"]])
mag = np.linalg.norm(ds, axis=1)
assert np.all(np.abs(ds.sum(axis=1)) <= 1e-15 * mag) and np.all(np.abs(t["dsigma_mean"]) <= 1e-15 * mag), ds.sum(axis=1)
assert ds[0, 0] == ds[0, 1] and ds[0, 2] > 0 and ds[0, 0] < 0, ds[0]   # theta 0: axial compression, axisymmetric
assert ds[1, 0] > 0 and np.isclose(ds[1, 1], ds[1, 2], rtol=1e-14), ds[1]  # theta 120: x compression
e1 = np.array([-1, -1, 2]) / math.sqrt(6); e2 = np.array([1, -1, 0]) / math.sqrt(2)
de = {m: np.column_stack([t[f"de_{a}_{m}"] for a in "xyz"]) for m in ("ref", "ep", "e")}
de["pu"], de["pc"] = de["ep"] - de["e"], de["ref"] - de["ep"]
for m, v in de.items():
    s = np.abs(v).max()
    for name, want in ((f"de_d1_{m}", v @ e1), (f"de_d2_{m}", v @ e2), (f"de_vol_{m}", v.sum(axis=1)),
                       (f"de_dev_{m}", np.hypot(v @ e1, v @ e2))):
        assert np.allclose(t[name], want, rtol=0, atol=1e-12 * s), (name, t[name], want)
    th = np.mod(np.degrees(np.arctan2(v @ e2, v @ e1)), 360)
    ok = np.hypot(v @ e1, v @ e2) > 1e-6 * s
    assert np.allclose(t[f"theta_de_{m}_deg"][ok], th[ok], atol=1e-9), (m, t[f"theta_de_{m}_deg"], th)
assert t["events_ref"].sum() > 0, "no reference probe crushed (the case is meant to crush at theta 0)"
s = np.genfromtxt(os.path.join(d, "envelope_summary.csv"), delimiter=",", names=True)
assert s.dtype.names[-1] == "flow_vol_ratio" and len(s) == 4, s.dtype.names
for f in ("envelope", "envelope_summary"):
    assert json.load(open(os.path.join(d, f + ".json")))["attributes"]["plane"] == "deviatoric", f
h = np.genfromtxt(os.path.join(d, "probe_histories.csv"), delimiter=",", names=True)
assert "theta_sigma_deg" in h.dtype.names and set(h["theta_sigma_deg"]) == {0.0, 120.0, 240.0}
print(f"deviatoric envelope ok: |ds| {mag[0]:.4g} Pa, {int(t['events_ref'].sum())} events in the reference probes")
PY
[ -s "$T/out/envelope.png" ] || fail "no envelope.png"
/usr/bin/python3 "$SRC/tests/check_outputs.py" "$SRC/docs/outputs.md" "$T/out" || fail "outputs do not describe themselves"
echo "cli_deviatoric: ok"
