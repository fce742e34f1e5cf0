#!/usr/bin/python3
"""Paper Fig. 17-like grid: the response envelopes (elastic, elasto-plastic, elasto-plastic-crushable) and the
plastic-uncrushable / plastic-crushing increments of every table of a campaign, one panel per table.
Reads the gathered tables of crushprobe campaign, output/tables/<state>__<study>.csv (probes/campaign.cpp
campaign_table: alpha_sigma_deg, de_r_<model>, de_z_<model>, de_r_pu, de_z_pu, de_r_pc, de_z_pc, ...).
Panels follow the order given (a folder: its *.csv in natural name order), --cols per row (paper: 3 I_G levels per
radial path, rows eta = 0, 0.3, 0.75, 1). --same-scale gives every panel the largest panel's limits.
Usage: /usr/bin/python3 plot_campaign.py output/tables campaign.png [--cols 3] [--same-scale]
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
    a = ap.parse_args()
    if len(a.inputs) < 2:
        sys.exit(__doc__)
    *srcs, dst = a.inputs
    files = []
    for s in srcs:
        files += sorted(glob.glob(os.path.join(s, "*.csv")), key=natural_key) if os.path.isdir(s) else [s]
    if not files:
        sys.exit(f"no campaign tables in {' '.join(srcs)}")
    cols = a.cols or math.ceil(math.sqrt(len(files)))
    rows = math.ceil(len(files) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 3.6 * rows + 0.6), squeeze=False)
    used = []
    conv = {}
    for k, path in enumerate(files):
        ax = axes[k // cols][k % cols]
        d, attrs = figlib.read_table(path)
        conv = conv or attrs
        figlib.draw_envelopes(ax, d, ms=2, arrows=True, legend=False)
        state, _, study = os.path.basename(path)[:-4].partition("__")
        ax.set_title(f"{state} ({study})" if study else state, fontsize=9)
        ax.tick_params(labelsize=6)
        ax.xaxis.label.set_size(7)
        ax.yaxis.label.set_size(7)
        used.append(ax)
    for k in range(len(files), rows * cols):
        axes[k // cols][k % cols].axis("off")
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
    fig.savefig(dst, dpi=110)


if __name__ == "__main__":
    main()
