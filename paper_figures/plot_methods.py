#!/usr/bin/python3
"""Paper Figs 8 and 9 (§4.3): the two checks of the parallel-probe decomposition at one state.
Fig. 8, load-unload: the plastic strains left after loading and unloading with crushing (lu_ref) and without
(lu_ep); their difference (eq 13, de_pc_lu) against the parallel plastic-crushing strain ref - ep (eq 16), and the
residual of lu_ep against the parallel plastic-uncrushable strain ep - e.
Fig. 9, pure crushing: the grains that broke in the reference probe broken at once at constant stress (de_pure);
ep + pure against the reference probe (eq 15). With the pure_crushing_probed model (de_pure_probed: the same grains
broken at the end of the non-crushable probe, under sigma + ds) that variant is drawn beside it.
Reads the parallel envelope (envelope.csv of an envelope job, or a campaign table with ref, ep, e) and a campaign
table with the load_unload_reference, load_unload_noncrushable and pure_crushing models of the same state
(tables/<state>__<study>.csv); directions are matched by angle (the parallel table may hold more).
Writes OUTDIR/fig08_load_unload.png, fig09_pure_crushing.png and methods_comparison.csv (the numbers drawn).
Usage: /usr/bin/python3 plot_methods.py PARALLEL.csv METHODS.csv OUTDIR"""
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import figlib


def rz(d, tag, pre="de"):
    return np.column_stack([d[f"{pre}_r_{tag}"], d[f"{pre}_z_{tag}"]])


def norm(v):
    return np.hypot(v[:, 0], v[:, 1])


def direction(v):
    return figlib.angle_deg(v[:, 1], v[:, 0])


def matched(par, met):
    """Row indices (i in par, j in met) of the directions both tables hold (angles equal to 1e-6 deg)."""
    pi, mj = [], []
    for j, a in enumerate(met["alpha_sigma_deg"]):
        k = np.flatnonzero(np.abs(par["alpha_sigma_deg"] - a) < 1e-6)
        if len(k):
            pi.append(k[0]), mj.append(j)
    if not pi:
        sys.exit("plot_methods.py: the two tables share no probe direction")
    return np.array(pi), np.array(mj)


