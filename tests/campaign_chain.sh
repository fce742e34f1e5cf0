#!/bin/bash
# Campaign states on radial paths (paper §5, Table 4, Fig. 16): a state with prepare.from continues the path of an
# earlier state from its checkpoint (crushing counters included), its path table starts with its predecessor's rows
# and goes on with the next increment; paths/gsd_<state> and tables/states (the Table-4 table) are written and
# describe themselves (tests/check_outputs.py). On 2 MPI ranks the chains are prepared by different ranks and every
# checkpoint and table has the same bytes as on 1 process; a state removed is prepared again to the same bytes.
# The mpirun part skips (77) without mpirun or an MPI build, after the 1-process checks.
set -eu
bin=$(realpath "$1")
src="$(cd "$(dirname "$0")/.." && pwd)"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_WAIT_POLICY=PASSIVE
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
# Weak grains (the weakest break near 1.1 MPa on this 150-grain specimen: test_util.hpp test_crush_params).
campaign() {
  mkdir -p "$1"
  cat > "$1/c.toml" <<'TOML'
[campaign]
name = "chain_check"
output = "out"
prepare_checkpoint_s = 0
[[state]]
name = "P1"
checkpoint = "P1.h5"
[state.prepare]
grains = 150
seed = 5
eta = 0.5
p_stop = 1.5e6
dp_fraction = 0.1
[[state]]
name = "P2"
checkpoint = "P2.h5"
[state.prepare]
from = "P1"
p_stop = 3e6
[[state]]
name = "Q1"
checkpoint = "Q1.h5"
[state.prepare]
grains = 150
seed = 5
eta = 0.0
p_stop = 1.4e6
dp_fraction = 0.1
[probe]
directions = 1
magnitude = 0.05
ramp_steps = 500
max_hold_steps = 8000
models = ["elastic"]
[crushing]
sigma_lim0 = 5e8
var = 0.35
truncation = 0.0
min_diameter = 0.0
TOML
}
campaign "$dir/one"
"$bin" campaign "$dir/one/c.toml" --threads 1 > "$dir/one.log" 2>&1 || { cat "$dir/one.log"; fail "1-process run"; }
grep -q "state P2: continues the radial path of state P1" "$dir/one.log" || fail "P2 did not continue P1's path"
out=$dir/one/out
for f in P1 P2 Q1; do [ -s "$out/paths/$f.csv" ] && [ -s "$out/paths/gsd_$f.csv" ] || fail "no path table or GSD of $f"; done
/usr/bin/python3 - "$out" <<'PY' || fail "path and state tables"
import sys, pandas as pd
out = sys.argv[1]
p1, p2 = pd.read_csv(out + "/paths/P1.csv"), pd.read_csv(out + "/paths/P2.csv")
n = len(p1)
# P2's table starts with P1's rows (the same numbers: read back from P1's checkpoint at full precision) ...
assert p2.iloc[:n].equals(p1), "P2 does not start with P1's rows"
assert list(p1.stage[:1]) == ["confined"] and p1.stage.iloc[-1] == "hold"
# ... and goes on with the next increment, p rising to its own stop, the crushing counter carried on.
assert p2.increment.iloc[n] == p1.increment.iloc[-1] + 1, p2.increment.tolist()
assert p2.p.iloc[-1] > 0.999 * 3e6 and p1.p.iloc[-1] > 0.999 * 1.5e6
assert (p2.events.diff().dropna() >= 0).all() and p2.events.iloc[n] >= p1.events.iloc[-1]
assert p1.events.iloc[-1] > 0, "no grain broke: the chain does not exercise the crushing state"
s = pd.read_csv(out + "/tables/states.csv")
assert list(s.state_name) == ["P1", "P2", "Q1"], s.state_name.tolist()
for name, stop, eta in (("P1", 1.5e6, 0.5), ("P2", 3e6, 0.5), ("Q1", 1.4e6, 0.0)):
    r = s[s.state_name == name].iloc[0]
    assert abs(r.p / stop - 1) < 1e-3 and abs(r.q_over_p - eta) < 1e-3 and r.eta_path == eta, (name, r.p, r.q_over_p)
    assert abs(r.dsigma - 0.05 * max(r.sx, r.sy, r.sz)) < 1e-6 * r.dsigma  # 5 % of sigma_1
    gens = [c for c in s.columns if c.startswith("particles_gen")]
    assert sum(r[g] for g in gens) == r.particles
