"""Shared helpers of the paper_figures scripts (not a figure): reading crushprobe's results tables, Rendulic
angles, the truncated-cosine fit model and the response-envelope drawing used by Fig. 6 and Fig. 17.

crushprobe's tables (solver/io/results_table.cpp, docs/outputs.md) are read by crushprobe_io.py: a CSV with one
header line (values %.17g, NaN as 'nan') and a JSON sidecar with the attributes and units."""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import crushprobe_io  # noqa: E402

# Rendulic plane (paper eqs 8-10): de_r = sqrt(2) de_x, alpha = atan2(de_z, de_r) in [0, 360).
# Purely volumetric: de_x = de_z -> alpha = atan(1/sqrt 2); purely deviatoric: de_z + 2 de_x = 0.
VOLUMETRIC_DEG = (math.degrees(math.atan2(1.0, math.sqrt(2.0))), math.degrees(math.atan2(1.0, math.sqrt(2.0))) + 180)
DEVIATORIC_DEG = (180 - math.degrees(math.atan(math.sqrt(2.0))), 360 - math.degrees(math.atan(math.sqrt(2.0))))


def read_table(path):
    """(structured array, {attr: value}) of a crushprobe table (crushprobe_io.read_array); always at least 1-D."""
    return crushprobe_io.read_array(path)


def has(d, *names):
    return all(n in (d.dtype.names or ()) for n in names)


def angle_deg(y, x):
    """atan2 mapped to [0, 360), as crushprobe's angle_deg."""
    return np.mod(np.degrees(np.arctan2(y, x)), 360.0)


def truncated_cosine(alpha_deg, A, a0_deg, B):
    """Paper Fig. 7 fit (Calvetti et al. 2003): y = max(0, A cos(alpha - alpha0) + B)."""
    return np.maximum(0.0, A * np.cos(np.radians(alpha_deg - a0_deg)) + B)


def fit_truncated_cosine(alpha_deg, y):
    """Least-squares (A, alpha0_deg, B) of y = max(0, A cos(alpha - alpha0) + B), as crushprobe's summary
    (probes/envelope.cpp, GSL): a scan over alpha0 with linear least squares in (A, B) on the model's support for
    the start, then nonlinear least squares of the truncated model itself (scipy); for components crushprobe's
    summary does not fit (e.g. the total plastic strain)."""
    from scipy.optimize import least_squares
    ok = np.isfinite(alpha_deg) & np.isfinite(y)
    a, y = np.radians(alpha_deg[ok]), y[ok]
    if len(y) < 4 or not np.any(y > 0):
        return None
    # Global start: for every alpha0 on a 1-degree grid and every support arc |alpha - alpha0| <= theta (theta
    # through the sorted distances), linear least squares in (A, B) on the arc, scored by the residual of the
    # truncated model on all points. (An active set iterated from the model's support can stall in a local
    # minimum; keeping every y > 0 active, as before, made the fit a plain cosine for any norm data.)
    best = None
    for a0 in np.radians(np.arange(0.0, 360.0, 1.0)):
        c = np.cos(a - a0)
        order = np.argsort(-c)
        for k in range(2, len(y) + 1):
            active = order[:k]
            M = np.column_stack([c[active], np.ones(k)])
            (A, B), *_ = np.linalg.lstsq(M, y[active], rcond=None)
            if A <= 0:
                continue
            r = np.sum((np.maximum(0, A * c + B) - y) ** 2)
            if best is None or r < best[0]:
                best = (r, A, a0, B)
    if best is None:
        return None
    _, A, a0, B = best
    res = least_squares(lambda p: np.maximum(0, p[0] * np.cos(a - p[1]) + p[2]) - y, [A, a0, B], method="lm")
    A, a0, B = res.x
    if A < 0:  # the same curve with the phase turned by 180 degrees
        A, a0 = -A, a0 + math.pi
    return A, math.degrees(a0) % 360.0, B


