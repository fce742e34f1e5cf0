#!/usr/bin/env bash
# `crushprobe calibrate` end to end on a cheap target: the tiny specimen (300 grains) loaded oedometrically to
# 4 MPa, one parameter (sigma_lim0) and one target (events at A); then a rerun resumes without new trials, and
# a bad [calibration] key is refused (exit 2, one line naming file and key). About a minute on 2 cores.
set -u
exe=$1
dir=${KEEP:-$(mktemp -d)}
[ -n "${KEEP:-}" ] || trap "rm -rf $dir" EXIT
fail() { echo "cli_calibrate: $*"; exit 1; }
cat > "$dir/targets.toml" <<'T'
[[target]]
name = "A.events"
value = 6
tol = 1.0
relative = true
T
cat > "$dir/calib.toml" <<T
[job]
kind = "oedometer"
output = "$dir/out"
threads = 2
[specimen]
preset = "tiny"
seed = 41
[crushing]
sigma_lim0 = 6e8
var = 0.35          # the mechanism tests' crushing model (tests/test_util.hpp): crushes a 300-grain specimen at 4 MPa
truncation = 0.0
min_diameter = 0.0
[oedometer]
points = [4e6]
rate = 50.0
quiet_steps = 2000
[calibration]
targets = "targets.toml"
max_trials = 5
parallel = 2
parameters = [ { key = "crushing.sigma_lim0", lo = 4.5e8, hi = 8e8, log = true } ]
T
"$exe" calibrate "$dir/calib.toml" > "$dir/stdout" 2> "$dir/stderr" || { tail -5 "$dir/stderr"; fail "calibrate failed"; }
grep -q "^calibrate: every target met" "$dir/stdout" || { cat "$dir/stdout"; fail "target not met in 5 trials"; }
[ -f "$dir/out/calibration_trials.csv" ] && [ -f "$dir/out/compacted.h5" ] || fail "missing outputs"
grep -q "^crushing.sigma_lim0 = " "$dir/out/calibration_best.toml" || fail "calibration_best.toml lacks the parameter"
n1=$(($(wc -l < "$dir/out/calibration_trials.csv") - 1))
[ "$n1" -ge 1 ] || fail "no trial logged"
# The trial log is a results table (issue 16): sidecar and .h5, every column documented (the parameter's unit is its
# key's, Pa), like every table and checkpoint of the run; checkpoints record the command line, not a description.
src=$(cd "$(dirname "$0")/.." && pwd)
/usr/bin/python3 "$src/tests/check_outputs.py" "$src/docs/outputs.md" "$dir/out" > "$dir/check.txt" || fail "outputs not self-describing"
grep -q "calibration_trials" "$dir/check.txt" || fail "calibration_trials not checked: $(cat "$dir/check.txt")"
/usr/bin/python3 - "$dir/out" "$exe calibrate $dir/calib.toml" <<'PY' || fail "trial log metadata or checkpoint command"
import json, sys, h5py
out, cmd = sys.argv[1], sys.argv[2]
cols = {c["name"]: c for c in json.load(open(out + "/calibration_trials.json"))["columns"]}
assert cols["crushing.sigma_lim0"]["unit"] == "Pa", cols["crushing.sigma_lim0"]
assert cols["A.events"]["unit"] == "1" and cols["index"]["type"] == "int64", (cols["A.events"], cols["index"])
with h5py.File(out + "/calibration_trials.h5") as f:
    assert f["crushing.sigma_lim0"].attrs["units"] in (b"Pa", "Pa")
for ck in (out + "/compacted.h5", out + "/trial_00/point_A.h5"):
    with h5py.File(ck) as f:
        c = f.attrs["command"]
        c = c.decode() if isinstance(c, bytes) else c
        assert c.endswith(cmd.split(" ", 1)[1]) and c.split(" ", 1)[0].endswith("crushprobe"), (ck, c)
PY
"$exe" calibrate "$dir/calib.toml" > "$dir/stdout2" 2>/dev/null || fail "rerun failed"
grep -q "trials reused" "$dir/stdout2" || fail "rerun did not reuse the log"
n2=$(($(wc -l < "$dir/out/calibration_trials.csv") - 1))
[ "$n1" = "$n2" ] || fail "rerun computed new trials ($n1 -> $n2)"
sed 's/^parallel = 2$/parallel = 2\nbogus = 1/' "$dir/calib.toml" > "$dir/bad.toml"
"$exe" calibrate "$dir/bad.toml" > /dev/null 2> "$dir/err"; rc=$?
[ "$rc" = 2 ] && [ "$(wc -l < "$dir/err")" = 1 ] && grep -q "bad.toml: line [0-9]*: key 'calibration.bogus': unknown key" "$dir/err" \
  || { cat "$dir/err"; fail "bad key: rc $rc"; }
echo "cli_calibrate: ok ($n1 trials)"
