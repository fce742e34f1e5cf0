#!/usr/bin/python3
"""Paper Fig. 6: strain response envelopes in the Rendulic plane of strain increments: elastic, elasto-plastic
(non-crushable) and elasto-plastic-crushable envelopes (a), and the plastic-uncrushable / plastic-crushing
increments (b), with the purely deviatoric and purely volumetric directions.
Reads crushprobe's envelope table (envelope.csv of an envelope job; a campaign table has the same columns).
Usage: /usr/bin/python3 plot_envelope.py envelope.csv envelope.png"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import figlib


def main(src, dst):
    d, attrs = figlib.read_table(src)
    fig, ax = plt.subplots(1, 2, figsize=(11, 6.6))
    plastic = [k for k in d.dtype.names if k.endswith(("_pu", "_pc"))]
    figlib.draw_envelopes(ax[0], _sub(d, [k for k in d.dtype.names if k not in plastic]), arrows=False)
    figlib.draw_envelopes(ax[1], _sub(d, plastic + ["alpha_sigma_deg"]))
    ax[0].set_title("a) response envelopes")
    ax[1].set_title("b) plastic strain increments")
    # Provenance and probe quality go into the PNG's metadata, not onto the plot.
    meta = {k: attrs[k] for k in ("angle_convention", "crushing", "damping") if attrs.get(k)}
    meta["Source"] = src
    meta["flagged_probes"] = str(int(figlib.flagged_rows(d).sum()))
    meta["directions"] = str(len(d))
    fig.tight_layout()
    figlib.save_png(fig, dst, meta)


def _sub(d, names):
    names = [n for n in names if n in d.dtype.names]
    return d[names]


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
