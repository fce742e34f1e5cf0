#!/usr/bin/python3
"""Beyond the paper (issue 17; its §5: "no attempt has been made to evaluate the energy balance of the probes"):
the energy balance of every probe direction, from crushprobe's envelope.csv with probe.energy_ledger on. Left: the
dissipation by mechanism (sliding, local damping, crushing) of the reference and non-crushable probes, and the
dissipation that crushing causes (reference minus non-crushable, dissipated_pc), against the stress-probe
direction; right: the boundary work and the energy efficiency (share stored elastically) of each model, with the
ledger's closure error. Also a campaign table (tables/<state>__<study>.csv) with the ledger, in either plane.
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
    d, attrs = figlib.read_table(a.table)
    if not figlib.has(d, "work_ref"):
        sys.exit(f"{a.table}: no energy columns (run the envelope with probe.energy_ledger = true)")
    # the direction: alpha in the Rendulic plane, or the Lode angle of a deviatoric-plane envelope or campaign table
    al = d["theta_sigma_deg"] if figlib.has(d, "theta_sigma_deg") else d["alpha_sigma_deg"]
    o = np.argsort(al)
    al = al[o]
    col = lambda name: d[name][o] * 1e6  # uJ
    xlabel = figlib.convention_label(attrs)
    models = [(t, c, lab) for t, c, lab in (("ref", "C3", "reference"), ("ep", "C0", "non-crushable"), ("e", "C2", "elastic"))
              if figlib.has(d, "work_" + t)]
    fig, (ax, bx, cx) = plt.subplots(1, 3, figsize=(15, 4.8))
    # a) dissipation by mechanism
    for tag, ls, lab in (("ref", "-", "reference"), ("ep", "--", "non-crushable")):
        ax.plot(al, col("friction_" + tag), ls, color="C0", marker="o", ms=3, label=f"sliding ({lab})")
        ax.plot(al, col("damping_" + tag), ls, color="C1", marker="s", ms=3, label=f"damping ({lab})")
    ax.plot(al, col("crushing_ref"), "-", color="C3", marker="^", ms=3, label="crushing removal (reference)")
    if figlib.has(d, "dissipated_pc"):
        ax.plot(al, col("dissipated_pc"), "k-", lw=2, label="caused by crushing (ref - non-crushable)")
    ax.set_ylabel(r"dissipated energy [$\mu$J]")
    ax.set_title("a) dissipation per mechanism", fontsize=9)
    # b) boundary work
    for tag, c, lab in models:
        bx.plot(al, col("work_" + tag), "-", color=c, marker="o", ms=3, label=lab)
    bx.axhline(0, color="0.6", lw=0.8)
    bx.set_ylabel(r"boundary work $\sum \sigma_i \Delta\varepsilon_i V$ [$\mu$J]")
    worst = max(np.nanmax(np.abs(d["closure_" + t])) for t, _, _ in models)
    bx.set_title(f"b) boundary work (largest closure error {100 * worst:.2g} % of it)", fontsize=9)
    # c) efficiency = stored elastic energy / boundary work, for the probes that take work in: where W is small
    # (the directions where a model's work changes sign) the ratio of two small numbers means nothing, so it is
    # drawn only where W > 20 % of the model's largest W
    for tag, c, lab in models:
        w = d["work_" + tag][o]
        eff = np.where(w > 0.2 * np.nanmax(w), d["efficiency_" + tag][o], np.nan)
        cx.plot(al, eff, "-", color=c, marker="o", ms=3, label=lab)
    cx.axhline(1, color="0.6", lw=0.8)
    cx.set_ylabel(r"efficiency $\Delta E_{elastic}$ / W [-]")
    cx.set_title("c) energy efficiency (probes with W > 20 % of the largest)", fontsize=9)
    for x in (ax, bx, cx):
        x.set_xlim(0, 360), x.set_xticks(range(0, 361, 45)), x.set_xlabel(xlabel)
        figlib.legend_below(x, ncol=2 if x is ax else 3)
    fig.tight_layout()
    figlib.save_png(fig, a.png, {"Title": "crushprobe probe energy balance", "Source": a.table})
    print(f"wrote {a.png}")


if __name__ == "__main__":
    main()
