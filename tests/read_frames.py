#!/usr/bin/python3
"""Reads the frame series that tests/test_frames.cpp wrote (solver/io/frames.hpp) with meshio, as ParaView would.
Usage: read_frames.py DIR STEM N_PARTICLE_FRAMES N_CONTACT_FRAMES N_EVENTS"""
import os
import sys
import xml.etree.ElementTree as ET

import meshio
import numpy as np

d, stem, npf, ncf, nev = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])


def series(name):
    root = ET.parse(os.path.join(d, f"{stem}_{name}.pvd")).getroot()
    ds = list(root.iter("DataSet"))
    t = [float(x.get("timestep")) for x in ds]
    assert t == sorted(t), t
    return [x.get("file") for x in ds]


def dump_counts(path):
    """NUMBER OF ATOMS per frame of a LAMMPS text dump."""
    lines = open(path).read().split("\n")
    return [int(lines[k + 1]) for k, s in enumerate(lines) if s.startswith("ITEM: NUMBER OF")]


pf = series("particles")
assert len(pf) == npf, (len(pf), npf)
counts = dump_counts(os.path.join(d, f"{stem}.dump"))
assert len(counts) == npf, (len(counts), npf)
for f, n in zip(pf, counts):
    m = meshio.read(os.path.join(d, f))
    assert m.points.shape == (n, 3), (f, m.points.shape, n)
    assert np.all(np.asarray(m.point_data["radius"]) > 0)
cf = series("contacts")
assert len(cf) == ncf, (len(cf), ncf)
ccounts = dump_counts(os.path.join(d, f"{stem}_contacts.dump"))
assert len(ccounts) == ncf
for f, n in zip(cf, ccounts):
    m = meshio.read(os.path.join(d, f))
    lines = [b for b in m.cells if b.type == "line"]
    assert len(lines) == 1 and len(lines[0].data) == n, (f, n)
    assert np.all(np.asarray(m.cell_data["fn"][0]) > 0), f
wf = series("walls")
assert len(wf) == npf
for f in wf:
    assert sum(len(b.data) for b in meshio.read(os.path.join(d, f)).cells if b.type == "quad") == 6
e = meshio.read(os.path.join(d, f"{stem}_events.vtu"))
assert e.points.shape == (nev, 3), (e.points.shape, nev)
print(f"read_frames: ok ({npf} particle frames, {ncf} contact frames, {nev} events)")
