#!/usr/bin/python3
"""Reads the VTU files and the .pvd series that tests/test_io.cpp (Vtu.FilesReadBackWithMeshio) wrote, with meshio
(as ParaView would), and checks what they hold. Usage: read_vtu.py DIR N_PARTICLES N_CONTACTS SIGMA_Z"""
import os
import sys
import xml.etree.ElementTree as ET

import meshio
import numpy as np



def flat(a):
    """meshio reads a one-component VTK array as shape (n, 1)."""
    a = np.asarray(a)
    return a[:, 0] if a.ndim == 2 and a.shape[1] == 1 else a


d, n, nc, sz = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
p = meshio.read(os.path.join(d, "particles_0.vtu"))
assert p.points.shape == (n, 3), p.points.shape
assert sum(len(c.data) for c in p.cells) == n
for k in ("id", "radius", "generation", "velocity", "spin", "force", "strength", "strength_ratio"):
    assert k in p.point_data, k
assert len(np.unique(flat(p.point_data["id"]))) == n
assert np.all(np.diff(flat(p.point_data["id"])) > 0), "grains not in id order"
assert np.all(p.point_data["radius"] > 0)
assert p.point_data["velocity"].shape == (n, 3)
assert np.allclose(flat(p.point_data["strength_ratio"]), 0.01 * np.arange(n), rtol=1e-15), p.point_data["strength_ratio"][:4]
c = meshio.read(os.path.join(d, "contacts_0.vtu"))
lines = [b for b in c.cells if b.type == "line"]
assert len(lines) == 1 and len(lines[0].data) == nc, (len(lines), nc)
fn = flat(c.cell_data["fn"][0])
assert np.all(fn > 0) and np.all(flat(c.cell_data["overlap"][0]) > 0)
w = meshio.read(os.path.join(d, "walls_0.vtu"))
quads = [b for b in w.cells if b.type == "quad"]
assert len(quads) == 1 and len(quads[0].data) == 6
stress = flat(w.cell_data["stress"][0])
assert abs(0.5 * (stress[4] + stress[5]) / sz - 1) < 1e-12, (stress, sz)  # round-off: the wall stress of sigma_z
e = meshio.read(os.path.join(d, "events.vtu"))
assert list(flat(e.point_data["order"])) == [1, 2, 3] and list(flat(e.point_data["id"])) == [10, 11, 12]
root = ET.parse(os.path.join(d, "particles.pvd")).getroot()
files = [ds.get("file") for ds in root.iter("DataSet")]
assert files == ["particles_0.vtu", "particles_1.vtu"], files
for f in files:
    assert meshio.read(os.path.join(d, f)).points.shape == (n, 3)
print(f"read_vtu: ok ({n} grains, {nc} contacts, 6 walls, 3 events, 2 frames)")
