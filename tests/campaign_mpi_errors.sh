#!/bin/bash
# Campaign errors on 2 MPI ranks (issue 15): bad input (an unknown key, a TOML syntax error, an unreadable state,
# a bad option) is refused by every rank alike, in exactly one line, exit code 2; a task that fails at run time
# stops both ranks cleanly (no MPI_Abort), and its one line is the only error line. Run with `mpirun -q`: without
# it Open MPI's mpirun adds its own framed report that a process exited non-zero, after the line (checked last:
# the line comes first and no MPI_Abort text follows). Skips (77) without mpirun or without an MPI build.
set -eu
bin=$(realpath "$1")
command -v mpirun >/dev/null || { echo "mpirun not found: skipped"; exit 77; }
ldd "$bin" | grep -q libmpi || { echo "$bin built without MPI: skipped"; exit 77; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_WAIT_POLICY=PASSIVE
dir=$(mktemp -d)
trap '[ -n "${KEEP:-}" ] || rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
cd "$dir"
cat > good.toml <<TOML
[campaign]
name = "e"
output = "out"
[[state]]
name = "S"
checkpoint = "S.h5"
[state.prepare]
grains = 150
seed = 5
[probe]
directions = 2
magnitude = 0.05
ramp_steps = 500
max_hold_steps = 8000
models = ["reference", "elastic"]
TOML
sed 's/^directions = 2/directoins = 2/' good.toml > key.toml
printf '[campaign]\nname = "h"\n[[state]\nname = "A"\n' > syntax.toml
sed 's/checkpoint = "S.h5"/checkpoint = "none.h5"/; /^\[state.prepare\]/,/^seed/d' good.toml > state.toml

# Open MPI's own hwloc says "[hwloc/linux] failed to find sysfs cpu topology directory ..." where /sys is not
# mounted (the chroot of the fresh-machine check): its lines are the MPI library's account of the machine, not
# crushprobe's output, and are dropped before the lines are counted (crushprobe never prints "[hwloc/").
drop_mpi_env() { sed -i '/^\[hwloc\//d' "$1"; }
# one_line NAME RC PATTERN ARGS...: mpirun -q -np 2 crushprobe ARGS prints exactly one line, matching PATTERN, exits RC.
one_line() {
  local name=$1 want=$2 pat=$3 rc=0
  shift 3
  mpirun -q -np 2 --oversubscribe "$bin" "$@" > "$name.out" 2>&1 || rc=$?
  drop_mpi_env "$name.out"
  [ "$rc" -eq "$want" ] || { cat "$name.out"; fail "$name: exit $rc, expected $want"; }
  [ "$(wc -l < "$name.out")" -eq 1 ] || { cat "$name.out"; fail "$name: $(wc -l < "$name.out") lines, expected 1"; }
  grep -Eq "$pat" "$name.out" || { cat "$name.out"; fail "$name: '$(cat "$name.out")' does not match '$pat'"; }
  echo "$name: $(cat "$name.out")"
}
one_line key 2 "^crushprobe: error: key.toml: line 11: key 'probe.directoins': unknown key" campaign key.toml
one_line syntax 2 "^crushprobe: error: syntax.toml: line 3: " campaign syntax.toml
one_line state 2 "^crushprobe: error: state.toml: line 6: key 'state\[0\].checkpoint': .*none.h5: cannot read checkpoint" campaign state.toml
one_line option 2 "^crushprobe: error: --threads: must be >= 1 \(got 0\)" campaign good.toml --threads 0
one_line schedule 2 "^crushprobe: error: --schedule: must be dynamic or static \(got 'random'\)" campaign good.toml --schedule random
[ ! -e out ] || fail "a refused campaign wrote $(ls out)"

# A task that cannot write its result (its file's path is a folder): both ranks stop, one error line, exit 2
# (an unwritable output is bad input); the ranks' own accounts are printed before it.
mkdir -p out/results/S__base__a01__ref.csv
rc=0
mpirun -q -np 2 --oversubscribe "$bin" campaign good.toml --threads 1 > task.out 2>&1 || rc=$?
drop_mpi_env task.out
[ "$rc" -eq 2 ] || { cat task.out; fail "failed task: exit $rc, expected 2"; }
[ "$(grep -c '^crushprobe:' task.out)" -eq 1 ] || { cat task.out; fail "failed task: not one error line"; }
tail -1 task.out | grep -q "^crushprobe: error: good.toml: task S/base/a01/ref: .*cannot write task result" || { cat task.out; fail "failed task: last line"; }
for r in 0 1; do grep -q "^\[campaign rank $r\]" task.out || { cat task.out; fail "rank $r did not stop cleanly"; }; done
echo "failed task: $(tail -1 task.out)"

# Without -q: the line comes first; what follows is mpirun's report, never an MPI_Abort.
rc=0
mpirun -np 2 --oversubscribe "$bin" campaign key.toml > plain.out 2>&1 || rc=$?
drop_mpi_env plain.out
[ "$rc" -eq 2 ] || fail "without -q: exit $rc"
head -1 plain.out | grep -q "^crushprobe: error: key.toml: line 11" || { cat plain.out; fail "without -q: first line"; }
[ "$(grep -c '^crushprobe:' plain.out)" -eq 1 ] || { cat plain.out; fail "without -q: more than one error line"; }
! grep -qi "MPI_ABORT" plain.out || { cat plain.out; fail "without -q: MPI_Abort"; }
echo "bad input on 2 ranks: one line each, exit 2; a failed task stops both ranks"
