#!/usr/bin/env bash
# Outputs of real jobs (issue 16): the tiny crushing run of tests/golden/crushing.toml with an [output] section
# writes log.crushprobe (banner, stage lines, summary) and frame series of its path that meshio (ParaView's
# format) and the LAMMPS dump reader take; the results are the same as without [output] (compared by the golden
# test on the same job). A tiny crushing envelope at a point of its oedometric path (tests/golden/probe.toml with
# 2 directions) with output.probe_frames writes every probe's particle and contact series, read back with meshio.
# Every table and HDF5 file of both folders describes itself (tests/check_outputs.py: every column in
# docs/outputs.md with its type and unit, units and descriptions on every dataset), and the envelope's initial
# state is its point's checkpoint (point_A.h5, no initial.h5 copy). Usage: cli_outputs.sh CRUSHPROBE
set -euo pipefail
EXE="$1"
SRC="$(cd "$(dirname "$0")/.." && pwd)"
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
{ cat "$SRC/tests/golden/crushing.toml"; printf '\n[output]\nparticle_interval = 2000\ncontact_interval = 4000\n'; } > "$T/job.toml"
"$EXE" run "$T/job.toml" -o "$T/out" > "$T/stdout.txt" 2> "$T/stderr.txt" || fail "run failed: $(tail -3 "$T/stderr.txt")"
L="$T/out/log.crushprobe"
[ -s "$L" ] || fail "no log.crushprobe"
grep -q '^\[info\] crushprobe .* on ' "$L" || fail "no banner in the log"
grep -q '^\[info\] command: crushprobe run ' "$L" || fail "no command line in the log"
grep -q '^\[oedometer\] step' "$L" || fail "no stage progress lines in the log"
grep -q 'point A (45.0 MPa)' "$L" || fail "the point's line is not in the log"
grep -q 'wrote .*frames' "$L" || fail "the frames summary (stdout) is not in the log"
grep -q 'wrote .*frames' "$T/stdout.txt" || fail "the terminal lost its stdout"
/usr/bin/python3 - "$T/out/frames" <<'PY' || fail "frame series unreadable"
import os, sys, xml.etree.ElementTree as ET
import meshio
d = sys.argv[1]
def files(name):
    return [x.get("file") for x in ET.parse(os.path.join(d, name)).getroot().iter("DataSet")]
p, c = files("path_particles.pvd"), files("path_contacts.pvd")
dumps = open(os.path.join(d, "path.dump")).read().count("ITEM: TIMESTEP")
assert len(p) >= 3 and len(c) >= 2 and dumps == len(p), (len(p), len(c), dumps)
n = [len(meshio.read(os.path.join(d, f)).points) for f in p]
assert n[-1] > n[0], n  # grains broke on the path: the frames follow the growing particle set
assert all(len(meshio.read(os.path.join(d, f)).cells[0].data) > 0 for f in c)
assert len(meshio.read(os.path.join(d, "path_events.vtu")).points) > 0
print(f"frames ok: {len(p)} particle frames ({n[0]} -> {n[-1]} grains), {len(c)} contact frames, {dumps} dump frames")
PY

# The envelope with probe frames.
{ sed 's/^directions = 4/directions = 2/' "$SRC/tests/golden/probe.toml"
  printf '\n[output]\nparticle_interval = 3000\ncontact_interval = 3000\nprobe_frames = true\n'; } > "$T/env.toml"
grep -q '^directions = 2' "$T/env.toml" || fail "job edit"
"$EXE" run "$T/env.toml" -o "$T/env" > "$T/env.out" 2> "$T/env.err" || fail "envelope run failed: $(tail -3 "$T/env.err")"
[ -e "$T/env/point_A.h5" ] || fail "no point_A.h5"
[ ! -e "$T/env/initial.h5" ] || fail "initial.h5 written beside point_A.h5 (a copy of the same state)"
grep -q "the probes' initial state is $T/env/point_A.h5" "$T/env.out" || fail "the summary does not name the initial state"
/usr/bin/python3 - "$T/env/frames" <<'PY' || fail "probe frame series unreadable"
import glob, os, sys, xml.etree.ElementTree as ET
import meshio
import numpy as np
d = sys.argv[1]
def files(pvd):
    return [x.get("file") for x in ET.parse(pvd).getroot().iter("DataSet")]
