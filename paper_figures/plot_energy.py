#!/usr/bin/python3
"""Beyond the paper (issue 17; its §5: "no attempt has been made to evaluate the energy balance of the probes"):
the energy balance of every probe direction, from crushprobe's envelope.csv with probe.energy_ledger on. Left: the
dissipation by mechanism (sliding, local damping, crushing) of the reference and non-crushable probes, and the
dissipation that crushing causes (reference minus non-crushable, dissipated_pc), against the stress-probe
direction; right: the boundary work and the energy efficiency (share stored elastically) of each model, with the
ledger's closure error.
Usage: /usr/bin/python3 plot_energy.py envelope.csv out.png"""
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
    ap.add_argument("table")
    ap.add_argument("png")
    a = ap.parse_args()
    d, _ = figlib.read_table(a.table)
    if not figlib.has(d, "work_ref"):
        sys.exit(f"{a.table}: no energy columns (run the envelope with probe.energy_ledger = true)")
    al = d["alpha_sigma_deg"]
    o = np.argsort(al)
    al = al[o]
    col = lambda name: d[name][o] * 1e6  # uJ
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.8))
    for tag, ls, lab in (("ref", "-", "reference"), ("ep", "--", "non-crushable")):
        ax.plot(al, col("friction_" + tag), ls, color="C0", marker="o", ms=3, label=f"sliding ({lab})")
        ax.plot(al, col("damping_" + tag), ls, color="C1", marker="s", ms=3, label=f"damping ({lab})")
    ax.plot(al, col("crushing_ref"), "-", color="C3", marker="^", ms=3, label="crushing removal (reference)")
    if figlib.has(d, "dissipated_pc"):
        ax.plot(al, col("dissipated_pc"), "k-", lw=2, label="caused by crushing (ref - non-crushable)")
    ax.set_xlabel("stress-probe direction alpha [deg]")
    ax.set_ylabel("dissipated energy [uJ]")
    ax.set_xlim(0, 360)
    ax.legend(fontsize=7)
    for tag, c, lab in (("ref", "C3", "reference"), ("ep", "C0", "non-crushable"), ("e", "C2", "elastic")):
        bx.plot(al, col("work_" + tag), "-", color=c, marker="o", ms=3, label=f"boundary work ({lab})")
    bx.axhline(0, color="0.6", lw=0.8)
    bx.set_xlabel("stress-probe direction alpha [deg]")
    bx.set_ylabel("boundary work [uJ]")
    bx.set_xlim(0, 360)
    cx = bx.twinx()
    for tag, c in (("ref", "C3"), ("ep", "C0"), ("e", "C2")):
        cx.plot(al, d["efficiency_" + tag][o], ":", color=c)
    cx.set_ylabel("efficiency d_elastic / work (dotted)")
    worst = max(np.nanmax(np.abs(d["closure_" + t])) for t in ("ref", "ep", "e"))
    bx.set_title(f"largest closure error {100 * worst:.2g} % of the work", fontsize=9)
    bx.legend(fontsize=7)
    fig.tight_layout()
    figlib.save_png(fig, a.png, {"Title": "crushprobe probe energy balance", "Source": a.table})
    print(f"wrote {a.png}")


if __name__ == "__main__":
    main()
