#!/bin/bash
# A campaign run on 2 MPI ranks writes the same result files and tables, byte for byte, as a threaded run
# (task k -> rank k mod 2; every probe single-threaded). The threaded run's tables describe themselves
# (tests/check_outputs.py: columns in docs/outputs.md, units, types). Skips (77) without mpirun or without an MPI
# build, after the threaded run and its check.
set -eu
bin=$1
src="$(cd "$(dirname "$0")/.." && pwd)"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_WAIT_POLICY=PASSIVE
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
for run in threads mpi; do
  mkdir -p "$dir/$run"
  cat > "$dir/$run/c.toml" <<TOML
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
directions = 3
magnitude = 0.05
ramp_steps = 500
max_hold_steps = 8000
models = ["reference", "noncrushable", "elastic"]
[study]
damping = [0.6, 0.7]
TOML
done
"$bin" campaign "$dir/threads/c.toml" --threads 2 > "$dir/threads.log" 2>&1 || { cat "$dir/threads.log"; exit 1; }
/usr/bin/python3 "$src/tests/check_outputs.py" "$src/docs/outputs.md" "$dir/threads/out/tables" || exit 1
command -v mpirun >/dev/null || { echo "mpirun not found: skipped"; exit 77; }
ldd "$bin" | grep -q libmpi || { echo "$bin built without MPI: skipped"; exit 77; }
mpirun -np 2 --oversubscribe "$bin" campaign "$dir/mpi/c.toml" --threads 1 > "$dir/mpi.log" 2>&1 || { cat "$dir/mpi.log"; exit 1; }
n=0
for f in "$dir"/threads/out/results/*.csv "$dir"/threads/out/tables/*.csv; do
  g=${f/\/threads\//\/mpi\/}
  cmp -s "$f" "$g" || { echo "differs: $f $g"; diff "$f" "$g" | head; exit 1; }
  n=$((n + 1))
done
[ "$n" -eq 20 ] || { echo "expected 18 task files + 2 tables, compared $n"; exit 1; }
grep -q "rank 1" "$dir/mpi.log" || { echo "rank 1 did not run tasks"; cat "$dir/mpi.log"; exit 1; }
echo "MPI (2 ranks) and threaded runs agree on $n files"
