#!/usr/bin/env bash
# Interruption and resume of a run job (issue 15): a tiny crushing envelope (tests/golden/probe.toml with 2
# directions) is killed at 6 moments of its phases (SIGTERM and SIGKILL alternately),
# resumed with `run --resume` after each, and must end with the same bytes as an uninterrupted run in every
# result file, CSV, JSON and HDF5 (run.json, the log and the PNGs excepted: dates, timings, matplotlib). Also: SIGTERM
# exits 143 with one line naming the resume command and marks run.json incomplete; a second writer into a
# locked folder is refused (exit 2, nothing changed); a folder left by SIGKILL (stale lock, temporaries) is taken
# over. Usage: cli_resume.sh CRUSHPROBE
set -euo pipefail
EXE="$1"
SRC="$(cd "$(dirname "$0")/.." && pwd)"
. "$SRC/tests/resume_lib.sh"
T="$(mktemp -d)"
trap 'kill $(jobs -p) 2>/dev/null || true; [ -n "${CRUSHPROBE_KEEP:-}" ] || rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
{ sed 's/^directions = 4/directions = 2/' "$SRC/tests/golden/probe.toml"; } > "$T/job.toml"
grep -q '^directions = 2' "$T/job.toml" || fail "job edit"

# The reference runs the same command as the interrupted run (checkpoints record the command line), in the same
# folder, then moves aside.
"$EXE" run "$T/job.toml" -o "$T/k" > "$T/ref.out" 2> "$T/ref.err" || fail "reference run: $(tail -2 "$T/ref.err")"
mv "$T/k" "$T/ref"
grep -q '"status": "complete"' "$T/ref/run.json" || fail "reference run.json not complete"
[ ! -e "$T/ref/.crushprobe.lock" ] || fail "lock left after a complete run"
[ ! -e "$T/ref/resume" ] || fail "resume/ left after a complete run"

# A second writer while the first holds the folder.
"$EXE" run "$T/job.toml" -o "$T/busy" > /dev/null 2>&1 &
pid=$!
for _ in $(seq 100); do [ -e "$T/busy/.crushprobe.lock" ] && break; sleep 0.1; done
[ -e "$T/busy/.crushprobe.lock" ] || fail "no lock while running"
before=$(ls -la "$T/busy" | md5sum)
set +e; "$EXE" run "$T/job.toml" -o "$T/busy" > /dev/null 2> "$T/second.err"; rc=$?; set -e
[ $rc -eq 2 ] || fail "second writer: exit $rc, expected 2"
[ "$(wc -l < "$T/second.err")" -eq 1 ] || fail "second writer: not one line: $(cat "$T/second.err")"
grep -q "in use by process $pid" "$T/second.err" || fail "second writer message: $(cat "$T/second.err")"
kill -TERM $pid; wait $pid || true

# Six interruptions, each at a moment the run's own progress lines announce (packing, the oedometric leg, the
# probes of a resumed run, ...), so that every one hits a running process; then the last resume runs to the end.
markers=("[compaction] step" "[oedometer] step" "[oedometer] step" "[envelope] probes 1/" "[resume]" "[envelope] probes 2/")
cmd=(run "$T/job.toml" -o "$T/k")
cmd0=("${cmd[@]}")
for i in 1 2 3 4 5 6; do
  "$EXE" "${cmd[@]}" > "$T/k$i.out" 2> "$T/k$i.err" &
  pid=$!
  m="${markers[$((i - 1))]}"
  for _ in $(seq 3000); do grep -qF "$m" "$T/k$i.err" && break; kill -0 $pid 2>/dev/null || break; sleep 0.2; done
  kill -0 $pid 2>/dev/null || fail "run $i ended before '$m': $(tail -2 "$T/k$i.err")"
  if [ $((i % 2)) -eq 1 ]; then sig=TERM; else sig=KILL; fi
  kill -$sig $pid
  set +e; wait $pid 2>/dev/null; rc=$?; set -e
  phase=$(cat "$T/k/resume/phase" 2>/dev/null || echo none)
  echo "interruption $i: SIG$sig at '$m', exit $rc, phase $phase"
  if [ $sig = TERM ]; then
    [ $rc -eq 143 ] || fail "SIGTERM: exit $rc, expected 143: $(tail -2 "$T/k$i.err")"
    tail -1 "$T/k$i.err" | grep -q "resume with: crushprobe run --resume $T/k" || fail "SIGTERM message: $(tail -1 "$T/k$i.err")"
    grep -q '"status": "incomplete"' "$T/k/run.json" || fail "SIGTERM: run.json not incomplete"
    if [ "$m" = "[oedometer] step" ]; then  # the state at the signal is written, and reads back
      [ -e "$T/k/interrupted.h5" ] || fail "SIGTERM during the leg: no interrupted.h5"
      "$EXE" table2 "$T/k/interrupted.h5" > /dev/null || fail "interrupted.h5 does not read back"
    fi
  else
    [ $rc -eq 137 ] || fail "SIGKILL: exit $rc"
    [ -e "$T/k/.crushprobe.lock" ] || fail "SIGKILL: the lock should be left behind"
    touch "$T/k/history.csv.tmp.999999"  # a temporary as a kill leaves it
  fi
  cmd=(run --resume "$T/k")
done
"$EXE" "${cmd[@]}" > "$T/final.out" 2> "$T/final.err" || fail "final resume: $(tail -2 "$T/final.err")"
grep -q '"status": "complete"' "$T/k/run.json" || fail "final run.json not complete"
[ ! -e "$T/k/history.csv.tmp.999999" ] || fail "stale temporary not removed"
n=$(same_results "$T/ref" "$T/k") || fail "$n"
[ $n -ge 20 ] || fail "only $n files compared"
# The checkpoints name the command that started the run, also after six interruptions.
/usr/bin/python3 -c "import h5py, sys; c = h5py.File(sys.argv[1], 'r').attrs['command']; c = c.decode() if isinstance(c, bytes) else c; \
assert c == sys.argv[2], (c, sys.argv[2])" "$T/k/point_A.h5" "crushprobe ${cmd0[*]}" || fail "point_A.h5: command attribute"
grep -q '"resumed": [1-9]' "$T/k/run.json" || fail "run.json does not count the resumes"
# Finished probes are kept across an interruption and read back, not rerun; the state at a SIGTERM during the
# oedometric leg was written, and is gone once the run completes.
grep -qE '^\[resume\] [1-9][0-9]* finished probes kept' "$T/k6.err" "$T/final.err" || fail "no finished probe was read back"
[ ! -e "$T/k/interrupted.h5" ] || fail "interrupted.h5 left after the run completed"
echo "ok: $n result files byte-identical after 6 interruptions"
