#!/bin/bash
# Campaigns on 2 MPI ranks (issue 11): tasks handed out dynamically (longest first, to whichever rank asks) and
# statically (task k on rank k mod 2) write the same result files and tables (the per-state tables and
# campaign_summary: CSV, JSON, HDF5), byte for byte, as a 1-process threaded run; both ranks compute; the
# summary has the documented columns. A 2-rank campaign killed (SIGTERM to mpirun) and run again recomputes
# nothing that had finished (the files keep their inodes and times) and ends with the same bytes.
# The threaded run's tables describe themselves (tests/check_outputs.py: columns in docs/outputs.md, units, types).
# Skips (77) without mpirun or without an MPI build, after the threaded run and its check.
set -eu
bin=$(realpath "$1")
src="$(cd "$(dirname "$0")/.." && pwd)"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_WAIT_POLICY=PASSIVE
dir=$(mktemp -d)
mpi_pid=
trap '[ -n "$mpi_pid" ] && kill "$mpi_pid" 2>/dev/null; rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
# campaign DIR DIRECTIONS: a campaign file in DIR (a prepared 150-grain state, 3 models, 2 studies).
campaign() {
  mkdir -p "$1"
  cat > "$1/c.toml" <<TOML
[campaign]
name = "mpi_check"
output = "out"
[[state]]
name = "S"
checkpoint = "S.h5"
[state.prepare]
grains = 150
seed = 5
[probe]
directions = $2
magnitude = 0.05
ramp_steps = 500
max_hold_steps = 8000
models = ["reference", "noncrushable", "elastic"]
[study]
damping = [0.6, 0.7]
TOML
}
# same A B: every result file and table of A is in B with the same bytes; prints the count.
same() {
  local n=0 f g
  for f in "$1"/out/results/*.csv "$1"/out/tables/*; do
    g=$2/${f#$1/}
    cmp -s "$f" "$g" || { echo "differs: $f $g"; diff "$f" "$g" | head; return 1; }
    n=$((n + 1))
  done
  echo "$n"
}

for run in threads dynamic static; do campaign "$dir/$run" 3; done
"$bin" campaign "$dir/threads/c.toml" --threads 2 > "$dir/threads.log" 2>&1 || { cat "$dir/threads.log"; fail "threaded run"; }
/usr/bin/python3 "$src/tests/check_outputs.py" "$src/docs/outputs.md" "$dir/threads/out/tables" || fail "threaded run's tables"
# The prepared state's checkpoint records the command line that prepared it (issue 16), and what it is.
/usr/bin/python3 - "$dir/threads/S.h5" "campaign $dir/threads/c.toml --threads 2" <<'PY' || fail "S.h5: command"
import sys, h5py
s = lambda v: v.decode() if isinstance(v, bytes) else str(v)
with h5py.File(sys.argv[1]) as f:
    c, p = s(f.attrs["command"]), s(f["provenance"].attrs["prepared"])
assert c.endswith(" " + sys.argv[2]) and c.split(" ")[0].endswith("crushprobe"), c
assert p.endswith("prepared state S"), p
PY
command -v mpirun >/dev/null || { echo "mpirun not found: skipped"; exit 77; }
ldd "$bin" | grep -q libmpi || { echo "$bin built without MPI: skipped"; exit 77; }
mpirun -np 2 --oversubscribe "$bin" campaign "$dir/dynamic/c.toml" --threads 1 > "$dir/dynamic.log" 2>&1 || { cat "$dir/dynamic.log"; fail "dynamic run"; }
mpirun -np 2 --oversubscribe "$bin" campaign "$dir/static/c.toml" --threads 1 --schedule static > "$dir/static.log" 2>&1 || { cat "$dir/static.log"; fail "static run"; }
for run in dynamic static; do
  n=$(same "$dir/threads" "$dir/$run") || fail "$run: $n"
  # 18 task files + 2 tables, the summary and the states table, 3 files each (csv, json, h5)
  [ "$n" -eq 30 ] || fail "$run: expected 18 task files + 4 tables x 3 files, compared $n"
  for r in 0 1; do
    grep -Eq "^\[campaign rank $r\] [1-9][0-9]* task\(s\) computed" "$dir/$run.log" || { cat "$dir/$run.log"; fail "$run: rank $r computed nothing"; }
  done
done
grep -q "longest first" "$dir/dynamic.log" || fail "the dynamic run does not say its order"
grep -q "static (task k on rank k mod ranks)" "$dir/static.log" || fail "the static run does not say its order"
# The summary: one row per state x study x component (total, elastic, plastic uncrushable, crushing, plastic).
head -1 "$dir/threads/out/tables/campaign_summary.csv" | grep -qx \
  "state,study,component,fit_A,fit_A_err,fit_alpha0_deg,fit_alpha0_err_deg,fit_B,fit_B_err,flow_direction_deg,flow_scatter_deg,flow_probes_used" \
  || fail "campaign_summary.csv header: $(head -1 "$dir/threads/out/tables/campaign_summary.csv")"
[ "$(wc -l < "$dir/threads/out/tables/campaign_summary.csv")" -eq 11 ] || fail "campaign_summary.csv: expected 10 rows"
# Progress: the aggregate line on rank 0 with the ETA.
grep -q "^\[campaign\] tasks 18/18 (0 done before), 0 running, 0 failed" "$dir/dynamic.log" || { cat "$dir/dynamic.log"; fail "no final progress line"; }
echo "threaded, dynamic and static 2-rank runs agree on $n files"

# Killed and resumed: 16 directions (96 tasks), SIGTERM to mpirun once a few have finished.
campaign "$dir/ref" 16
campaign "$dir/kill" 16
"$bin" campaign "$dir/ref/c.toml" --threads 2 > "$dir/ref.log" 2>&1 || { cat "$dir/ref.log"; fail "reference run"; }
cp "$dir/ref/S.h5" "$dir/kill/S.h5"  # the same prepared state: the runs differ only in being killed
mpirun -np 2 --oversubscribe "$bin" campaign "$dir/kill/c.toml" --threads 1 > "$dir/kill1.log" 2>&1 &
mpi_pid=$!
for _ in $(seq 600); do
  [ "$(ls "$dir/kill/out/results" 2>/dev/null | grep -c 'csv$')" -ge 6 ] && break
  sleep 0.1
done
kill -TERM "$mpi_pid"
rc=0
wait "$mpi_pid" || rc=$?
mpi_pid=
before=$(ls "$dir/kill/out/results" | grep -c 'csv$')
[ "$rc" -ne 0 ] || { cat "$dir/kill1.log"; fail "the killed run exited 0"; }
[ "$before" -lt 96 ] || fail "the run finished before it was killed"
grep -q "interrupted by signal 15" "$dir/kill1.log" || { cat "$dir/kill1.log"; fail "no interruption line"; }
[ "$(grep -c '^crushprobe:' "$dir/kill1.log")" -eq 1 ] || { cat "$dir/kill1.log"; fail "the interruption is not one line"; }
stat -c '%n %i %Y.%y' "$dir"/kill/out/results/*.csv > "$dir/before.txt"
: > "$dir/kill/out/results/x.csv.tmp.999999"  # a temporary of a dead process (a SIGKILL leaves them)
mpirun -np 2 --oversubscribe "$bin" campaign "$dir/kill/c.toml" --threads 1 > "$dir/kill2.log" 2>&1 || { cat "$dir/kill2.log"; fail "resumed run"; }
stat -c '%n %i %Y.%y' $(cut -d' ' -f1 "$dir/before.txt") | cmp -s - "$dir/before.txt" || fail "a finished task was rewritten"
grep -q "^\[campaign\] 96 tasks: $((96 - before)) computed in this run, $before already done, 0 left" "$dir/kill2.log" \
  || { cat "$dir/kill2.log"; fail "the resumed run did not compute exactly the $((96 - before)) unfinished tasks"; }
grep -q "estimates from measured durations" "$dir/kill2.log" || fail "the resumed run did not use the measured durations"
[ ! -e "$dir/kill/out/results/x.csv.tmp.999999" ] || fail "a dead process's temporary was left"
grep -q '^\[campaign\] removed 1 temporaries of a killed run' "$dir/kill2.log" || fail "temporaries: $(grep temporar "$dir/kill2.log")"
n=$(same "$dir/ref" "$dir/kill") || fail "killed and resumed: $n"
echo "killed after $before of 96 tasks, resumed: $((96 - before)) computed, $n files identical to an uninterrupted run"