def convention_label(attrs):
    """x-axis label of the stress-probe direction, from the table's angle_convention comment."""
    conv = attrs.get("angle_convention", "rendulic").split()[0] if attrs.get("angle_convention") else "rendulic"
    if conv == "xz":
        return r"$\alpha_{\Delta\sigma}$ [deg] = atan($\Delta\sigma_z/\Delta\sigma_x$) (xz)"
    if conv.startswith("deviatoric"):
        return r"Lode angle $\theta_{\Delta\sigma}$ [deg] at fixed p (0: axial compression)"
    return r"$\alpha_{\Delta\sigma}$ [deg] = atan($\Delta\sigma_z/\Delta\sigma_r$), $\Delta\sigma_r=\sqrt{2}\Delta\sigma_x$"


def _closed(v):
    v = np.asarray(v, dtype=float)
    return np.append(v, v[:1])


def draw_envelopes(ax, d, ms=3, arrows=True, legend=True):
    """Response envelopes (elastic, elasto-plastic, elasto-plastic-crushable) and the plastic increments of one
    table on one axis, in the strain Rendulic plane. Missing models are skipped; NaN rows leave gaps."""
    order = np.argsort(d["alpha_sigma_deg"]) if has(d, "alpha_sigma_deg") else slice(None)
    # Distinct line styles, and the non-crushable envelope drawn last and dashed, so that where it coincides with
    # the crushable one (no crushing) both stay visible.
    for tag, label, style, zo in (("e", "elastic", dict(color="k", ls="-", marker="o"), 2),
                                  ("ref", "elasto-plastic-crushable", dict(color="tab:red", ls="-", marker="s"), 3),
                                  ("ep", "elasto-plastic (no crushing)", dict(color="tab:blue", ls="--", marker="^"), 4)):
        if has(d, "de_r_" + tag, "de_z_" + tag):
            ax.plot(_closed(d["de_r_" + tag][order]), _closed(d["de_z_" + tag][order]), ms=ms, lw=1, label=label,
                    zorder=zo, mfc="none" if tag == "ep" else None, **style)
    if has(d, "de_r_ref", "de_z_ref"):
        bad = flagged_rows(d) & np.isfinite(d["de_r_ref"]) & np.isfinite(d["de_z_ref"])
        faulted = faulted_rows(d)
        if faulted.any():  # no strain to draw: named in the legend by their stress direction
            angles = ", ".join(f"{a:g}" for a in d["alpha_sigma_deg"][faulted]) if has(d, "alpha_sigma_deg") else ""
            ax.plot([], [], "x", color="k", label=f"faulted probe ({faulted.sum()}): alpha = {angles} deg")
        if bad.any():
            ax.plot(d["de_r_ref"][bad], d["de_z_ref"][bad], "o", ms=9, mfc="none", mec="tab:red", mew=1.2, zorder=5,
                    label=f"flagged probe ({bad.sum()})")
    for tag, label, c in (("pu", "plastic uncrushable", "tab:cyan"), ("pc", "plastic crushing", "tab:orange")):
        if not has(d, "de_r_" + tag, "de_z_" + tag):
            continue
        r, z = d["de_r_" + tag], d["de_z_" + tag]
        if arrows:
            for ri, zi in zip(r, z):
                if np.isfinite(ri) and np.isfinite(zi) and (ri or zi):
                    ax.annotate("", xy=(ri, zi), xytext=(0, 0), arrowprops=dict(arrowstyle="->", color=c, lw=0.8))
        ax.plot(r, z, "d" if tag == "pu" else "v", color=c, ms=ms, label=label)
    finish_rendulic(ax, legend)


def finish_rendulic(ax, legend=True):
    """Square symmetric limits, the purely deviatoric/volumetric directions, axis labels."""
    vals = []
    for line in ax.get_lines():
        vals += [np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)]
    vals += [np.array(ax.get_xlim()), np.array(ax.get_ylim())]
    v = np.abs(np.concatenate(vals))
    v = v[np.isfinite(v)]
    lim = 1.1 * max(1e-12, v.max() if v.size else 1e-12)
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    t = np.linspace(-lim, lim, 2)
    ax.plot(t, -t * math.sqrt(2), ":", color="grey", lw=0.8, label="purely deviatoric")
    ax.plot(t, t / math.sqrt(2), "--", color="grey", lw=0.8, label="purely volumetric")
    ax.axhline(0, color="grey", lw=0.4)
    ax.axvline(0, color="grey", lw=0.4)
    ax.set_aspect("equal")
    power_label(ax, "x", r"$\Delta\varepsilon_r = \sqrt{2}\,\Delta\varepsilon_x$")
    power_label(ax, "y", r"$\Delta\varepsilon_z$")
    if legend:
        legend_below(ax)


