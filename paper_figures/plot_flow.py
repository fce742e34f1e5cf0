#!/usr/bin/python3
"""Paper Fig. 7 (and Figs 18-21 for the radial-path states): norm (a-d) and direction (e-h) of the total,
plastic-uncrushable, plastic-crushing and total plastic strain increments vs the stress-probe direction, with
the truncated-cosine fit y = max(0, A cos(alpha - alpha0) + B). Directions are drawn only for probes whose
magnitude exceeds 10 % of the component's largest (the caption's "significant" magnitude).
Reads crushprobe's envelope.csv (columns alpha_sigma_deg, de_r_ref, de_z_ref, de_r_e, de_z_e, de_r_pu, de_z_pu,
de_r_pc, de_z_pc) and, when present beside it or given, envelope_summary.csv (rows by component: 0 total,
1 elastic, 2 plastic_uncrushable, 3 plastic_crushing; columns fit_A, fit_alpha0_deg, fit_B,
flow_direction_deg). The total plastic strain has no summary row: its fit is made here (figlib).
A campaign table (tables/<state>__<study>.csv) works too (no summary: all fits made here).
Usage: /usr/bin/python3 plot_flow.py envelope.csv flow.png [envelope_summary.csv] [--loading-deg A]"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import figlib

SIGNIFICANT = 0.10  # of the component's largest magnitude (paper Fig. 7 caption)


def components(d):
    """[(label, symbol, summary row or None, de_r, de_z)] of the four panels that the table allows."""
    out = []
    if figlib.has(d, "de_r_ref", "de_z_ref"):
        out.append(("total", r"\Delta\varepsilon", 0, d["de_r_ref"], d["de_z_ref"]))
    if figlib.has(d, "de_r_pu", "de_z_pu"):
        out.append(("plastic uncrushable", r"\Delta\varepsilon^{pu}", 2, d["de_r_pu"], d["de_z_pu"]))
    if figlib.has(d, "de_r_pc", "de_z_pc"):
        out.append(("plastic crushing", r"\Delta\varepsilon^{pc}", 3, d["de_r_pc"], d["de_z_pc"]))
    if figlib.has(d, "de_r_pu", "de_z_pu", "de_r_pc", "de_z_pc"):
        out.append(("total plastic", r"\Delta\varepsilon^{p}", None, d["de_r_pu"] + d["de_r_pc"], d["de_z_pu"] + d["de_z_pc"]))
    elif figlib.has(d, "de_r_ref", "de_z_ref", "de_r_e", "de_z_e"):
        out.append(("total plastic", r"\Delta\varepsilon^{p}", None, d["de_r_ref"] - d["de_r_e"], d["de_z_ref"] - d["de_z_e"]))
    return out


def summary_fit(summary, row):
    """(A, alpha0, B, flow_direction) of one summary row, or None when absent or not fitted."""
    if summary is None or row is None or not figlib.has(summary, "component", "fit_A", "fit_alpha0_deg", "fit_B"):
        return None
    r = summary[summary["component"] == row]
    if len(r) != 1:
        return None
    A, a0, B = float(r["fit_A"][0]), float(r["fit_alpha0_deg"][0]), float(r["fit_B"][0])
    flow = float(r["flow_direction_deg"][0]) if figlib.has(summary, "flow_direction_deg") else np.nan
    if not (np.isfinite(A) and np.isfinite(a0) and np.isfinite(B)) or (A == 0 and B == 0):
        return None
    return A, a0, B, flow


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("envelope")
    ap.add_argument("png")
    ap.add_argument("summary", nargs="?", help="default: envelope_summary.csv beside the envelope table")
    ap.add_argument("--loading-deg", type=float, help="direction of the ongoing stress path, drawn as a line")
    a = ap.parse_args()
    d, attrs = figlib.read_table(a.envelope)
    spath = a.summary or os.path.join(os.path.dirname(os.path.abspath(a.envelope)), "envelope_summary.csv")
    summary = figlib.read_table(spath)[0] if os.path.exists(spath) else None
    alpha = d["alpha_sigma_deg"]
    comps = components(d)
    if not comps:
        sys.exit(f"{a.envelope}: no strain-increment columns (de_r_ref, de_r_pu, ...)")
    n = len(comps)
    fig, ax = plt.subplots(n, 2, figsize=(10, 2.3 * n + 0.8), squeeze=False, sharex=True)
    grid = np.linspace(0, 360, 361)
    letters = "abcdefgh"
    for i, (label, sym, row, r, z) in enumerate(comps):
        mag = np.hypot(r, z)
        direction = figlib.angle_deg(z, r)
        am, ad = ax[i, 0], ax[i, 1]
        am.plot(alpha, mag, "ko", ms=4, label="probes")
        bad = figlib.flagged_rows(d)
        if bad.any():
            am.plot(alpha[bad], mag[bad], "o", ms=8, mfc="none", mec="tab:red", label=f"flagged ({bad.sum()})")
        fit = summary_fit(summary, row)
        source = "crushprobe fit"
        if fit is None:
            f = figlib.fit_truncated_cosine(alpha, mag)
            fit = None if f is None else (*f, np.nan)
            source = "fit (figlib)"
        if fit is not None:
            A, a0, B, flow = fit
            am.plot(grid, figlib.truncated_cosine(grid, A, a0, B), "r-", lw=1, label="truncated-cosine fit")
            fit_text = rf"{source}: A={A:.2e}, $\alpha_0$={a0:.0f}°, B={B:.1e}"
        else:
            fit_text = "no fit"
        if not np.any(np.isfinite(mag) & (mag > 0)):  # an all-zero component: say so instead of an arbitrary axis
            am.text(0.5, 0.5, "zero in every probe", transform=am.transAxes, ha="center", va="center", fontsize=8)
            am.set_ylim(0, 1)
        figlib.power_label(am, "y", rf"$\|{sym}\|$")
        am.set_title(f"{letters[i]}) {label}: norm ({fit_text})", fontsize=8, loc="left")
        mx = np.nanmax(mag) if np.any(np.isfinite(mag)) else 0.0
        sig = np.isfinite(mag) & (mag > SIGNIFICANT * mx) if mx > 0 else np.zeros(len(mag), bool)
        ad.plot(alpha[sig], direction[sig], "D", color="tab:blue", ms=4, label=f"direction of probes with |.| > {SIGNIFICANT:.0%} of the largest")
        flow = fit[3] if fit is not None else np.nan
        if not np.isfinite(flow) and sig.any():  # magnitude-weighted mean direction, as crushprobe's summary
            flow = float(figlib.angle_deg(np.sum(z[sig]), np.sum(r[sig])))
        if np.isfinite(flow):
            ad.axhline(flow, color="tab:blue", ls="-.", lw=1, label="mean flow direction")
        for k, (angles, style, name) in enumerate(((figlib.DEVIATORIC_DEG, ":", "purely deviatoric"),
                                                   (figlib.VOLUMETRIC_DEG, "--", "purely volumetric"))):
            for j, v in enumerate(angles):
                ad.axhline(v, color="grey", ls=style, lw=0.8, label=name if j == 0 else None)
        ad.set_ylim(0, 360)
        ad.set_yticks(range(0, 361, 90))
        ad.set_ylabel(rf"$\alpha_{{\Delta\varepsilon}}$ of ${sym}$ [deg]")
        ft = f"mean {flow:.0f}°, {sig.sum()} probes" if np.isfinite(flow) else "no significant probe"
        ad.set_title(f"{letters[i + n]}) {label}: direction ({ft})", fontsize=8, loc="left")
        if a.loading_deg is not None:
            for axis in (am, ad):
                axis.axvline(a.loading_deg, color="g", lw=0.8)
    for axis in ax[-1]:
        axis.set_xlim(0, 360)
        axis.set_xticks(range(0, 361, 45))
        axis.set_xlabel(figlib.convention_label(attrs), fontsize=8)
    # a campaign table (<state>__<study>.csv) is named by its state and study, an envelope.csv by its folder
    stem = os.path.basename(a.envelope)[:-4] if a.envelope.endswith(".csv") else os.path.basename(a.envelope)
    name = stem.replace("__", ", study ") if "__" in stem else os.path.basename(os.path.dirname(os.path.abspath(a.envelope)))
    fig.suptitle(f"Plastic flow analysis: {name or a.envelope}",
                 fontsize=10)
    if a.loading_deg is not None:
        ax[0, 0].plot([], [], color="g", lw=0.8, label="ongoing stress path")
    handles, labels = {}, []
    for axis in ax.flat:
        for h, l in zip(*axis.get_legend_handles_labels()):
            if l not in handles:
                handles[l] = h
    fig.legend(list(handles.values()), list(handles.keys()), loc="lower center", ncol=4, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.05, 1, 0.97))
    figlib.save_png(fig, a.png, {"Title": "crushprobe plastic flow analysis", "Source": a.envelope}, dpi=120)


if __name__ == "__main__":
    main()
