#!/usr/bin/python3
"""Paper Fig. 5b-c: oedometric compression, porosity (or void ratio) vs log sigma_z (b) and the stress path
sigma_x vs sigma_z (c), for one or more specimens (legend: the folder name), with the probing points A, B, C
marked and, with --paper, the paper's Table 2 states of the small, mid and large samples as open symbols.
Reads crushprobe's oedometer_path.csv (columns sz, sx, sy [Pa], porosity, events, ...) of an oedometer job.
Points A, B, C: the targets of --points (MPa), else the [oedometer] points of the job config embedded in the
point_*.h5 checkpoints beside the table; each is marked where its hold ends on the path.
Usage: /usr/bin/python3 plot_oedometer.py oedo_mid/oedometer_path.csv [more.csv ...] -o oedometer.png
       [--void-ratio] [--paper] [--points 31.5,50,31.5] [--label NAME ...]"""
import argparse
import glob
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import figlib


def targets_from_checkpoints(folder):
    """[sigma_z targets in Pa] from the job config embedded in the first point_*.h5 of `folder`, or []."""
    files = sorted(glob.glob(os.path.join(folder, "point_*.h5")))
    if not files:
        return []
    try:
        import h5py
        import tomllib
        with h5py.File(files[0], "r") as f:
            cfg = f["provenance"].attrs["config"]
        cfg = cfg.decode() if isinstance(cfg, bytes) else str(cfg)
        return [float(v) for v in tomllib.loads(cfg).get("oedometer", {}).get("points", [])]
    except Exception as e:  # no h5py/tomllib, or an older checkpoint: no markers, say why
        print(f"{files[0]}: no oedometer points read ({e})", file=sys.stderr)
        return []


def point_rows(sz, targets, tol=0.02, reach=0.005):
    """Row index of each point: the path reaches the target to `reach` (in the leg's direction; exact stops land on
    it to round-off, and a path that stopped short, e.g. in an avalanche at 98 % of A, has no point) after the
    previous point, then the point is the last row of the hold (|sz - target| < tol target) that follows."""
    out, i = [], 0
    for t in targets:
        if i >= len(sz):
            break
        sign = 1.0 if t >= sz[i] else -1.0
        hit = np.nonzero(sign * (sz[i:] - t) >= -reach * t)[0]
        if not len(hit):
            break
        j = i + hit[0]
        while j + 1 < len(sz) and abs(sz[j + 1] - t) < tol * t:
            j += 1
        out.append(j)
        i = j + 1
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("tables", nargs="+", help="oedometer_path.csv files")
    ap.add_argument("-o", "--output", default="oedometer.png")
    ap.add_argument("--void-ratio", action="store_true", help="void ratio e = n/(1-n) instead of porosity")
    ap.add_argument("--retained", action="store_true",
                    help="porosity of the retained spheres only (default: porosity_mc, lost mass counted as solid, "
                         "the convention compared with Table 2: verification/calibration/README.md)")
    ap.add_argument("--paper", action="store_true", help="overlay the paper's Table 2 states")
    ap.add_argument("--points", help="comma-separated sigma_z targets [MPa] of the points A, B, C, ...")
    ap.add_argument("--label", action="append", help="legend entry of each table in turn (default: its folder name)")
    a = ap.parse_args()
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.8))
    yname = "void ratio e" if a.void_ratio else "porosity n"
    col = "porosity"
    ymap = (lambda n: n / (1 - n)) if a.void_ratio else (lambda n: n)
    smax = 0.0
    for k_table, path in enumerate(a.tables):
        d, attrs = figlib.read_table(path)
        folder = os.path.dirname(os.path.abspath(path))
        label = a.label[k_table] if a.label and k_table < len(a.label) else os.path.basename(folder)
        ok = np.isfinite(d["sz"]) & (d["sz"] > 0)
        d = d[ok]
        col = "porosity" if a.retained or not figlib.has(d, "porosity_mc") else "porosity_mc"
        sz, sx, n = d["sz"] * 1e-6, 0.5 * (d["sx"] + d["sy"]) * 1e-6, ymap(d[col])
        line, = ax[0].semilogx(sz, n, "-", lw=1.2, label=label)
        ax[1].plot(sz, sx, "-", lw=1.2, color=line.get_color(), label=label)
        smax = max(smax, np.nanmax(sz), np.nanmax(sx))
        targets = [float(v) * 1e6 for v in a.points.split(",")] if a.points else targets_from_checkpoints(folder)
        for k, j in enumerate(point_rows(d["sz"], targets)):
            name = chr(ord("A") + k)
            for axis, y in ((ax[0], n[j]), (ax[1], sx[j])):
                axis.plot(sz[j], y, "o", color=line.get_color(), ms=6, mec="k")
                axis.annotate(name, (sz[j], y), textcoords="offset points", xytext=(5, 4), fontsize=9, weight="bold")
        if not targets:
            print(f"{path}: points A, B, C not marked (give --points)", file=sys.stderr)
    if a.paper:
        marks = {"small": "s", "mid": "^", "large": "D"}
        for sample, point, *_, sz, sx, sy, n in figlib.PAPER_TABLE2:
            lab = f"paper Table 2, {sample}"
            seen = lab in [t.get_label() for t in ax[0].get_lines()]
            ax[0].plot(sz, ymap(n), marks[sample], mfc="none", mec="k", label=None if seen else lab)
            ax[1].plot(sz, 0.5 * (sx + sy), marks[sample], mfc="none", mec="k", label=None if seen else lab)
            ax[0].annotate(point, (sz, ymap(n)), textcoords="offset points", xytext=(-10, -10), fontsize=7)
            smax = max(smax, sz)
    ticks = matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}")
    ax[0].xaxis.set_major_formatter(ticks)
    ax[0].xaxis.set_minor_formatter(ticks)
    ax[0].tick_params(axis="x", which="minor", labelsize=7)
    ax[0].set_xlabel(r"$\sigma_z$ [MPa]")
    ax[0].set_ylabel(yname + (" (lost mass counted as solid)" if col == "porosity_mc" else ""))
    ax[0].set_title("b) oedometric compression", loc="left", fontsize=10)
    lim = 1.05 * smax if smax > 0 else 1.0
    for k0 in (0.4, 0.6, 1.0):
        ax[1].plot([0, lim], [0, k0 * lim], ":", color="grey", lw=0.7)
        ax[1].annotate(f"K={k0}", (lim / (1.05 * max(1, k0)), k0 * lim / (1.05 * max(1, k0))), fontsize=7, color="grey")
    ax[1].set_xlim(0, lim)
    ax[1].set_ylim(0, lim)
    ax[1].set_aspect("equal")
    ax[1].set_xlabel(r"$\sigma_z$ [MPa]")
    ax[1].set_ylabel(r"$\sigma_x$ [MPa] (mean of $\sigma_x$, $\sigma_y$)")
    ax[1].set_title("c) stress paths", loc="left", fontsize=10)
    for axis in ax:
        axis.legend(fontsize=7, loc="best")
        axis.grid(alpha=0.3, which="both")
    fig.tight_layout()
    figlib.save_png(fig, a.output, {"Title": "crushprobe oedometric compression", "Source": ", ".join(a.tables)})


if __name__ == "__main__":
    main()
