#!/usr/bin/python3
"""Paper Fig. 17-like grid: the response envelopes (elastic, elasto-plastic, elasto-plastic-crushable) and the
plastic-uncrushable / plastic-crushing increments of every table of a campaign, one panel per table.
Reads the gathered tables of crushprobe campaign, output/tables/<state>__<study>.csv (probes/campaign.cpp
campaign_table: alpha_sigma_deg, de_r_<model>, de_z_<model>, de_r_pu, de_z_pu, de_r_pc, de_z_pc, ...).
Panels follow the order given (a folder: its *.csv in natural name order), --cols per row (paper: 3 I_G levels per
radial path, rows eta = 0, 0.3, 0.75, 1). --same-scale gives every panel the largest panel's limits.
--table4 lays out the paper's grid whatever is stored: rows eta = 0, 0.3, 0.75, 1 (states <L>0, <L>03, <L>075, <L>1),
columns the I_G levels A, B, C; a panel whose table is not stored yet is left blank with its name. Each panel notes
its flagged (not equilibrated, overshot) and faulted probes.
Usage: /usr/bin/python3 plot_campaign.py output/tables campaign.png [--cols 3] [--same-scale] [--table4 [--study base]]
       /usr/bin/python3 plot_campaign.py a__s.csv b__s.csv ... campaign.png"""
import argparse
import glob
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import figlib


def natural_key(path):
    """eta0_IG1 < eta0.3_IG1 < eta1_IG1: numbers in names compare as numbers."""
    return [(0, float(t), "") if re.fullmatch(r"\d+(\.\d+)?", t) else (1, 0.0, t)
            for t in re.split(r"(\d+(?:\.\d+)?)", os.path.basename(path)) if t]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("inputs", nargs="+", help="a tables/ folder or table files, then the PNG")
    ap.add_argument("--cols", type=int, help="panels per row (default: about square)")
    ap.add_argument("--same-scale", action="store_true")
    ap.add_argument("--table4", action="store_true", help="the paper's Fig. 17 grid (rows eta, columns A, B, C)")
    ap.add_argument("--study", default="base", help="--table4: the study of the tables (default base)")
    a = ap.parse_args()
    if len(a.inputs) < 2:
        sys.exit(__doc__)
    *srcs, dst = a.inputs
    files = []
    if a.table4:  # None: a panel not stored yet
        if len(srcs) != 1 or not os.path.isdir(srcs[0]):
            sys.exit("--table4 takes one tables/ folder")
        for eta in ("0", "03", "075", "1"):
            for lvl in "ABC":
                f = os.path.join(srcs[0], f"{lvl}{eta}__{a.study}.csv")
                files.append(f if os.path.exists(f) else None)
        a.cols = 3
    else:
        for s in srcs:
            files += sorted(glob.glob(os.path.join(s, "*.csv")), key=natural_key) if os.path.isdir(s) else [s]
    if not any(files):
        sys.exit(f"no campaign tables in {' '.join(srcs)}")
    cols = a.cols or math.ceil(math.sqrt(len(files)))
    rows = math.ceil(len(files) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 3.6 * rows + 0.6), squeeze=False)
    used = []
    conv = {}
    blank = []
    for k, path in enumerate(files):
        ax = axes[k // cols][k % cols]
        if path is None:  # --table4: not stored yet
            eta = ("0", "03", "075", "1")[k // 3]
            ax.set_title(f"{'ABC'[k % 3]}{eta}: not run yet", fontsize=9, color="0.5")
            blank.append(ax)
            continue
        d, attrs = figlib.read_table(path)
        conv = conv or attrs
        figlib.draw_envelopes(ax, d, ms=2, arrows=True, legend=False)
        state, _, study = os.path.basename(path)[:-4].partition("__")
        ax.set_title(f"{state} ({study})" if study and not a.table4 else state, fontsize=9)
        flagged, faulted = int(figlib.flagged_rows(d).sum()), int(figlib.faulted_rows(d).sum())
        if flagged or faulted:
            note = ", ".join(x for x in (f"{flagged} flagged" if flagged else "", f"{faulted} faulted" if faulted else "") if x)
            ax.text(0.02, 0.02, note, transform=ax.transAxes, fontsize=6, color="tab:red", va="bottom")
        ax.tick_params(labelsize=6)
        ax.xaxis.label.set_size(7)
        ax.yaxis.label.set_size(7)
        used.append(ax)
    for k in range(len(files), rows * cols):
        axes[k // cols][k % cols].axis("off")
    for ax in blank:
        ax.set_xticks([])
        ax.set_yticks([])
    if a.same_scale:
        lim = max(ax.get_xlim()[1] for ax in used)
        for ax in used:
            ax.set_xlim(-lim, lim)
            ax.set_ylim(-lim, lim)
    handles, labels = used[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=7, frameon=False)
    if conv.get("angle_convention"):
        fig.suptitle(f"probe directions: {conv['angle_convention'].split()[0]}; strains {conv.get('strain_sign', '')}",
                     fontsize=8)
    fig.tight_layout(rect=(0, 0.06, 1, 0.97))
    figlib.save_png(fig, dst, {"Title": "crushprobe campaign response envelopes (paper Fig. 17)",
                               "Source": " ".join(f for f in files if f)}, dpi=110)


if __name__ == "__main__":
    main()
