#!/usr/bin/env bash
# Resume of an oedometric path after a finished point (issue 15): the golden tiny crushing run (tests/golden/
# crushing.toml) with two points, 25 and 45 MPa, periodic checkpoints and particle frames, is killed (SIGKILL) once
# point A is written, while it loads to B; its checkpoint.h5 is removed, so that `run --resume` goes on from the
# record of point A (tests/cli_resume_checkpoint.sh resumes from the checkpoint), not from the start, and ends with the
# same bytes as an uninterrupted run in every result file and frame (the frame series go on from point A; run.json,
# the log and PNGs excepted: dates, timings, matplotlib).
# Usage: cli_resume_path.sh CRUSHPROBE
set -euo pipefail
EXE="$1"
SRC="$(cd "$(dirname "$0")/.." && pwd)"
. "$SRC/tests/resume_lib.sh"
T="$(mktemp -d)"
trap 'kill $(jobs -p) 2>/dev/null || true; [ -n "${CRUSHPROBE_KEEP:-}" ] || rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
sed -e 's/^points = \[45e6\]/points = [25e6, 45e6]/' -e 's/^threads = 2/threads = 2\ncheckpoint_interval = 20000/' \
  "$SRC/tests/golden/crushing.toml" > "$T/job.toml"
printf '\n[output]\nparticle_interval = 10000\n' >> "$T/job.toml"
grep -q '^points = \[25e6, 45e6\]' "$T/job.toml" || fail "job edit"

# The reference run writes into the folder the interrupted run will use (checkpoints record the command line), then
# moves aside.
"$EXE" run "$T/job.toml" -o "$T/k" > "$T/ref.out" 2> "$T/ref.err" || fail "reference run: $(tail -2 "$T/ref.err")"
mv "$T/k" "$T/ref"
[ -e "$T/ref/checkpoint.h5" ] || fail "no periodic checkpoint.h5"
"$EXE" table2 "$T/ref/checkpoint.h5" > /dev/null || fail "checkpoint.h5 does not read back"

"$EXE" run "$T/job.toml" -o "$T/k" > "$T/k1.out" 2> "$T/k1.err" &
pid=$!
# a progress line of the leg to B: point A and its resume phase are written before it
on_leg_b() { awk '/^\[oedometer\] point A/ { a = 1 } a && /^\[oedometer\] step/ { f = 1 } END { exit !f }' "$T/k1.err"; }
for _ in $(seq 3000); do on_leg_b && break
  kill -0 $pid 2>/dev/null || break; sleep 0.1; done
kill -0 $pid 2>/dev/null || fail "the run ended before the leg to B: $(tail -2 "$T/k1.err")"
grep -q '^\[oedometer\] point A' "$T/k1.err" || fail "killed before point A was written"
kill -KILL $pid
wait $pid 2>/dev/null || true
[ "$(cut -d' ' -f1 "$T/k/resume/phase")" = point_A ] || fail "phase after point A: $(cat "$T/k/resume/phase")"
rm -f "$T/k/checkpoint.h5"
"$EXE" run --resume "$T/k" > "$T/k2.out" 2> "$T/k2.err" || fail "resume: $(tail -2 "$T/k2.err")"
grep -q '^\[resume\] the path goes on after point A' "$T/k2.err" || fail "did not resume after point A: $(grep resume "$T/k2.err")"
! grep -q '^\[compaction\]' "$T/k2.err" || fail "the resumed run packed the specimen again"
! grep -q '^\[resume\] from checkpoint' "$T/k2.err" || fail "resumed from a checkpoint, not from point A"
n=$(same_results "$T/ref" "$T/k") || fail "$n"
[ "$(ls "$T/ref/frames")" = "$(ls "$T/k/frames")" ] || fail "frames differ: $(diff <(ls "$T/ref/frames") <(ls "$T/k/frames") | head -5)"
[ $n -ge 20 ] || fail "only $n files compared"
echo "ok: $n result files byte-identical after a kill between points A and B"