# Paper Table 2 ("Initial conditions of the numerical samples", oedometric path; /work/shared/model-parameters.md
# §2 and the seed text): particles by generation, crushing events (1st + 2nd generation), stresses [MPa],
# porosity. The paper gives no I_G or mass lost in this table.
PAPER_TABLE2 = [
    # sample, point, N0, N, 1st gen, 2nd gen, 3rd gen, events, sz, sx, sy, n
    ("small", "A", 4389, 4675, 4367, 308, 0, 22, 31.5, 10.0, 10.0, 0.336),
    ("mid", "A", 10397, 13231, 10180, 3037, 14, 218, 31.5, 11.1, 11.3, 0.319),
    ("large", "A", 35083, 40361, 34679, 5654, 28, 406, 31.5, 12.0, 12.0, 0.324),
    ("mid", "B", 10397, 21785, 9583, 11334, 868, 876, 50.0, 22.0, 22.0, 0.268),
    ("mid", "C", 10397, 21785, 9583, 11334, 868, 876, 31.5, 20.0, 20.0, 0.281),
]
TABLE2_FIELDS = ("N0", "N", "gen1", "gen2", "gen3", "events", "sz", "sx", "sy", "n")


def save_png(fig, path, metadata=None, dpi=130):
    """Save a figure as PNG with its provenance in the PNG text chunks (not as a footer on the plot)."""
    meta = {"Software": "crushprobe paper_figures (matplotlib)"}
    meta.update({k: str(v) for k, v in (metadata or {}).items()})
    fig.savefig(path, dpi=dpi, metadata=meta, bbox_inches="tight")


def power_label(ax, which, label):
    """Axis label with the power of ten written in it ("Δε_z [×10⁻³]") instead of matplotlib's offset text in the
    corner; call after the limits are final. Leaves the label alone for values from 0.1 to 999 (ticks of up to
    three digits); from 1e-2 down the ticks would need four or more ("-0.0075") and crowd the axis."""
    lo, hi = ax.get_xlim() if which == "x" else ax.get_ylim()
    m = max(abs(lo), abs(hi))
    n = int(math.floor(math.log10(m))) if m > 0 else 0
    axis = ax.xaxis if which == "x" else ax.yaxis
    if -1 <= n <= 2:
        axis.set_label_text(label)
        return
    axis.set_major_formatter(matplotlib_ticker().FuncFormatter(lambda v, _: f"{v / 10 ** n:g}"))
    axis.set_label_text(f"{label} [×10$^{{{n}}}$]")


def matplotlib_ticker():
    import matplotlib.ticker
    return matplotlib.ticker


def flagged_rows(d):
    """Boolean mask of the probes to mark as flagged: a model not equilibrated or overshot, or an avalanche
    (more than 1 % of the grains broken), where the table has those columns."""
    bad = np.zeros(len(d), dtype=bool)
    for tag in ("ref", "ep", "e"):
        if has(d, "equilibrated_" + tag):
            bad |= d["equilibrated_" + tag] == 0
        if has(d, "overshoot_" + tag):
            bad |= d["overshoot_" + tag] != 0
    if has(d, "avalanche_ref"):
        bad |= d["avalanche_ref"] != 0
    return bad


def faulted_rows(d):
    """Boolean mask of the campaign probes that stopped with a diagnosed fault (faulted_<tag> = 1 in any model):
    their strains are NaN (tables/faulted_tasks.csv has the diagnoses)."""
    bad = np.zeros(len(d), dtype=bool)
    for tag in ("ref", "ep", "e"):
        if has(d, "faulted_" + tag):
            bad |= d["faulted_" + tag] != 0
    return bad


def legend_below(ax, ncol=2, fontsize=7):
    """Legend under the axis, off the data."""
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=ncol, fontsize=fontsize, frameon=False)
