#!/usr/bin/python3
"""Strain response envelopes in the Rendulic plane (paper Fig. 6): elastic, elasto-plastic (non-crushable) and
elasto-plastic-crushable envelopes (a), and the plastic-uncrushable / plastic-crushing increments (b).
Usage: /usr/bin/python3 plot_envelope.py envelope.csv envelope.png   (reads crushprobe's envelope table)"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def main(src, dst):
    d = np.genfromtxt(src, delimiter=",", names=True, comments="#")
    d = np.atleast_1d(d)
    close = lambda v: np.append(v, v[:1])
    fig, ax = plt.subplots(1, 2, figsize=(11, 5.2))
    for tag, label, style in (("e", "elastic", "k-"), ("ep", "elasto-plastic (no crushing)", "b-"),
                              ("ref", "elasto-plastic-crushable", "r-")):
        ax[0].plot(close(d["de_r_" + tag]), close(d["de_z_" + tag]), style, marker="o", ms=3, label=label)
    for tag, label, c in (("pu", "plastic uncrushable", "b"), ("pc", "plastic crushing", "r")):
        for r, z in zip(d["de_r_" + tag], d["de_z_" + tag]):
            ax[1].annotate("", xy=(r, z), xytext=(0, 0), arrowprops=dict(arrowstyle="->", color=c))
        ax[1].plot(d["de_r_" + tag], d["de_z_" + tag], "o", color=c, ms=3, label=label)
    for a, title in zip(ax, ("a) response envelopes", "b) plastic strain increments")):
        lim = max(1e-12, np.nanmax(np.abs(np.concatenate([a.get_xlim(), a.get_ylim()]))))
        a.set_xlim(-lim, lim)
        a.set_ylim(-lim, lim)
        t = np.linspace(-lim, lim, 2)
        a.plot(t, -t / np.sqrt(2), ":", color="grey", lw=0.8, label="purely deviatoric")
        a.plot(t, t / np.sqrt(2), "--", color="grey", lw=0.8, label="purely volumetric")
        a.axhline(0, color="grey", lw=0.4)
        a.axvline(0, color="grey", lw=0.4)
        a.set_aspect("equal")
        a.set_xlabel(r"$\Delta\varepsilon_r = \sqrt{2}\,\Delta\varepsilon_x$")
        a.set_ylabel(r"$\Delta\varepsilon_z$")
        a.set_title(title)
        a.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(dst, dpi=130)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
