#!/usr/bin/env bash
# A numerical blow-up stops a run (issue 15): soft grains (G = 10 MPa) confined to 500 MPa interpenetrate; the
# run must exit 3 with one line naming the step, the grains and the quantity, write the last state that passed the
# guards as last_good.h5 (a checkpoint that reads back), and mark run.json failed with the diagnosis.
# Usage: cli_faults.sh CRUSHPROBE
set -euo pipefail
EXE="$1"
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
printf '[job]\nkind = "prepare"\n[specimen]\npreset = "tiny"\n[material]\nG = 1e7\n[confinement]\npressure = 5e8\n' > "$T/job.toml"
set +e; "$EXE" run "$T/job.toml" -o "$T/out" > "$T/stdout.txt" 2> "$T/stderr.txt"; rc=$?; set -e
[ $rc -eq 3 ] || fail "exit $rc, expected 3: $(tail -2 "$T/stderr.txt")"
msg=$(grep '^crushprobe:' "$T/stderr.txt")
[ "$(echo "$msg" | wc -l)" -eq 1 ] || fail "not one crushprobe line: $msg"
# the first guard to trip names the quantity: an overlap past the smaller radius, or the porosity it drives out of (0, 1)
echo "$msg" | grep -Eq 'run stopped: numerical blow-up at step [0-9]+ \(t = [0-9.e+-]+ s\): (grains [0-9]+ and [0-9]+ overlap by [0-9.]+ of the smaller radius|porosity -?[0-9.e+-]+ outside \(0, 1\))' || fail "diagnosis: $msg"
echo "$msg" | grep -q 'last good state (step [0-9]*) in' || fail "no last good state: $msg"
"$EXE" table2 "$T/out/last_good.h5" > "$T/t2.txt" || fail "last_good.h5 does not read back"
grep -q '"status": "failed"' "$T/out/run.json" || fail "run.json not failed"
grep -q '"message": "numerical blow-up' "$T/out/run.json" || fail "run.json lacks the diagnosis"
[ ! -e "$T/out/.crushprobe.lock" ] || fail "lock left behind"
[ ! -e "$T/out/confined.h5" ] || fail "a failed preparation wrote its result"
echo "ok: $msg"
