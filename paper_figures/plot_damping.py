#!/usr/bin/python3
"""Paper Fig. 14 (§4.5): effect of the local damping of a probe (default DC, 125.26 deg) on the magnitude (a) and
Rendulic direction (b) of the total, plastic-uncrushable and plastic-crushing strain increments, and on the number
of crushing events (c). Reads envelope or campaign tables (the same columns), one per damping value; writes the PNG
and a CSV of the numbers drawn beside it (<png stem>.csv).
Usage: /usr/bin/python3 plot_damping.py DAMPING=TABLE.csv [DAMPING=TABLE.csv ...] out.png [--alpha 125.26]"""
import argparse
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import figlib


def row_at(path, alpha):
    d, _ = figlib.read_table(path)
    k = int(np.argmin(np.abs(d["alpha_sigma_deg"] - alpha)))
    return d[k]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("items", nargs="+", help="DAMPING=TABLE pairs, then the output PNG")
    ap.add_argument("--alpha", type=float, default=125.26, help="probe direction [deg] (nearest probed)")
    a = ap.parse_args()
    *pairs, out = a.items
    if not pairs or any("=" not in p for p in pairs):
        sys.exit("plot_damping.py: give DAMPING=TABLE pairs, then the PNG")
    rows = sorted(((float(p.split("=", 1)[0]), row_at(p.split("=", 1)[1], a.alpha)) for p in pairs), key=lambda t: t[0])
    delta = np.array([t[0] for t in rows])
    comp = {"total": ("de_r_ref", "de_z_ref", "-", "o"), "plastic uncrushable": ("de_r_pu", "de_z_pu", "--", "s"),
            "plastic crushing": ("de_r_pc", "de_z_pc", "-.", "^")}
    mag, ang = {}, {}
    for name, (r, z, _, _) in comp.items():
        mag[name] = np.array([np.hypot(t[1][r], t[1][z]) for t in rows])
        ang[name] = np.array([figlib.angle_deg(t[1][z], t[1][r]) for t in rows])
    events = np.array([t[1]["events_ref"] for t in rows])
    flagged = np.array([bool(figlib.flagged_rows(np.atleast_1d(t[1]))[0]) for t in rows])
    fig, ax = plt.subplots(1, 3, figsize=(12, 3.8))
    fig.subplots_adjust(wspace=0.35)
    for name, (_, _, ls, mk) in comp.items():
        ax[0].plot(delta, mag[name], linestyle=ls, marker=mk, label=name)
        ax[1].plot(delta, ang[name], linestyle=ls, marker=mk, label=name)
    for k in np.where(flagged)[0]:
        ax[0].plot(delta[k], mag["total"][k], "x", color="red", markersize=10)
    ax[0].set_yscale("log")
    ax[0].set_xlabel("local damping δ [-]")
    ax[0].set_ylabel("|Δε| [-]")
    ax[0].set_title("a) magnitude (× = probe flagged)", fontsize=9)
    ax[1].axhline(125.26, color="0.5", linestyle=":", linewidth=1, label="purely deviatoric")
    ax[1].set_xlabel("local damping δ [-]")
    ax[1].set_ylabel("α of Δε [deg]")
    ax[1].set_title("b) direction in the Rendulic plane", fontsize=9)
    ax[2].plot(delta, events, "k-o")
    ax[2].set_xlabel("local damping δ [-]")
    ax[2].set_ylabel("crushing events in the probe")
    ax[2].set_title("c) crushing events", fontsize=9)
    figlib.legend_below(ax[1], ncol=2)
    fig.suptitle(f"Effect of damping, probe α = {a.alpha:g}°")
    figlib.save_png(fig, out, {"Source": " ".join(pairs)})
    csv = os.path.splitext(out)[0] + ".csv"
    with open(csv, "w", encoding="utf-8") as f:
        f.write("damping,events_ref,flagged," + ",".join(f"mag_{n.replace(' ', '_')},alpha_{n.replace(' ', '_')}_deg" for n in comp) + "\n")
        for k in range(len(delta)):
            f.write(f"{delta[k]:g},{events[k]:g},{int(flagged[k])}," + ",".join(f"{mag[n][k]:.6e},{ang[n][k]:.2f}" for n in comp) + "\n")
    print(f"wrote {out} and {csv}")


if __name__ == "__main__":
    main()