def closed(v):
    return np.vstack([v, v[:1]])


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    par, pattrs = figlib.read_table(sys.argv[1])
    met, mattrs = figlib.read_table(sys.argv[2])
    out = sys.argv[3]
    os.makedirs(out, exist_ok=True)
    for t in ("ref", "ep", "e"):
        if not figlib.has(par, f"de_r_{t}"):
            sys.exit(f"{sys.argv[1]}: no de_r_{t}: not a parallel envelope")
    lu = figlib.has(met, "residual_r_lu_ref", "residual_r_lu_ep")
    probed = figlib.has(met, "de_r_pure_probed")
    pure = figlib.has(met, "de_r_pure") or probed
    if not lu and not pure:
        sys.exit(f"{sys.argv[2]}: neither load-unload (residual_r_lu_*) nor pure-crushing (de_r_pure) columns")
    i, j = matched(par, met)
    alpha = met["alpha_sigma_deg"][j]
    e, ep, ref = rz(par, "e")[i], rz(par, "ep")[i], rz(par, "ref")[i]
    pc_par, pu_par = ref - ep, ep - e
    cols = {"alpha_sigma_deg": alpha, "abs_de_pc_parallel": norm(pc_par), "dir_de_pc_parallel_deg": direction(pc_par),
            "abs_de_pu_parallel": norm(pu_par), "dir_de_pu_parallel_deg": direction(pu_par)}
    meta = {"Source": f"{sys.argv[1]} + {sys.argv[2]}", "Title": "paper Figs 8-9: load-unload and pure-crushing checks"}
    xlabel = figlib.convention_label(mattrs)

    if lu:
        r_ref, r_ep = rz(met, "lu_ref", "residual")[j], rz(met, "lu_ep", "residual")[j]
        pc_lu = r_ref - r_ep
        cols.update({"abs_de_pc_load_unload": norm(pc_lu), "dir_de_pc_load_unload_deg": direction(pc_lu),
                     "abs_residual_lu_ep": norm(r_ep), "dir_residual_lu_ep_deg": direction(r_ep),
                     "unload_events_lu_ref": met["unload_events_lu_ref"][j]})
        fig, ax = plt.subplots(1, 3, figsize=(15, 4.8))
        # a) the envelopes and, from each loaded point, the plastic strain left after unloading
        a = ax[0]
        a.plot(*closed(e).T, "k.-", lw=1, label="elastic (parallel)")
        a.plot(*closed(rz(met, "lu_ref")[j]).T, "s-", color="tab:red", ms=3, lw=1, label="load: with crushing")
        a.plot(*closed(rz(met, "lu_ep")[j]).T, "^--", color="tab:blue", ms=3, lw=1, label="load: no crushing")
        for v, c in ((r_ref, "tab:red"), (r_ep, "tab:blue")):
            a.quiver(np.zeros(len(v)), np.zeros(len(v)), v[:, 0], v[:, 1], color=c, angles="xy", scale_units="xy", scale=1,
                     width=0.004)
        figlib.finish_rendulic(a, legend=False)
        a.set_title("a) load-unload probes: loaded strains; arrows: strain left after unloading", fontsize=9)
        figlib.legend_below(a, ncol=2)
        # b) magnitudes, parallel against load-unload
        b = ax[1]
        b.plot(alpha, norm(pc_par), "o-", color="tab:red", label="plastic crushing, parallel (ref - ep)")
        b.plot(alpha, norm(pc_lu), "x--", color="darkred", ms=7, label="plastic crushing, load-unload (eq 13)")
        b.plot(alpha, norm(pu_par), "s-", color="tab:blue", mfc="none", label="plastic uncrushable, parallel (ep - e)")
        b.plot(alpha, norm(r_ep), "+--", color="navy", ms=8, label="plastic uncrushable, load-unload residual")
        b.set_xlim(0, 360), b.set_xticks(range(0, 361, 45)), b.set_xlabel(xlabel)
        figlib.power_label(b, "y", r"$|\Delta\varepsilon^p|$")
        b.set_title("b) plastic strain magnitude", fontsize=9)
        figlib.legend_below(b, ncol=1)
        # c) directions where the crushing strain matters
        c = ax[2]
        big = norm(pc_par) > 0.1 * max(np.nanmax(norm(pc_par)), 1e-300)
        c.plot(alpha[big], direction(pc_par)[big], "o", color="tab:red", label="plastic crushing, parallel")
        c.plot(alpha[big], direction(pc_lu)[big], "x", color="darkred", ms=8, label="plastic crushing, load-unload")
        c.set_xlim(0, 360), c.set_ylim(0, 360), c.set_xticks(range(0, 361, 45)), c.set_yticks(range(0, 361, 90))
        c.set_xlabel(xlabel), c.set_ylabel(r"direction of $\Delta\varepsilon^{pc}$ [deg]")
        c.set_title(r"c) flow direction (probes with $|\Delta\varepsilon^{pc}|$ > 10 % of the largest)", fontsize=9)
        figlib.legend_below(c, ncol=1)
        figlib.save_png(fig, os.path.join(out, "fig08_load_unload.png"), meta)
        plt.close(fig)

    if pure:
        cols["abs_de_ref"] = norm(ref)
        # variants: (tag, label, marker, colour); the initial-state one first (the columns of older tables)
        variants = [v for v in (("pure", "pure crushing (initial state)", "x", "k"),
                                ("pure_probed", r"pure crushing (at $\sigma + \Delta\sigma$)", "+", "tab:green"))
                    if figlib.has(met, f"de_r_{v[0]}")]
        fig, ax = plt.subplots(1, 2, figsize=(10.5, 4.8))
        a = ax[0]
        a.plot(*closed(ep).T, "^--", color="tab:blue", ms=3, lw=1, label="elasto-plastic (no crushing)")
        a.plot(*closed(ref).T, "s-", color="tab:red", ms=4, lw=1.2, label="reference probe")
        b = ax[1]
        b.plot(alpha, norm(ref - ep), "o-", color="tab:red", label="parallel: |ref - ep|")
        for tag, label, mk, colour in variants:
            p = rz(met, tag)[j]
            s = ep + p
            sfx = "" if tag == "pure" else "_probed"
            cols.update({f"abs_de_ep_plus_{tag}": norm(s), f"eq15_error{sfx}": norm(ref - s) / np.where(norm(ref) > 0, norm(ref), np.nan),
                         f"dir_de_{tag}_deg": direction(p),
                         f"events_{tag}": met[f"events_{tag}"][j] if figlib.has(met, f"events_{tag}") else np.full(len(j), np.nan)})
            a.plot(*closed(s).T, mk + ":", color=colour, ms=6, lw=1, label="elasto-plastic + " + label)
            b.plot(alpha, norm(p), mk + "--", color=colour, ms=7, label=label)
        figlib.finish_rendulic(a, legend=False)
        a.set_title(r"a) eq 15: $\Delta\varepsilon$ vs $\Delta\varepsilon^{ep} + \Delta\varepsilon^{pc}$ (pure crushing)", fontsize=9)
        figlib.legend_below(a, ncol=2)
        b.set_xlim(0, 360), b.set_xticks(range(0, 361, 45)), b.set_xlabel(xlabel)
        figlib.power_label(b, "y", r"$|\Delta\varepsilon^{pc}|$")
        b.set_title("b) plastic-crushing magnitude: parallel probes and pure crushing", fontsize=9)
        figlib.legend_below(b, ncol=1)
        figlib.save_png(fig, os.path.join(out, "fig09_pure_crushing.png"), meta)
        plt.close(fig)

    path = os.path.join(out, "methods_comparison.csv")
    pd.DataFrame(cols).to_csv(path, index=False, float_format="%.6g")
    print(f"wrote {out}/" + ", ".join(n for n, ok in (("fig08_load_unload.png", lu), ("fig09_pure_crushing.png", pure)) if ok)
          + ", methods_comparison.csv")


if __name__ == "__main__":
    main()
