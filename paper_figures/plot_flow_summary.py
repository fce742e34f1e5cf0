#!/usr/bin/python3
"""Paper Fig. 22: the plastic flow directions of every state of a campaign, drawn at the state in the triaxial
stress plane (p, q) with the strain axes superposed (Δε_v along p, Δε_q along q), one arrow per mechanism:
plastic-uncrushable (ep - e), plastic-crushing (ref - ep) and total plastic (ref - e), and the direction of the
radial path that led there. Axisymmetric probes give strain increments on the triaxial meridian, so this is the
paper's deviatoric-plane summary read along its compression meridian. A Rendulic strain direction alpha
(Δε_r = √2 Δε_x = cos alpha, Δε_z = sin alpha) gives Δε_v = Δε_z + 2 Δε_x, Δε_q = 2/3 (Δε_z - Δε_x).
Reads tables/campaign_summary.csv (flow_direction_deg per state, study, component; components with no probe
above the noise, flow_probes_used = 0, are not drawn) and tables/states.csv; writes OUT.png and OUT.csv.
Usage: /usr/bin/python3 plot_flow_summary.py CAMPAIGN_OUTPUT OUT.png [--study N]"""
import argparse
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import crushprobe_io
import figlib

COMPONENTS = ((2, "plastic uncrushable", "tab:cyan", "-"), (3, "plastic crushing", "tab:orange", "-"),
              (4, "total plastic", "k", "--"))


def vq(alpha_deg):
    """Unit (Δε_v, Δε_q) of a Rendulic strain direction, normalised."""
    a = math.radians(alpha_deg)
    ex, ez = math.cos(a) / math.sqrt(2), math.sin(a)
    v, q = ez + 2 * ex, 2.0 / 3.0 * (ez - ex)
    n = math.hypot(v, q)
    return v / n, q / n


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("src")
    ap.add_argument("dst")
    ap.add_argument("--study", type=int, default=0)
    a = ap.parse_args()
    s, sattrs = figlib.read_table(os.path.join(a.src, "tables", "campaign_summary.csv"))
    st = crushprobe_io.read_table(os.path.join(a.src, "tables", "states.csv"))  # pandas: the state names are text
    names = [str(n) for n in st["state_name"]]
    # the summary names its states in attributes state_<i> = "<name> (<checkpoint>)"
    index = {}
    for k, v in sattrs.items():
        if k.startswith("state_"):
            index[int(k[6:])] = str(v).split(" (")[0]
    span = max(st["p"].max(), st["q"].max()) / 1e6
    L = 0.09 * span
    fig, ax = plt.subplots(figsize=(7.5, 6.5))
    rows = []
    pts = [(0.0, 0.0)]
    for i, n in enumerate(names):
        p, q = st["p"][i] / 1e6, st["q"][i] / 1e6
        ax.plot(p, q, "ko", ms=4)
        pts += [(p - L, q - L), (p + L, q + L)]
        ax.annotate(n, (p, q), textcoords="offset points", xytext=(-14, 6), fontsize=7)
        eta = st["eta_path"][i]
        if eta >= 0:  # the radial path's direction (dp, dq) ~ (1, eta)
            u = np.array([1.0, eta]) / math.hypot(1.0, eta)
            ax.plot([p - 0.6 * L * u[0], p], [q - 0.6 * L * u[1], q], color="grey", lw=2, alpha=0.5)
        for comp, label, color, ls in COMPONENTS:
            sel = [r for r in range(len(s)) if index.get(int(s["state"][r])) == n and int(s["study"][r]) == a.study
                   and int(s["component"][r]) == comp]
            if not sel or s["flow_probes_used"][sel[0]] == 0:
                continue
            alpha = float(s["flow_direction_deg"][sel[0]])
            dv, dq = vq(alpha)
            ax.annotate("", xy=(p + L * dv, q + L * dq), xytext=(p, q),
                        arrowprops=dict(arrowstyle="->", color=color, lw=1.4, ls=ls))
            rows.append((n, comp, label, alpha, math.degrees(math.atan2(dq, dv)), float(s["flow_scatter_deg"][sel[0]])))
    for comp, label, color, ls in COMPONENTS:
        ax.plot([], [], color=color, ls=ls, label=label)
    ax.plot([], [], color="grey", lw=2, alpha=0.5, label="radial stress path")
    ax.set_xlabel("p [MPa]  (Δε$_v$ of the arrows)"), ax.set_ylabel("q [MPa]  (Δε$_q$ of the arrows)")
    ax.set_aspect("equal")
    xs, ys = zip(*pts)  # annotations do not widen the limits: the arrows' reach does
    ax.set_xlim(min(xs), max(xs) * 1.02), ax.set_ylim(min(ys), max(ys) * 1.02)
    figlib.legend_below(ax, ncol=4)
    figlib.save_png(fig, a.dst, {"Source": a.src, "Title": "paper Fig. 22: plastic flow directions per mechanism"})
    csv = os.path.splitext(a.dst)[0] + ".csv"
    pd.DataFrame(rows, columns=["state", "component", "mechanism", "flow_rendulic_deg", "flow_dilatancy_deg_atan2(dq_dv)",
                                "flow_scatter_deg"]).to_csv(csv, index=False, float_format="%.4g")
    print(f"wrote {a.dst}, {csv}")


if __name__ == "__main__":
    main()
