#!/usr/bin/env bash
# A numerical blow-up stops a run (issue 15): soft grains (G = 10 MPa) confined to 500 MPa interpenetrate; the
# run must exit 3 with one line naming the step, the grains and the quantity, write the last state that passed the
# guards as last_good.h5 (a checkpoint that reads back), and mark run.json failed with the diagnosis. An error after
# the run log has started (an output that cannot be written) is the last line of log.crushprobe as well as of the
# terminal (issue 16), with exit 2 and run.json failed.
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
tail -1 "$T/out/log.crushprobe" | grep -q '^crushprobe: run stopped: numerical blow-up' || fail "the diagnosis is not the log's last line"

# history.csv cannot be written (a directory of that name): the error comes after the confinement, log open.
mkdir -p "$T/err/history.csv"
printf '[job]\nkind = "prepare"\n[specimen]\npreset = "tiny"\n' > "$T/err.toml"
set +e; "$EXE" run "$T/err.toml" -o "$T/err" > "$T/err.out" 2> "$T/err.err"; rc=$?; set -e
[ $rc -eq 2 ] || fail "unwritable output: exit $rc, expected 2: $(tail -2 "$T/err.err")"
last=$(tail -1 "$T/err.err")
echo "$last" | grep -q "^crushprobe: error: $T/err/history.csv: cannot write" || fail "unwritable output: $last"
[ "$(grep -c '^crushprobe:' "$T/err.err")" -eq 1 ] || fail "unwritable output: not one crushprobe line: $(cat "$T/err.err")"
[ "$(tail -1 "$T/err/log.crushprobe")" = "$last" ] || fail "the error is not the log's last line: $(tail -2 "$T/err/log.crushprobe")"
grep -q '^\[compaction\]' "$T/err/log.crushprobe" || fail "the log lacks the run before the error"
grep -q '"status": "failed"' "$T/err/run.json" || fail "unwritable output: run.json not failed"
echo "ok: $msg; $last"
