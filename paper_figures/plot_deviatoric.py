#!/usr/bin/python3
"""Deviatoric-plane envelope (issue 17, beyond the paper's Rendulic-plane Figs 6-7): true-triaxial stress probes at
fixed p in the deviatoric plane (a), the strain response envelopes of the total, elastic, plastic-uncrushable and
plastic-crushing increments projected on that plane with the flow direction of each mechanism as an arrow (b), their
deviatoric magnitude (c) and volumetric part (d) against the probe's Lode angle theta.
The plane is drawn as seen down the hydrostatic axis, axial (z) compression up: theta = 0 (the triaxial-compression
direction at fixed p, Rendulic alpha 125.26 deg) points up, x compression (theta 120) lower left, y compression
(theta 240) lower right (probes/deviatoric.hpp: e1 = (-1,-1,2)/sqrt(6), e2 = (1,-1,0)/sqrt(2)).
Reads crushprobe's envelope.csv of a job with envelope.plane = "deviatoric" (columns theta_sigma_deg, dsigma_x/y/z,
de_d1_<m>, de_d2_<m>, de_dev_<m>, de_vol_<m> for m = ref, ep, e, pu, pc), or a table tables/<state>__<study>.csv of a
campaign with probe.plane = "deviatoric" (the same columns), and, when present beside it or given,
envelope_summary.csv (fit_A, fit_alpha0_deg, fit_B, flow_direction_deg, flow_vol_ratio by component: 0 total,
1 elastic, 2 plastic uncrushable, 3 plastic crushing); without it the flows are computed here as crushprobe does
(magnitude-weighted mean of the probes above 10 % of the largest).
Usage: /usr/bin/python3 plot_deviatoric.py envelope.csv deviatoric.png [envelope_summary.csv]"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import figlib

E1 = np.array([-1.0, -1.0, 2.0]) / math.sqrt(6.0)
E2 = np.array([1.0, -1.0, 0.0]) / math.sqrt(2.0)
SIGNIFICANT = 0.10  # of the component's largest magnitude: the probes of a flow direction (probes/envelope.cpp)
# (tag, label, summary component, style)
COMPONENTS = (("ref", "total", 0, dict(color="tab:red", marker="s", ls="-")),
              ("e", "elastic", 1, dict(color="k", marker="o", ls="-")),
              ("pu", "plastic uncrushable", 2, dict(color="tab:cyan", marker="d", ls="-")),
              ("pc", "plastic crushing", 3, dict(color="tab:orange", marker="v", ls="-")))


def screen(d1, d2):
    """Plot coordinates of deviatoric coordinates: theta = 0 up, theta growing counter-clockwise."""
    return -np.asarray(d2, float), np.asarray(d1, float)


def summary_row(summary, comp):
    if summary is None or not figlib.has(summary, "component"):
        return None
    r = summary[summary["component"] == comp]
    return r[0] if len(r) == 1 else None


def flow_of(d, tag, summary, comp):
    """(direction deg, volumetric ratio) of a component: the summary's, else computed as crushprobe's summary."""
    row = summary_row(summary, comp)
    if row is not None and "flow_direction_deg" in row.dtype.names and "flow_probes_used" in row.dtype.names \
            and row["flow_probes_used"] > 0:
        vr = float(row["flow_vol_ratio"]) if "flow_vol_ratio" in row.dtype.names else np.nan
        return float(row["flow_direction_deg"]), vr
    d1, d2, vol = d["de_d1_" + tag], d["de_d2_" + tag], d["de_vol_" + tag]
    m = np.hypot(d1, d2)
    ok = np.isfinite(m)
    if not ok.any() or np.nanmax(m) <= 0:
        return np.nan, np.nan
    used = ok & (m >= SIGNIFICANT * np.nanmax(m))
    return float(figlib.angle_deg(d2[used].sum(), d1[used].sum())), float(vol[used].sum() / m[used].sum())


def square(ax, extra=()):
    vals = [np.abs(np.asarray(line.get_xdata(), float)) for line in ax.get_lines()]
    vals += [np.abs(np.asarray(line.get_ydata(), float)) for line in ax.get_lines()]
    v = np.concatenate(vals + [np.abs(np.asarray(extra, float))]) if vals else np.abs(np.asarray(extra, float))
    v = v[np.isfinite(v)]
    lim = 1.15 * max(1e-30, v.max() if v.size else 1.0)
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    return lim


def principal_axes(ax, lim, names=("z", "x", "y")):
    """The projections of the principal axes (compression) at theta 0, 120, 240 and their extensions."""
    for th, n in zip((0.0, 120.0, 240.0), names):
        x, y = screen(lim * math.cos(math.radians(th)), lim * math.sin(math.radians(th)))
        ax.plot([-x, x], [-y, y], color="grey", lw=0.5, zorder=0)
        # beside the axis (8 deg on), off the probes drawn along it
        lx, ly = screen(0.9 * lim * math.cos(math.radians(th + 8)), 0.9 * lim * math.sin(math.radians(th + 8)))
        ax.text(lx, ly, n, color="grey", fontsize=8, ha="right" if lx < 0 else "left", va="center")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("envelope")
    ap.add_argument("png")
    ap.add_argument("summary", nargs="?", help="default: envelope_summary.csv beside the envelope table")
    a = ap.parse_args()
    d, attrs = figlib.read_table(a.envelope)
    if not figlib.has(d, "theta_sigma_deg", "de_d1_ref", "de_d2_ref"):
        sys.exit(f"{a.envelope}: not a deviatoric-plane envelope (no theta_sigma_deg, de_d1_ref, ...): "
                 "run the job with envelope.plane = \"deviatoric\"")
    spath = a.summary or os.path.join(os.path.dirname(os.path.abspath(a.envelope)), "envelope_summary.csv")
    summary = figlib.read_table(spath)[0] if os.path.exists(spath) else None
    order = np.argsort(d["theta_sigma_deg"])
    d = d[order]
    theta = d["theta_sigma_deg"]
    comps = [c for c in COMPONENTS if figlib.has(d, "de_d1_" + c[0], "de_d2_" + c[0], "de_vol_" + c[0])]
    bad = figlib.flagged_rows(d)
    fig, ax = plt.subplots(2, 2, figsize=(11, 10.5))

    # a) the probes: stress increments in the deviatoric plane
    aa = ax[0, 0]
    ds = np.column_stack([d["dsigma_x"], d["dsigma_y"], d["dsigma_z"]]) if figlib.has(d, "dsigma_x", "dsigma_y", "dsigma_z") \
        else np.column_stack([np.cos(np.radians(theta))[:, None] * E1 + np.sin(np.radians(theta))[:, None] * E2])
    sx, sy = screen(ds @ E1, ds @ E2)
    lim = 1.25 * np.nanmax(np.hypot(sx, sy))
    for x, y, t, b in zip(sx, sy, theta, bad):
        aa.annotate("", xy=(x, y), xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="tab:red" if b else "tab:green", lw=1))
        aa.text(1.1 * x, 1.1 * y, f"{t:.0f}°", fontsize=7, ha="center", va="center")
    if not bad.all():
        aa.plot([], [], color="tab:green", label="probe Δσ (fixed p)")
    if bad.any():
        aa.plot([], [], color="tab:red", label=f"flagged probe ({bad.sum()})")
    aa.set_xlim(-lim, lim)
    aa.set_ylim(-lim, lim)
    aa.set_aspect("equal")
    principal_axes(aa, lim, (r"$\sigma_z$ (θ=0: TC)", r"$\sigma_x$ (120°)", r"$\sigma_y$ (240°)"))
    figlib.power_label(aa, "x", r"$-\Delta\sigma\cdot e_2$ [Pa]")
    figlib.power_label(aa, "y", r"$\Delta\sigma\cdot e_1$ [Pa]")
    aa.set_title(f"a) {len(d)} stress probes in the deviatoric plane", fontsize=9, loc="left")
    figlib.legend_below(aa)

    # b) strain envelopes (projections) per component, with the flow arrow of each mechanism
    ab = ax[0, 1]
    flows = {}
    for tag, label, comp, style in comps:
        x, y = screen(d["de_d1_" + tag], d["de_d2_" + tag])
        closed = tag in ("ref", "e")
        ab.plot(np.append(x, x[:1]) if closed else x, np.append(y, y[:1]) if closed else y, ms=3, lw=1 if closed else 0,
                label=label, **style)
        if tag in ("pu", "pc", "ref"):
            flows[tag] = flow_of(d, tag, summary, comp)
    lim = square(ab)
    principal_axes(ab, lim, (r"$\varepsilon_z$", r"$\varepsilon_x$", r"$\varepsilon_y$"))
    for tag, label, comp, style in comps:
        if tag not in ("pu", "pc"):
            continue
        fd, vr = flows[tag]
        if not np.isfinite(fd):
            continue
        m = np.nanmax(d["de_dev_" + tag]) if figlib.has(d, "de_dev_" + tag) else np.nanmax(np.hypot(d["de_d1_" + tag], d["de_d2_" + tag]))
        x, y = screen(m * math.cos(math.radians(fd)), m * math.sin(math.radians(fd)))
        ab.annotate("", xy=(x, y), xytext=(0, 0), arrowprops=dict(arrowstyle="-|>", color=style["color"], lw=2.2))
        ab.plot([], [], color=style["color"], lw=2.2,
                label=f"flow {label}: θ={fd:.0f}°" + (f", Δε_v/|Δε_dev|={vr:.2f}" if np.isfinite(vr) else ""))
    figlib.power_label(ab, "x", r"$-\Delta\varepsilon\cdot e_2$")
    figlib.power_label(ab, "y", r"$\Delta\varepsilon\cdot e_1$")
    ab.set_title("b) strain increments projected on the deviatoric plane", fontsize=9, loc="left")
    figlib.legend_below(ab)

    # c) deviatoric magnitude and d) volumetric part against theta
    grid = np.linspace(0, 360, 361)
    ac, ad = ax[1, 0], ax[1, 1]
    for tag, label, comp, style in comps:
        m = np.hypot(d["de_d1_" + tag], d["de_d2_" + tag])
        ac.plot(theta, m, ms=4, lw=0, label=label, color=style["color"], marker=style["marker"])
        row = summary_row(summary, comp)
        if row is not None and figlib.has(summary, "fit_A", "fit_alpha0_deg", "fit_B") and np.isfinite(row["fit_A"]) \
                and (row["fit_A"] != 0 or row["fit_B"] != 0):
            ac.plot(grid, figlib.truncated_cosine(grid, row["fit_A"], row["fit_alpha0_deg"], row["fit_B"]), lw=0.8,
                    color=style["color"])
        ad.plot(theta, d["de_vol_" + tag], ms=4, lw=0.8, label=label, color=style["color"], marker=style["marker"])
        if bad.any():
            ac.plot(theta[bad], m[bad], "o", ms=8, mfc="none", mec="tab:red")
    for axis, name in ((ac, r"$|\Delta\varepsilon_{dev}|$ (lines: truncated-cosine fits)"), (ad, r"$\Delta\varepsilon_v$ (compression +)")):
        axis.set_xlim(0, 360)
        axis.set_xticks(range(0, 361, 60))
        axis.set_xlabel(r"Lode angle of the probe $\theta_{\Delta\sigma}$ [deg] (0: axial compression)")
        for t in (0, 120, 240, 360):
            axis.axvline(t, color="grey", lw=0.4)
        axis.axhline(0, color="grey", lw=0.4)
        figlib.power_label(axis, "y", name)
    ac.set_title("c) deviatoric magnitude", fontsize=9, loc="left")
    ad.set_title("d) volumetric part", fontsize=9, loc="left")
    figlib.legend_below(ac, ncol=4)
    figlib.legend_below(ad, ncol=4)
    meta = {k: attrs[k] for k in ("angle_convention", "crushing", "damping") if attrs.get(k)}
    meta["Source"] = a.envelope
    meta["flagged_probes"] = str(int(bad.sum()))
    meta["directions"] = str(len(d))
    fig.tight_layout()
    figlib.save_png(fig, a.png, meta)
    # The numbers behind the arrows, for the text: one line per mechanism.
    for tag in ("ref", "pu", "pc"):
        if tag in flows:
            print(f"{tag}: flow theta {flows[tag][0]:.1f} deg, volumetric/deviatoric {flows[tag][1]:.3f}")


if __name__ == "__main__":
    main()
