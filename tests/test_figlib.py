#!/usr/bin/python3
"""paper_figures/figlib.py checks: the truncated-cosine fit recovers a known y = max(0, A cos(a - a0) + B) with
noise, with B < 0 (a plain cosine, which the old active set gave for any norm data, has B > 0)."""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "paper_figures"))
import figlib

rng = np.random.default_rng(7)
alpha = np.append(np.arange(16) * 22.5, 125.26)
A, a0, B = 9e-6, 105.0, -3e-6
y = figlib.truncated_cosine(alpha, A, a0, B) + rng.normal(0, 0.02 * A, alpha.size)
y = np.abs(y)  # norms are never negative
fit = figlib.fit_truncated_cosine(alpha, y)
assert fit is not None, "no fit"
fA, fa0, fB = fit
# Tolerances, statistical: over 200 seeds this noise (2 % of A, folded positive) gives sd 4.8 % on A, 12 % on B and
# 0.88 deg on a0; the bounds are 4 sd. B < 0 is the point: a plain cosine through positive data has B > 0.
assert abs(fA / A - 1) < 0.2, fit
assert abs((fa0 - a0 + 180) % 360 - 180) < 3.5, fit
assert fB < 0 and abs(fB / B - 1) < 0.5, fit
print(f"ok: truncated cosine fit A {fA:.3e} (true {A:.1e}), a0 {fa0:.1f} ({a0}), B {fB:.3e} ({B:.1e})")

# Oedometric points (plot_oedometer.point_rows): a point is marked at the end of its hold; a path that stopped
# short of a target (the 57-ball avalanche at 98 % of A) gets no point there.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "paper_figures"))
import plot_oedometer
ramp = np.linspace(1.0, 31.5, 50)
path = np.concatenate([ramp, np.full(5, 31.5), np.linspace(33.0, 50.0, 30), np.full(4, 50.0)])
rows = plot_oedometer.point_rows(path, [31.5, 50.0])
assert rows == [54, 88], rows
short = np.concatenate([np.linspace(1.0, 30.9, 60), np.linspace(30.9, 30.4, 10)])
assert plot_oedometer.point_rows(short, [31.5, 50.0]) == [], plot_oedometer.point_rows(short, [31.5, 50.0])
print("ok: oedometric points marked at the end of their holds, none on a path that stopped short")

# A campaign table with a faulted probe (faulted_ref = 1, NaN strains): draw_envelopes names it in the legend by its
# stress direction, does not count it among the drawn flagged probes, and draws the rest.
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
names = ["alpha_sigma_deg", "de_r_ref", "de_z_ref", "equilibrated_ref", "overshoot_ref", "faulted_ref", "de_r_e", "de_z_e"]
d = np.zeros(3, dtype=[(n, float) for n in names])
d["alpha_sigma_deg"] = [0, 120, 240]
d["de_r_ref"], d["de_z_ref"] = [1e-4, np.nan, -1e-4], [0, np.nan, 2e-4]
d["de_r_e"], d["de_z_e"] = [1e-4, 5e-5, -1e-4], [0, 1e-4, 2e-4]
d["equilibrated_ref"] = [1, 0, 0]
d["faulted_ref"] = [0, 1, 0]
assert list(figlib.faulted_rows(d)) == [False, True, False]
fig, ax = plt.subplots()
figlib.draw_envelopes(ax, d, legend=False)
labels = [l.get_label() for l in ax.get_lines()]
assert "faulted probe (1): alpha = 120 deg" in labels, labels
assert "flagged probe (1)" in labels, labels  # the 240-deg probe, not equilibrated; the faulted one is not drawn
print("ok: a faulted probe is named in the legend, the flagged ones drawn")

# Axis labels: strains of order 1e-2 (a probe cut at 1 % strain) get the power in the label, not "0.0075" ticks.
fig, ax = plt.subplots()
ax.set_xlim(-0.0105, 0.0105)
ax.set_ylim(-0.5, 0.5)
figlib.power_label(ax, "x", "de")
figlib.power_label(ax, "y", "q")
assert ax.get_xlabel() == "de [×10$^{-2}$]", ax.get_xlabel()
assert ax.get_ylabel() == "q", ax.get_ylabel()  # values of order 0.1-1: plain ticks
print("ok: power of ten in the axis label from 1e-2 down")