assert s[s.state_name == "P2"].events.iloc[0] == p2.events.iloc[-1]
PY
/usr/bin/python3 "$src/tests/check_outputs.py" "$src/docs/outputs.md" "$out/paths" "$out/tables" || fail "tables not self-describing"

# A state removed (checkpoint and tables) is prepared again, from its predecessor's checkpoint, to the same bytes.
cp "$dir/one/P2.h5" "$dir/P2.ref.h5"
rm "$dir/one/P2.h5" "$out"/paths/P2.*
"$bin" campaign "$dir/one/c.toml" --threads 1 > "$dir/again.log" 2>&1 || { cat "$dir/again.log"; fail "rerun"; }
grep -q "prepared state P1" "$dir/again.log" && fail "P1 prepared again"
cmp "$dir/one/P2.h5" "$dir/P2.ref.h5" || fail "P2 prepared again differs"

# Killed (SIGKILL) while preparing, at the first partial checkpoint of a path, and run again: the preparation goes on
# from <checkpoint>.partial.h5 and every checkpoint and table ends with the bytes of the uninterrupted run.
mv "$dir/one" "$dir/ref"
campaign "$dir/one"
"$bin" campaign "$dir/one/c.toml" --threads 1 > "$dir/kill.log" 2>&1 &
pid=$!
for _ in $(seq 2000); do
  ls "$dir"/one/*.partial.h5 > /dev/null 2>&1 && break
  sleep 0.01
done
kill -KILL "$pid" 2> /dev/null || true
wait "$pid" 2> /dev/null || true
ls "$dir"/one/*.partial.h5 > /dev/null 2>&1 || fail "no partial checkpoint before the kill"
[ -e "$dir/one/P2.h5" ] && fail "killed too late: P2 was finished"
"$bin" campaign "$dir/one/c.toml" --threads 1 > "$dir/resumed.log" 2>&1 || { cat "$dir/resumed.log"; fail "resumed run"; }
grep -q "goes on from .*partial.h5 (increment [1-9]" "$dir/resumed.log" || { cat "$dir/resumed.log"; fail "did not go on from the partial checkpoint"; }
ls "$dir"/one/*.partial.h5 > /dev/null 2>&1 && fail "partial checkpoints left after the states were made"
for f in "$dir"/ref/*.h5 "$dir"/ref/out/paths/* "$dir"/ref/out/tables/* "$dir"/ref/out/results/*; do
  cmp -s "$f" "$dir/one/${f#$dir/ref/}" || fail "killed and resumed: differs: ${f#$dir/}"
done
rm -rf "$dir/one"
mv "$dir/ref" "$dir/one"

command -v mpirun >/dev/null || { echo "mpirun not found: skipped"; exit 77; }
ldd "$bin" | grep -q libmpi || { echo "$bin built without MPI: skipped"; exit 77; }
# The same folder (checkpoints record the campaign file's path), the 1-process results kept aside.
mv "$dir/one" "$dir/ref"
campaign "$dir/one"
mpirun -np 2 --oversubscribe "$bin" campaign "$dir/one/c.toml" --threads 1 > "$dir/two.log" 2>&1 || { cat "$dir/two.log"; fail "2-rank run"; }
grep -q "rank 0\] prepared state P2" "$dir/two.log" && grep -q "rank 1\] prepared state Q1" "$dir/two.log" || { cat "$dir/two.log"; fail "chains not split over the ranks"; }
n=0
for f in "$dir"/ref/*.h5 "$dir"/ref/out/paths/* "$dir"/ref/out/tables/* "$dir"/ref/out/results/*; do
  g=$dir/one/${f#$dir/ref/}
  cmp -s "$f" "$g" || fail "differs on 2 ranks: ${f#$dir/}"
  n=$((n + 1))
done
echo "campaign_chain: $n files identical on 1 process and 2 ranks"
