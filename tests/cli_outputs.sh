#!/usr/bin/env bash
# Outputs of a real job (issue 16): the tiny crushing run of tests/golden/crushing.toml with an [output] section
# writes log.crushprobe (banner, stage lines, summary) and frame series of its path that meshio (ParaView's
# format) and the LAMMPS dump reader take; the results are the same as without [output] (compared by the golden
# test on the same job). Usage: cli_outputs.sh CRUSHPROBE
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
echo "ok: log and frames"
