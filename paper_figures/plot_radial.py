#!/usr/bin/python3
"""Paper Fig. 16: the radial stress paths of a campaign's prepared states in the triaxial plane (a) and the grading
index along them (b), with the states marked and the I_G levels they stop at. Reads <campaign output>/paths/<state>.csv
(probes/campaign.cpp prepare_states: one row per increment from the confinement on; a state continuing another's
path holds that path's rows first, so the longest table of each eta is the whole path) and tables/states.csv.
Usage: /usr/bin/python3 plot_radial.py CAMPAIGN_OUTPUT OUT.png"""
import glob
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import crushprobe_io
import figlib


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    src, dst = sys.argv[1:]
    paths = sorted(p for p in glob.glob(os.path.join(src, "paths", "*.csv")) if not os.path.basename(p).startswith("gsd_"))
    if not paths:
        sys.exit(f"plot_radial.py: no path tables in {src}/paths")
    # the longest table per eta: the whole path (continued states repeat their predecessors' rows)
    by_eta = {}
    for p in paths:
        d, attrs = figlib.read_table(p)
        eta = float(attrs.get("eta", "nan"))
        if eta not in by_eta or len(d) > len(by_eta[eta][0]):
            by_eta[eta] = (d, os.path.basename(p)[:-4])
    states = None
    sp = os.path.join(src, "tables", "states.csv")
    if os.path.exists(sp):
        states = crushprobe_io.read_table(sp)  # pandas: the state names are text
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.6))
    styles = ["-", "--", "-.", ":"]
    for k, eta in enumerate(sorted(by_eta)):
        d, _ = by_eta[eta]
        ls = styles[k % len(styles)]
        a.plot(d["p"] / 1e6, d["q"] / 1e6, ls, lw=1.3, label=f"η = {eta:g}")
        b.plot(d["p"] / 1e6, d["grading_index"], ls, lw=1.3, label=f"η = {eta:g}")
    if states is not None:
        a.plot(states["p"] / 1e6, states["q"] / 1e6, "ko", ms=5, mfc="none", label="probed states")
        for n, p, q in zip(states["state_name"], states["p"], states["q"]):
            a.annotate(str(n), (p / 1e6, q / 1e6), textcoords="offset points", xytext=(4, 4), fontsize=7)
        b.plot(states["p"] / 1e6, states["grading_index"], "ko", ms=5, mfc="none", label="probed states")
        for lvl in sorted(set(np.round(states["grading_index"], 3))):
            b.axhline(lvl, color="grey", lw=0.6, ls=":")
    a.set_xlabel("p [MPa]"), a.set_ylabel("q [MPa]"), a.set_xlim(left=0), a.set_ylim(bottom=0)
    a.set_title("a) radial stress paths", fontsize=9)
    b.set_xscale("log"), b.set_xlabel("p [MPa]"), b.set_ylabel("grading index $I_G$")
    b.xaxis.set_major_formatter(figlib.matplotlib_ticker().ScalarFormatter())
    b.xaxis.set_minor_formatter(figlib.matplotlib_ticker().NullFormatter())
    b.set_title("b) $I_G$ along the paths (dotted: the levels of the probed states)", fontsize=9)
    figlib.legend_below(a, ncol=3)
    figlib.legend_below(b, ncol=3)
    figlib.save_png(fig, dst, {"Source": src, "Title": "paper Fig. 16: radial paths and grading index"})
    print(f"wrote {dst}")


if __name__ == "__main__":
    main()
