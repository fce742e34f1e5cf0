#!/usr/bin/python3
"""Paper Fig. 11 and Table 3 (§4.4): the envelope at one state with other post-breakage rules. The reference
probes rerun with each split (a campaign with [study] split, model reference) are drawn with the elastic and
non-crushable probes of the parallel envelope (crushing rules do not change those); one panel per split.
Table 3: per split the largest mass lost in a probe (% of the solid mass; the paper's limit 0.1 %), the crushing
events, and the plastic-crushing flow direction (magnitude-weighted mean of ref - ep).
Writes OUT.png and OUT.csv (the table).
Usage: /usr/bin/python3 plot_split.py PARALLEL.csv [LABEL=TABLE.csv ...] OUT.png
  PARALLEL.csv: envelope.csv (ref, ep, e: its reference is the default split, labelled by --base, default 14);
  each LABEL=TABLE.csv: a campaign table with de_r_ref (e.g. 57=tables/A__split57.csv delete=tables/A__splitdelete.csv)"""
import argparse
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import figlib


def rz(d, tag):
    return np.column_stack([d[f"de_r_{tag}"], d[f"de_z_{tag}"]])


def closed(v):
    return np.vstack([v, v[:1]])


def flow_deg(v):
    """Magnitude-weighted mean direction of the vectors (as crushprobe's summary), nan if all are zero."""
    v = v[np.all(np.isfinite(v), axis=1)]  # a failed probe (NaN row) does not vote
    n = np.hypot(v[:, 0], v[:, 1])
    if not np.any(n > 0):
        return float("nan")
    return float(figlib.angle_deg(v[:, 1].sum(), v[:, 0].sum()))  # sum of unit vectors x magnitudes


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("inputs", nargs="+")
    ap.add_argument("--base", default="14", help="label of the parallel envelope's own split")
    a = ap.parse_args()
    if len(a.inputs) < 2:
        sys.exit(__doc__)
    par_path, *studies, dst = a.inputs
    par, attrs = figlib.read_table(par_path)
    runs = [(a.base, par)]
    for s in studies:
        if "=" not in s:
            sys.exit(f"plot_split.py: '{s}': expected LABEL=TABLE.csv")
        label, path = s.split("=", 1)
        runs.append((label, figlib.read_table(path)[0]))
    order = {"delete": 0, "14": 1, "57": 2}  # the paper's panel order: deletion, 14, 57
    runs.sort(key=lambda r: order.get(r[0], 9))
    fig, axes = plt.subplots(1, len(runs), figsize=(5.2 * len(runs), 5.2), squeeze=False)
    rows = []
    lim = 0.0
    for ax, (label, d) in zip(axes[0], runs):
        # the split's reference probes at the parallel envelope's directions
        idx = [int(np.flatnonzero(np.abs(par["alpha_sigma_deg"] - x) < 1e-6)[0]) for x in d["alpha_sigma_deg"]
               if np.any(np.abs(par["alpha_sigma_deg"] - x) < 1e-6)]
        keep = [k for k, x in enumerate(d["alpha_sigma_deg"]) if np.any(np.abs(par["alpha_sigma_deg"] - x) < 1e-6)]
        e, ep, ref = rz(par, "e")[idx], rz(par, "ep")[idx], rz(d, "ref")[keep]
        pc = ref - ep
        ax.plot(*closed(e).T, "k.-", lw=1, label="elastic")
        ax.plot(*closed(ep).T, "^--", color="tab:blue", ms=3, lw=1, label="elasto-plastic (no crushing)")
        ax.plot(*closed(ref).T, "s-", color="tab:red", ms=3, lw=1.2, label="elasto-plastic-crushable")
        ax.quiver(np.zeros(len(pc)), np.zeros(len(pc)), pc[:, 0], pc[:, 1], color="tab:orange", angles="xy",
                  scale_units="xy", scale=1, width=0.004, label="plastic crushing")
        lim = max(lim, np.nanmax(np.abs(np.vstack([e, ep, ref]))))
        mass = d["mass_lost_ref"][keep] if figlib.has(d, "mass_lost_ref") else np.full(len(keep), np.nan)
        ev = d["events_ref"][keep] if figlib.has(d, "events_ref") else np.full(len(keep), np.nan)
        rows.append((label, 100 * np.nanmax(mass), int(np.nansum(ev)), int(np.nanmax(ev)), flow_deg(pc),
                     float(np.nanmax(np.hypot(pc[:, 0], pc[:, 1])))))
        name = {"delete": "complete deletion", "14": "14-ball split", "57": "57-ball split"}.get(label, label)
        ax.set_title(f"{name}: max mass lost {rows[-1][1]:.3f} %, crushing flow {rows[-1][4]:.1f}°", fontsize=9)
    for ax in axes[0]:
        ax.set_xlim(-1.1 * lim, 1.1 * lim), ax.set_ylim(-1.1 * lim, 1.1 * lim)
        figlib.finish_rendulic(ax, legend=False)
        figlib.legend_below(ax, ncol=2)
    figlib.save_png(fig, dst, {"Source": " ".join(a.inputs[:-1]), "Title": "paper Fig. 11: post-breakage rules"})
    plt.close(fig)
    csv = os.path.splitext(dst)[0] + ".csv"
    pd.DataFrame(rows, columns=["split", "max_mass_lost_percent", "events_total", "events_max_probe", "flow_pc_deg",
                                "max_abs_de_pc"]).to_csv(csv, index=False, float_format="%.6g")
    print(f"wrote {dst}, {csv}")


if __name__ == "__main__":
    main()
