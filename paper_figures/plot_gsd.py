#!/usr/bin/python3
"""Paper Figs 2, 5d and 15a: grain size distributions (passing by mass, the mass lost in splits placed on the
fractal complement below the smallest retained grain, paper §2.4) and the limiting fractal grading, from
crushprobe's gsd_<point>.csv (written at the start and at every point of an oedometric path).
Usage: /usr/bin/python3 plot_gsd.py gsd_start.csv gsd_A.csv [more.csv ...] out.png [--label NAME ...] [--retained]"""
import argparse
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import figlib


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="+", help="gsd CSV tables, then the output PNG")
    ap.add_argument("--label", action="append")
    ap.add_argument("--retained", action="store_true", help="also draw the retained grains alone (thin lines)")
    a = ap.parse_args()
    *tables, out = a.files
    if not tables:
        sys.exit("plot_gsd.py: no input table")
    fig, ax = plt.subplots(figsize=(6, 4.2))
    styles = ["-", "--", "-.", ":", (0, (5, 1, 1, 1))]
    limit = None
    for k, path in enumerate(tables):
        d, attrs = figlib.read_table(path)
        label = a.label[k] if a.label and k < len(a.label) else os.path.splitext(os.path.basename(path))[0]
        ig = attrs.get("grading_index")
        lost = float(attrs.get("lost_mass_fraction", "0"))
        line, = ax.semilogx(1e3 * d["d"], 100 * d["passing"], linestyle=styles[k % len(styles)], lw=1.4,
                            label=f"{label} (I_G {float(ig):.3f}, lost {100 * lost:.2f} %)" if ig else label)
        if a.retained:
            ax.semilogx(1e3 * d["d"], 100 * d["passing_retained"], color=line.get_color(), lw=0.6, alpha=0.6)
        limit = d
    ax.semilogx(1e3 * limit["d"], 100 * limit["passing_limit"], color="grey", lw=1, label="limiting fractal grading")
    ax.set_xlabel("grain diameter d [mm]")
    ax.set_ylabel("passing by mass [%]")
    ax.set_ylim(0, 100)
    ax.grid(alpha=0.3, which="both")
    figlib.legend_below(ax, ncol=1)
    fig.tight_layout()
    figlib.save_png(fig, out, {"Title": "crushprobe grain size distributions", "Source": ", ".join(tables)})
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