def dump_counts(path):
    lines = open(path).read().split("\n")
    return [int(lines[k + 1]) for k, s in enumerate(lines) if s.startswith("ITEM: NUMBER OF")]
probes = sorted(glob.glob(os.path.join(d, "probe_*_contacts.pvd")))
tags = {os.path.basename(p)[: -len("_contacts.pvd")] for p in probes}
# 2 directions + DC, each in the three models
assert len(probes) == 9 and all(t.rsplit("_", 1)[1] in ("reference", "noncrushable", "elastic") for t in tags), sorted(tags)
frames = 0
for stem in sorted(tags):
    c = files(os.path.join(d, stem + "_contacts.pvd"))
    n = dump_counts(os.path.join(d, stem + "_contacts.dump"))
    assert len(c) >= 1 and len(c) == len(n), (stem, len(c), len(n))
    for f, k in zip(c, n):
        m = meshio.read(os.path.join(d, f))
        lines = [b for b in m.cells if b.type == "line"]
        assert len(lines) == 1 and len(lines[0].data) == k and k > 0, (f, k)
        assert np.all(np.asarray(m.cell_data["fn"][0]) > 0), f
    p = files(os.path.join(d, stem + "_particles.pvd"))
    assert len(p) >= 2 and len(p) == len(dump_counts(os.path.join(d, stem + ".dump"))), stem  # start, ..., end
    assert len(meshio.read(os.path.join(d, p[-1])).points) > 0
    frames += len(c)
print(f"probe frames ok: {len(tags)} probes, {frames} contact frames read with meshio")
PY
# The split test (issue 11) on the envelope's point: deleting a grain never overloads another (forces only go
# away); the tables describe themselves and draw; a bad pattern or inset is refused naming the option (exit 2).
"$EXE" proximity "$T/env/point_A.h5" -o "$T/env/prox" --split-test 14,57:0.01,delete --grains 4 --hold-steps 20 > "$T/prox.out" 2>&1 \
  || fail "proximity --split-test failed: $(tail -3 "$T/prox.out")"
grep -q '^split 57:0.01: .* within a 20-step hold' "$T/prox.out" || fail "no split-test summary line"
/usr/bin/python3 - "$T/env/prox_split_test.csv" <<'PY' || fail "split-test table"
import sys
import pandas as pd
d = pd.read_csv(sys.argv[1], comment="#")
assert sorted(d["pattern"].unique()) == [0, 1, 2] and len(d) == 12, d
dl = d[d["pattern"] == 2]
assert (dl["others_failing"] == 0).all() and (dl["fragments"] == 0).all(), dl
assert (d["others_failing_window"] >= d["others_failing"]).all()
print("split test ok:", d.groupby("pattern")["others_failing"].mean().to_dict())
PY
/usr/bin/python3 "$SRC/paper_figures/plot_split_test.py" "$T/env/prox_split_test.csv" "$T/split.png" --hold "$T/env/prox_split_test.csv" > /dev/null \
  || fail "plot_split_test.py"
[ -s "$T/split.png" ] || fail "no split-test figure"
for bad in "58" "57:0.5" "57:x"; do
  set +e; "$EXE" proximity "$T/env/point_A.h5" -o "$T/env/bad" --split-test "$bad" > "$T/bad.out" 2>&1; rc=$?; set -e
  [ $rc -eq 2 ] || fail "--split-test $bad: exit $rc, expected 2"
  grep -q -- "--split-test" "$T/bad.out" || fail "--split-test $bad: the error does not name the option: $(cat "$T/bad.out")"
  [ ! -e "$T/env/bad.csv" ] || fail "--split-test $bad wrote before refusing"
done
/usr/bin/python3 "$SRC/tests/check_outputs.py" "$SRC/docs/outputs.md" "$T/out" "$T/env" || fail "outputs do not describe themselves"
echo "ok: log, frames, probe frames and self-describing outputs"
