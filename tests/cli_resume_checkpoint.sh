#!/usr/bin/env bash
# Resume from a periodic checkpoint inside a leg and inside a hold (issue 15, with the frame series of issue 16): the
# golden tiny crushing run (tests/golden/crushing.toml) to one point at 25 MPa (4 breakage events), with
# job.checkpoint_interval and particle and contact frames, is killed (SIGKILL) twice: once in the leg after a checkpoint.h5 of the leg exists
# and the run has gone on past it, once in the hold the same way. Each `run --resume` must go on from that
# checkpoint (not from the start: no packing), and the run must end with the same bytes as an uninterrupted one in
# every result file and every frame (VTU, .pvd series, LAMMPS dumps), with no frame more or less (run.json, the log
# and PNGs excepted: dates, timings, matplotlib). About a minute on 2 cores. Usage: cli_resume_checkpoint.sh CRUSHPROBE
set -euo pipefail
EXE="$1"
SRC="$(cd "$(dirname "$0")/.." && pwd)"
. "$SRC/tests/resume_lib.sh"
T="$(mktemp -d)"
trap 'kill $(jobs -p) 2>/dev/null || true; [ -n "${CRUSHPROBE_KEEP:-}" ] || rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
sed -e 's/^points = \[45e6\]/points = [25e6]\nrate = 40.0/' -e 's/^threads = 2/threads = 2\ncheckpoint_interval = 3000/' \
  "$SRC/tests/golden/crushing.toml" > "$T/job.toml"
printf '\n[output]\nparticle_interval = 5000\ncontact_interval = 7500\n' >> "$T/job.toml"
grep -q '^points = \[25e6\]' "$T/job.toml" && grep -q '^checkpoint_interval' "$T/job.toml" || fail "job edit"

# The reference runs the command the interrupted run will (checkpoints record the command line), then moves aside.
"$EXE" run "$T/job.toml" -o "$T/k" > "$T/ref.out" 2> "$T/ref.err" || fail "reference run: $(tail -2 "$T/ref.err")"
mv "$T/k" "$T/ref"
grep -q '^\[checkpoint\] step [0-9]*: leg to A' "$T/ref.err" || fail "no checkpoint in the leg: $(grep checkpoint "$T/ref.err" | head -3)"
grep -q '^\[checkpoint\] step [0-9]*: hold at A' "$T/ref.err" || fail "no checkpoint in the hold"
ls "$T/ref/frames" | grep -q 'path_contacts_[0-9]*\.vtu' || fail "no contact frames"

# kill_after STAGE LOG: SIGKILL the run once a checkpoint of STAGE ("leg to A", "hold at A") is written and the run has
# printed a progress line after it (so it went on past the checkpoint: later rows and frames must be dropped).
kill_after() {
  local pid=$1 stage=$2 log=$3
  for _ in $(seq 1500); do
    awk -v s="$stage" 'index($0, "[checkpoint] step") == 1 { c = index($0, s) > 0; p = 0 } /^\[oedometer\] step/ { p = 1 }
                       END { exit !(c && p) }' "$log" && break
    kill -0 "$pid" 2>/dev/null || break; sleep 0.02
  done
  kill -0 "$pid" 2>/dev/null || fail "the run ended before a checkpoint of the $stage: $(tail -2 "$log")"
  kill -KILL "$pid"; wait "$pid" 2>/dev/null || true
  grep '^\[checkpoint\] step' "$log" | tail -1 | sed 's/^\[checkpoint\] step \([0-9]*\):.*/\1/'
}

"$EXE" run "$T/job.toml" -o "$T/k" > "$T/k1.out" 2> "$T/k1.err" &
step1=$(kill_after $! "leg to A" "$T/k1.err")
"$EXE" run --resume "$T/k" > "$T/k2.out" 2> "$T/k2.err" &
step2=$(kill_after $! "hold at A" "$T/k2.err")
grep -q "^\[resume\] from checkpoint.h5 at step $step1: leg to A" "$T/k2.err" || fail "resume 1 not from the leg's checkpoint at step $step1: $(grep resume "$T/k2.err")"
"$EXE" run --resume "$T/k" > "$T/k3.out" 2> "$T/k3.err" || fail "resume 2: $(tail -2 "$T/k3.err")"
grep -q "^\[resume\] from checkpoint.h5 at step $step2: hold at A" "$T/k3.err" || fail "resume 2 not from the hold's checkpoint at step $step2: $(grep resume "$T/k3.err")"
for e in k2 k3; do ! grep -q '^\[compaction\]' "$T/$e.err" || fail "$e: the resumed run packed the specimen again"; done
n=$(same_results "$T/ref" "$T/k") || fail "$n"
[ "$(ls "$T/ref/frames")" = "$(ls "$T/k/frames")" ] || fail "frames differ: $(diff <(ls "$T/ref/frames") <(ls "$T/k/frames") | head -5)"
nf=$(ls "$T/ref/frames" | wc -l)
[ $n -ge 20 ] && [ $nf -ge 10 ] || fail "only $n files compared ($nf frames)"
echo "ok: $n result files ($nf of them frames) byte-identical after kills in the leg (step $step1) and the hold (step $step2)"
