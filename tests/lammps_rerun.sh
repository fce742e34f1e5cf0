#!/usr/bin/env bash
# A job's LAMMPS dump checked with LAMMPS itself (issue 16): a tiny oedometric job (no crushing, so the grains and
# their radii stay those of the first frame) writes particle frames every 49 steps and contact frames every 50 as
# LAMMPS dumps; Debian's lmp reads the specimen from a data file made of the first frame and `rerun`s the particle
# dump, counting per frame the atoms, the box and the grain pairs in contact (compute contact/atom: centres closer
# than the sum of the radii). Crushprobe's own count for those positions is its contact frame of the next step:
# a step evaluates the forces on the positions the previous step's advance left, which the particle frame of that
# step holds. Each particle frame at step s with a contact frame at s + 1 (s = 49 + 2450 k: 3 of the ~7400 steps of the path) must give the same
# number of pairs, exactly; every frame the same step, atom count and box. Skips (77) without lmp.
# Usage: lammps_rerun.sh CRUSHPROBE
set -euo pipefail
EXE="$1"
command -v lmp > /dev/null || { echo "lmp (Debian lammps) not installed: skipped"; exit 77; }
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cat > "$T/job.toml" <<'TOML'
[job]
kind = "oedometer"
threads = 2
[specimen]
preset = "tiny"
[oedometer]
points = [2e6]
[output]
particle_interval = 49
contact_interval = 50
vtu = false
TOML
"$EXE" run "$T/job.toml" -o "$T/out" > "$T/run.out" 2> "$T/run.err" || fail "run failed: $(tail -3 "$T/run.err")"
[ -s "$T/out/frames/path.dump" ] && [ -s "$T/out/frames/path_contacts.dump" ] || fail "no LAMMPS dumps"
/usr/bin/python3 - "$T" <<'PY' || fail "LAMMPS rerun disagrees with crushprobe"
import os, re, subprocess, sys
t = sys.argv[1]
d = os.path.join(t, "out", "frames")

def frames(path):
    """[(step, box (6), columns, rows)] of a LAMMPS text dump."""
    lines = open(path).read().split("\n")
    out, k = [], 0
    while k < len(lines):
        if lines[k] != "ITEM: TIMESTEP":
            k += 1
            continue
        step, n = int(lines[k + 1]), int(lines[k + 3])
        box = [float(v) for a in range(3) for v in lines[k + 5 + a].split()[:2]]
        cols = lines[k + 8].split()[2:]
        rows = [lines[k + 9 + r].split() for r in range(n)]
        out.append((step, box, cols, rows))
        k += 9 + n
    return out

pf, cf = frames(os.path.join(d, "path.dump")), frames(os.path.join(d, "path_contacts.dump"))
pairs_at = {step: len(rows) for step, _, _, rows in cf}
step0, box0, cols, rows0 = pf[0]
ci = {c: cols.index(c) for c in ("id", "type", "radius", "x", "y", "z")}
radius = {r[ci["id"]]: r[ci["radius"]] for r in rows0}
for step, _, c, rows in pf:  # no crushing: the same grains and radii (as text: bit for bit) in every frame
    assert c == cols and {r[ci["id"]]: r[ci["radius"]] for r in rows} == radius, step
with open(os.path.join(t, "start.data"), "w") as f:
    f.write(f"crushprobe frame at step {step0}\n\n{len(rows0)} atoms\n1 atom types\n")
    for a, n in enumerate("xyz"):
        f.write(f"{box0[2 * a]} {box0[2 * a + 1]} {n}lo {n}hi\n")
    f.write("\nAtoms # sphere\n\n")
    for r in rows0:  # id type diameter density x y z (the density plays no part in a rerun)
        f.write(f"{r[ci['id']]} 1 {2 * float(r[ci['radius']])!r} 2650 {r[ci['x']]} {r[ci['y']]} {r[ci['z']]}\n")
rmax = max(float(v) for v in radius.values())
with open(os.path.join(t, "in.rerun"), "w") as f:
    f.write("units si\natom_style sphere\natom_modify map array\nboundary f f f\ncomm_modify vel yes\nread_data start.data\n"
            f"pair_style zero {2.5 * rmax!r}\npair_coeff * *\nneighbor {0.1 * rmax!r} bin\n"
            "compute c all contact/atom\ncompute n all reduce sum c_c\n"
            "thermo_style custom step atoms c_n xlo xhi ylo yhi zlo zhi\nthermo_modify format float %.17g\nthermo 1\n"
            "rerun " + os.path.join(d, "path.dump") + " dump x y z box yes\n")
subprocess.run(["lmp", "-in", "in.rerun", "-log", "lmp.log", "-screen", "none"], cwd=t, check=True)
row = re.compile(r"^\s*(\d+)\s+(\d+)\s+(\S+)" + r"\s+(\S+)" * 6 + r"\s*$")
got = [m.groups() for m in map(row.match, open(os.path.join(t, "lmp.log"))) if m]
assert len(got) == len(pf), (len(got), len(pf))
compared = 0
for (step, box, _, rows), g in zip(pf, got):
    assert int(g[0]) == step and int(g[1]) == len(rows), (g, step, len(rows))
    # the box as dumped (%.17g both ways: exact)
    assert [float(v) for v in g[3:]] == box, (step, g[3:], box)
    n2 = float(g[2])
    assert n2 == int(n2) and int(n2) % 2 == 0, (step, n2)  # every pair counted from both sides
    if step + 1 in pairs_at:
        assert int(n2) // 2 == pairs_at[step + 1], (step, int(n2) // 2, pairs_at[step + 1])
        compared += 1
assert compared >= 2, f"only {compared} particle frames with a contact frame one step later"
print(f"lammps rerun ok: {len(pf)} frames of {len(rows0)} grains (steps, atoms, boxes), pair counts of {compared} frames "
      f"equal to crushprobe's ({', '.join(str(pairs_at[s + 1]) for s, _, _, _ in pf if s + 1 in pairs_at)})")
PY
echo "ok: LAMMPS rerun of the job's dump"
