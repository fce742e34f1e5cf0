#!/usr/bin/python3
"""Synthetic crushprobe outputs for testing the figure scripts (not a figure of the paper): files with the
exact names, comment headers and columns crushprobe writes (probes/envelope.cpp Envelope::table and ::summary,
probes/paths.cpp run_oedometer and Table2Row::format, probes/campaign.cpp campaign_table), filled with a toy
elastic + two-mechanism plastic response shaped like the paper's point A (crushing flow at ~105 deg,
uncrushable flow near purely deviatoric, no plastic strain around 250 deg). Used by tests/test_figures.sh.
Usage: /usr/bin/python3 synthetic.py OUTDIR
  writes OUTDIR/env/envelope.csv, env/envelope_summary.csv, dev/envelope.csv + envelope_summary.csv (a
  deviatoric-plane envelope), small/oedometer_path.csv, mid/oedometer_path.csv,
  tables/<state>__<study>.csv (4 states x 1 study), table2.txt (`crushprobe table2` text) and
  oedometer_stdout.txt (the oedometer job's table)"""
import math
import json
import os
import sys

import numpy as np

SQ2 = math.sqrt(2.0)


def write_table(path, attrs, cols):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    n = len(next(iter(cols.values())))
    # as solver/io/results_table.cpp writes format 2: one header line, the attributes in a JSON sidecar
    with open(path[:-4] + ".json", "w", encoding="utf-8") as f:
        json.dump({"attributes": dict(attrs, format="crushprobe-table", format_version="2"),
                   "columns": [{"name": c, "unit": "", "type": "float64", "description": ""} for c in cols]}, f)
    with open(path, "w", encoding="utf-8") as f:
        f.write(",".join(cols) + "\n")
        for i in range(n):
            f.write(",".join(v[i] if isinstance(v[i], str) else f"{float(v[i]):.17g}" for v in cols.values()) + "\n")


def unit(deg):
    return np.array([math.cos(math.radians(deg)), math.sin(math.radians(deg))])


def toy_envelope(ndir=16, loading_deg=45.0, scale=1.0, nan_row=False):
    """Columns of Envelope::table for a toy material; strains as (r, z) in the Rendulic plane."""
    alpha = np.arange(ndir) * 360.0 / ndir
    ds = 1e4 * np.column_stack([np.cos(np.radians(alpha)) / SQ2, np.sin(np.radians(alpha))])  # (dsx, dsz)
    # Elastic compliance on (dsx, dsz) -> (dex, dez); strains compression positive.
    C = np.array([[2.0e-9, -0.5e-9], [-0.5e-9, 1.2e-9]])
    de_e = ds @ C.T
    load = np.cos(np.radians(alpha - (loading_deg + 60.0)))
    m_pu = scale * np.maximum(0.0, 3e-6 * load + 0.4e-6)
    m_pc = scale * np.maximum(0.0, 9e-6 * load - 3e-6)
    rz = lambda m, deg: m[:, None] * unit(deg)[None, :]
    pu_rz, pc_rz = rz(m_pu, 122.0), rz(m_pc, 105.0)
    # Back to (dex, dez): de_r = sqrt(2) de_x.
    to_xz = lambda v: np.column_stack([v[:, 0] / SQ2, v[:, 1]])
    de_ep = de_e + to_xz(pu_rz)
    de_ref = de_ep + to_xz(pc_rz)
    cols = {"alpha_sigma_deg": alpha, "dsigma_x": ds[:, 0], "dsigma_z": ds[:, 1]}
    events = {"ref": np.round(m_pc / 1e-6), "ep": 0 * alpha, "e": 0 * alpha}
    for tag, de in (("ref", de_ref), ("ep", de_ep), ("e", de_e)):
        cols["de_x_" + tag] = de[:, 0]
        cols["de_y_" + tag] = de[:, 0]
        cols["de_z_" + tag] = de[:, 1]
        cols["de_r_" + tag] = SQ2 * de[:, 0]
        cols["alpha_de_" + tag + "_deg"] = np.mod(np.degrees(np.arctan2(de[:, 1], SQ2 * de[:, 0])), 360)
        cols["events_" + tag] = events[tag]
        cols["mass_lost_" + tag] = events[tag] * 1e-5
        cols["equilibrated_" + tag] = np.ones(ndir)
        cols["overshoot_" + tag] = np.zeros(ndir)
        cols["steps_" + tag] = 4500 + 100 * events[tag]
    # The energy ledger's columns (probe.energy_ledger): a toy balance that closes to 1e-4.
    work = {"ref": 3e-6 * (1 + load), "ep": 1e-6 * (1 + load), "e": 0.8e-6 * load}
    for tag in ("ref", "ep", "e"):
        w = work[tag]
        fr = 0.2 * np.abs(w) * (tag != "e")
        dm = 0.1 * np.abs(w)
        cr = events[tag] * 1e-7
        dE = w - fr - dm - cr
        for name, v in (("work", w), ("d_elastic", dE), ("d_kinetic", 0 * w), ("friction", fr), ("damping", dm),
                        ("crushing", cr), ("tangential_history", 0 * w), ("dissipated", fr + dm + cr),
                        ("efficiency", dE / w), ("closure", 1e-4 + 0 * w)):
            cols[name + "_" + tag] = v
    cols["dissipated_pc"] = cols["dissipated_ref"] - cols["dissipated_ep"]
    cols["de_r_pu"], cols["de_z_pu"] = pu_rz[:, 0], pu_rz[:, 1]
    cols["de_r_pc"], cols["de_z_pc"] = pc_rz[:, 0], pc_rz[:, 1]
    if nan_row:  # a probe that failed: crushprobe writes nan
        for k in cols:
            if k != "alpha_sigma_deg":
                cols[k][3] = np.nan
    fits = [(None, None), (None, None), (3e-6, 0.4e-6), (9e-6, -3e-6)]
    return cols, fits, loading_deg + 60.0


ENV_ATTRS = {"angle_convention": "rendulic (rendulic: alpha = atan(dz/dr), dr = sqrt(2) dx, paper eqs 9-10; "
                                 "xz: atan(dz/dx))",
             "damping": "0.6", "density_scale": "1", "strain_sign": "compression positive",
             "crushing": "sigma_lim0=5e8 m=10 var=0.35 split=14"}


def write_envelope(out):
    cols, fits, a0 = toy_envelope(nan_row=True)
    write_table(os.path.join(out, "env", "envelope.csv"), ENV_ATTRS, cols)
    names = ["total", "elastic", "plastic_uncrushable", "plastic_crushing"]
    s = {k: [] for k in ("component", "fit_A", "fit_A_err", "fit_alpha0_deg", "fit_alpha0_err_deg", "fit_B",
                         "fit_B_err", "flow_direction_deg", "flow_scatter_deg", "flow_probes_used")}
    flows = [np.nan, np.nan, 122.0, 105.0]
    for k in range(4):
        A, B = fits[k]
        s["component"].append(k)
        s["fit_A"].append(A if A is not None else np.nan)
        s["fit_A_err"].append(0.0)
        s["fit_alpha0_deg"].append(a0 if A is not None else np.nan)
        s["fit_alpha0_err_deg"].append(0.0)
        s["fit_B"].append(B if B is not None else np.nan)
        s["fit_B_err"].append(0.0)
        s["flow_direction_deg"].append(flows[k])
        s["flow_scatter_deg"].append(2.0)
        s["flow_probes_used"].append(8)
    write_table(os.path.join(out, "env", "envelope_summary.csv"), {f"component_{k}": names[k] for k in range(4)}, s)


# The deviatoric plane (probes/deviatoric.hpp): e1 = (-1,-1,2)/sqrt(6) (theta 0: axial compression), e2 = (1,-1,0)/sqrt(2).
E1 = np.array([-1.0, -1.0, 2.0]) / math.sqrt(6.0)
E2 = np.array([1.0, -1.0, 0.0]) / SQ2


def dev_unit(deg):
    t = np.radians(np.atleast_1d(deg))[:, None]
    return np.cos(t) * E1[None, :] + np.sin(t) * E2[None, :]


def write_deviatoric_envelope(out, ndir=12):
    """envelope.csv + envelope_summary.csv of an envelope job with envelope.plane = "deviatoric" (Envelope::table,
    summary_rows): a transversely isotropic elastic compliance, an uncrushable mechanism flowing at theta 20 deg
    (slightly contractant) and a crushing one at theta 5 deg (strongly contractant), both active near axial
    compression (theta 0) and off around 180 deg."""
    theta = np.arange(ndir) * 360.0 / ndir
    ds = 2e5 * dev_unit(theta)
    C = np.array([[2.0e-11, -0.6e-11, -0.6e-11], [-0.6e-11, 2.0e-11, -0.6e-11], [-0.6e-11, -0.6e-11, 1.8e-11]])
    de_e = ds @ C.T
    m_pu = np.maximum(0.0, 3e-6 * np.cos(np.radians(theta - 10.0)) + 0.5e-6)
    m_pc = np.maximum(0.0, 9e-6 * np.cos(np.radians(theta)) - 4e-6)
    vec = lambda m, deg, vol: m[:, None] * (dev_unit(deg) + vol / 3.0)
    pu, pc = vec(m_pu, 20.0, 0.2), vec(m_pc, 5.0, 0.6)
    de = {"e": de_e, "ep": de_e + pu, "ref": de_e + pu + pc, "pu": pu, "pc": pc}
    cols = {"theta_sigma_deg": theta, "dsigma_x": ds[:, 0], "dsigma_y": ds[:, 1], "dsigma_z": ds[:, 2],
            "dsigma_mean": ds.sum(axis=1) / 3}
    events = {"ref": np.round(m_pc / 1e-6), "ep": 0 * theta, "e": 0 * theta}
    for tag in ("ref", "ep", "e"):
        for k, ax in enumerate("xyz"):
            cols[f"de_{ax}_{tag}"] = de[tag][:, k]
        cols["events_" + tag] = events[tag]
        cols["equilibrated_" + tag] = np.ones(ndir)
        cols["overshoot_" + tag] = np.zeros(ndir)
    for tag, v in de.items():
        d1, d2 = v @ E1, v @ E2
        cols["de_d1_" + tag], cols["de_d2_" + tag] = d1, d2
        cols["de_dev_" + tag] = np.hypot(d1, d2)
        cols["theta_de_" + tag + "_deg"] = np.mod(np.degrees(np.arctan2(d2, d1)), 360)
        cols["de_vol_" + tag] = v.sum(axis=1)
    conv = ("deviatoric: theta = atan2(v.e2, v.e1), e1 = (-1,-1,2)/sqrt(6), e2 = (1,-1,0)/sqrt(2), strains compression "
            "positive; theta 0: axial (z) compression at fixed p (Rendulic alpha 125.26), 120: x compression, 240: y "
            "compression, 180: axial extension; vol = x + y + z")
    attrs = dict(ENV_ATTRS, angle_convention=conv, plane="deviatoric")
    write_table(os.path.join(out, "dev", "envelope.csv"), attrs, cols)
    names = ["total", "elastic", "plastic_uncrushable", "plastic_crushing"]
    s = {k: [] for k in ("component", "fit_A", "fit_A_err", "fit_alpha0_deg", "fit_alpha0_err_deg", "fit_B",
                         "fit_B_err", "flow_direction_deg", "flow_scatter_deg", "flow_probes_used", "flow_vol_ratio")}
    fits = [(np.nan, np.nan, np.nan), (np.nan, np.nan, np.nan), (3e-6, 10.0, 0.5e-6), (9e-6, 0.0, -4e-6)]
    for k, tag in enumerate(("ref", "e", "pu", "pc")):
        d1, d2, vol = cols["de_d1_" + tag], cols["de_d2_" + tag], cols["de_vol_" + tag]
        m = np.hypot(d1, d2)
        used = m >= 0.1 * m.max()
        s["component"].append(k)
        for name, v in zip(("fit_A", "fit_alpha0_deg", "fit_B"), fits[k]):
            s[name].append(v)
        for name in ("fit_A_err", "fit_alpha0_err_deg", "fit_B_err", "flow_scatter_deg"):
            s[name].append(0.0)
        s["flow_direction_deg"].append(float(np.mod(np.degrees(np.arctan2(d2[used].sum(), d1[used].sum())), 360)))
        s["flow_probes_used"].append(int(used.sum()))
        s["flow_vol_ratio"].append(float(vol[used].sum() / m[used].sum()))
    write_table(os.path.join(out, "dev", "envelope_summary.csv"),
                dict({f"component_{k}": names[k] for k in range(4)}, plane="deviatoric", angle_convention=conv), s)


def write_oedometer(out):
    for folder, k0, n_end in (("small", 0.31, 0.336), ("mid", 0.36, 0.319)):
        sz = np.concatenate([np.geomspace(1e6, 31.5e6, 60), np.full(10, 31.5e6), np.geomspace(31.5e6, 50e6, 30),
                             np.full(10, 50e6), np.geomspace(50e6, 31.5e6, 20), np.full(10, 31.5e6)])
        peak = np.maximum.accumulate(sz)
        k = k0 + 0.08 * np.log(peak / 1e6) / np.log(50) + 0.3 * (1 - sz / peak)
        sx = k * sz
        n = 0.42 - (0.42 - n_end) * np.log(peak / 1e6) / np.log(31.5) + 0.01 * (1 - sz / peak)
        events = np.round(800 * (np.maximum(peak - 10e6, 0) / 40e6) ** 2)
        cols = {"sz": sz, "sx": sx, "sy": sx * 1.01, "porosity": n, "events": events,
                "grading_index": 0.05 + events / 2000, "particles": 10397 + 13 * events, "ez": np.cumsum(1e-4 * np.ones(len(sz)))}
        write_table(os.path.join(out, folder, "oedometer_path.csv"), {"density_scale": "1"}, cols)


HEADER = ("point      N0        N   1st gen   2nd gen   3rd gen  events   sz[MPa] sx[MPa] sy[MPa]  sx/sz      n   n_mc"
          "      I_G  mass lost")


def row(point, n0, n, g, events, sz, sx, sy, por, ig, lost):
    return (f"{point:<6} {n0:>6} {n:>8} {g[0]:>9} {g[1]:>9} {g[2]:>9} {events:>7} {sz:>9.2f} {sx:>7.2f} {sy:>7.2f} "
            f"{0.5 * (sx + sy) / sz:>6.3f} {por:>7.3f} {por - 0.01:>6.3f} {ig:>7.3f} {lost:>8.3f}%")


def write_table2(out):
    rows = [("A", 10397, 12998, (10197, 2788, 13), 200, 31.5, 11.0, 11.2, 0.322, 0.08, 1.2),
            ("B", 10397, 21400, (9600, 11000, 800), 846, 50.0, 21.5, 21.8, 0.270, 0.21, 4.9),
            ("C", 10397, 21400, (9600, 11000, 800), 846, 31.5, 19.5, 19.8, 0.283, 0.21, 4.9)]
    with open(os.path.join(out, "table2.txt"), "w") as f:
        f.write(f"{'checkpoint':<24}{HEADER}\n")
        for r in rows:
            f.write(f"{'point_' + r[0] + '.h5':<24}{row(*r)}\n")
    with open(os.path.join(out, "oedometer_stdout.txt"), "w") as f:
        f.write("[oedometer] point A (31.5 MPa): target reached / equilibrium; 12 s\n")
        f.write(f"{'':<8}{HEADER}   wall-clock\n")
        for r in rows:
            f.write(f"{'mid':<8}{row(*r)}   {12:.0f} s\n")


def write_campaign(out):
    for state, eta_deg, scale in (("eta0_IG1", 45.0, 1.0), ("eta0.3_IG1", 53.0, 0.8), ("eta0.75_IG1", 63.0, 0.6),
                                  ("eta1_IG1", 68.0, 0.4)):
        cols, _, _ = toy_envelope(ndir=12, loading_deg=eta_deg, scale=scale)
        cols["dsigma_y"] = cols["dsigma_x"]
        attrs = {"campaign": "synthetic.toml", "state": f"{state} (states/{state}.h5)", "study": "split14",
                 "angle_convention": "rendulic (rendulic: alpha = atan(dz/dr), dr = sqrt(2) dx, paper eqs 9-10)",
                 "strain_sign": "compression positive"}
        write_table(os.path.join(out, "tables", f"{state}__split14.csv"), attrs, cols)


def write_probe_outputs(out):
    """probe_histories.csv and probe_crushing_events.csv of an envelope job (app/jobs.cpp), proximity_A.csv of an
    oedometric point (probes/paths.cpp write_proximity) and triaxial.csv (probes/triaxial.cpp)."""
    rng = np.random.default_rng(1)
    h = {k: [] for k in ("alpha_sigma_deg", "model", "time", "sx", "sy", "sz", "events")}
    for alpha in (0.0, 125.26):
        for model in (0, 1, 2):
            t = np.linspace(0, 2e-3, 40)
            for i, ti in enumerate(t):
                h["alpha_sigma_deg"].append(alpha), h["model"].append(model), h["time"].append(ti)
                h["sx"].append(11e6 - 1.1e5 * min(1, i / 10)), h["sy"].append(11e6 - 1.1e5 * min(1, i / 10))
                h["sz"].append(31.5e6 + 3.1e5 * min(1, i / 10) + 2e4 * math.sin(i))
                h["events"].append(0 if model else min(5, i // 6))
    write_table(os.path.join(out, "env", "probe_histories.csv"), {"model": "0 reference, 1 non-crushable, 2 elastic"}, h)
    ev = {"alpha_sigma_deg": [125.26] * 5, "order": [1, 2, 3, 4, 5], "step": [800, 900, 1500, 1600, 2600],
          "time": [2.6e-5, 2.9e-5, 4.8e-5, 5.1e-5, 8.3e-5], "id": [17, 903, 44, 5120, 77], "generation": [0, 0, 0, 1, 0],
          "x": rng.uniform(0, 4e-3, 5), "y": rng.uniform(0, 4e-3, 5), "z": rng.uniform(0, 4e-3, 5),
          "radius": [1.2e-4] * 5, "force": [2.0] * 5, "limit_force": [1.99] * 5, "mass_lost": [1e-8] * 5}
    write_table(os.path.join(out, "env", "probe_crushing_events.csv"),
                {"box_lo": "0 0 0", "box_hi": "0.004 0.004 0.004", "grains": "13257"}, ev)
    d = np.sort(rng.exponential(0.05, 2000))
    prox = {"id": np.arange(2000), "d": d, "ratio": 1 / (1 + d), "radius": np.full(2000, 1e-4),
            "generation": np.zeros(2000), "x": rng.uniform(0, 4e-3, 2000), "y": rng.uniform(0, 4e-3, 2000),
            "z": rng.uniform(0, 4e-3, 2000)}
    write_table(os.path.join(out, "mid", "proximity_A.csv"), {}, prox)
    ea = np.linspace(0, 0.2, 80)
    q = 1e5 * (1.6 * (1 - np.exp(-ea / 0.01)) - 0.4 * np.clip(ea - 0.03, 0, None) / 0.17)
    ev_ = 0.01 * (1 - np.exp(-ea / 0.005)) - 0.1 * np.clip(ea - 0.01, 0, None)
    tx = {"ea": ea, "ev": ev_, "q": q, "p": 1e5 + q / 3, "s1": 1e5 + q, "s3": np.full(80, 1e5), "q_over_p": q / (1e5 + q / 3),
          "phi_mob_deg": np.degrees(np.arcsin(q / (2e5 + q))), "porosity": 0.38 + ev_ * 0, "events": np.zeros(80)}
    write_table(os.path.join(out, "tx", "triaxial.csv"), {"relative_density": "0.7"}, tx)
    dd = 4e-4 * np.logspace(-3, 0, 200)
    for name, lost in (("start", 0.0), ("A", 0.015), ("B", 0.06)):
        ret = np.clip((np.log(dd / 1e-4) / np.log(4)), 0, 1)
        gsd = {"d": dd, "passing": lost * np.minimum(1, dd / 1e-4) ** 0.5 + (1 - lost) * ret, "passing_retained": ret,
               "passing_limit": np.minimum(1, dd / 4e-4) ** 0.5}
        write_table(os.path.join(out, "mid", f"gsd_{name}.csv"),
                    {"grading_index": f"{0.72 + lost:.3f}", "lost_mass_fraction": f"{lost}", "fractal_D": "2.5"}, gsd)


def write_campaign_outputs(out):
    """A prepared campaign's folder (probes/campaign.cpp prepare_states, write_states_table, campaign_summary):
    camp/paths/<state>.csv of two radial paths (B0 continues A0's), camp/tables/states.csv and
    campaign_summary.csv; and the tables of the methods and split campaigns at one state (lu_ref, lu_ep, pure;
    ref under splits 57 and delete) at the directions of env/envelope.csv."""
    states = []
    for eta, names in ((0.0, ("A0", "B0")), (0.75, ("A075",))):
        p = 1e6 * 1.05 ** np.arange(60)
        ig = 0.72 + 0.1 / (1 + np.exp(-(np.log(p) - np.log(30e6)) * 2))
        n = 10397 + (400 * (ig - 0.72) / 0.1 * 40).astype(int)
        for k, name in enumerate(names):
            stop = 35 + 15 * k
            rows = {"stage": ["confined"] + ["radial"] * (stop - 1) + ["hold"], "increment": list(range(stop)) + [stop - 1],
                    "p": list(p[:stop]) + [p[stop - 1]], "q": list(eta * p[:stop]) + [eta * p[stop - 1]],
                    "grading_index": list(ig[:stop]) + [ig[stop - 1]], "particles": list(n[:stop]) + [n[stop - 1]]}
            write_table(os.path.join(out, "camp", "paths", f"{name}.csv"), {"state": name, "eta": f"{eta:g}"}, rows)
            states.append((name, eta, p[stop - 1], eta * p[stop - 1], ig[stop - 1], n[stop - 1]))
    st = {"state_name": [x[0] for x in states], "eta_path": [x[1] for x in states], "q_over_p": [x[1] for x in states],
          "grading_index": [x[4] for x in states], "p": [x[2] for x in states], "q": [x[3] for x in states],
          "dsigma": [0.01 * x[2] * (1 + 2 * x[1] / 3) for x in states], "particles": [x[5] for x in states],
          "events": [(x[5] - 10397) // 13 for x in states], "porosity_mc": [0.3 - 0.1 * (x[4] - 0.72) for x in states],
          "particles_gen1": [10397 - (x[5] - 10397) // 13 for x in states],
          "particles_gen2": [14 * ((x[5] - 10397) // 13) for x in states], "particles_gen3": [0 for x in states]}
    write_table(os.path.join(out, "camp", "tables", "states.csv"), {"campaign": "synthetic"}, st)
    summ = {"state": [], "study": [], "component": [], "fit_A": [], "fit_B": [], "flow_direction_deg": [], "flow_scatter_deg": [],
            "flow_probes_used": []}
    for i, (_, eta, *_r) in enumerate(states):
        for comp, deg in ((2, 122.0 + 10 * eta), (3, 105.0 + 8 * eta), (4, 112.0 + 9 * eta)):
            amp = {2: 1e-5 * (1 + i) * eta + 1e-7, 3: 3e-5, 4: 3e-5 + 1e-5 * eta}[comp]  # uncrushable grows along a path
            for k, v in zip(summ, (i, 0, comp, amp, -0.2 * amp, deg, 0.5, 6 if comp != 3 or eta > 0 else 0)):
                summ[k].append(v)
    attrs = {f"state_{i}": f"{x[0]} (states/{x[0]}.h5)" for i, x in enumerate(states)}
    write_table(os.path.join(out, "camp", "tables", "campaign_summary.csv"), attrs, summ)
    cols, _, _ = toy_envelope()
    m = {"alpha_sigma_deg": cols["alpha_sigma_deg"]}
    pc = np.column_stack([cols["de_r_ref"] - cols["de_r_ep"], cols["de_z_ref"] - cols["de_z_ep"]])
    pu = np.column_stack([cols["de_r_ep"] - cols["de_r_e"], cols["de_z_ep"] - cols["de_z_e"]])
    for tag, res in (("lu_ref", pc + pu), ("lu_ep", pu)):
        m[f"de_r_{tag}"], m[f"de_z_{tag}"] = cols["de_r_ref" if tag == "lu_ref" else "de_r_ep"], cols["de_z_ref" if tag == "lu_ref" else "de_z_ep"]
        m[f"residual_r_{tag}"], m[f"residual_z_{tag}"] = 1.02 * res[:, 0], 0.98 * res[:, 1]
        m[f"unload_events_{tag}"] = 0 * res[:, 0]
    m["de_r_pure"], m["de_z_pure"], m["events_pure"] = 0.95 * pc[:, 0], 1.03 * pc[:, 1], cols["events_ref"]
    m["de_r_pure_probed"], m["de_z_pure_probed"], m["events_pure_probed"] = 1.01 * pc[:, 0], 0.99 * pc[:, 1], cols["events_ref"]
    write_table(os.path.join(out, "camp", "tables", "A__base.csv"), {"study": "base"}, m)
    for split, f in (("57", 0.97), ("delete", 1.05)):
        t = {"alpha_sigma_deg": cols["alpha_sigma_deg"], "de_r_ref": cols["de_r_ep"] + f * pc[:, 0],
             "de_z_ref": cols["de_z_ep"] + f * pc[:, 1], "events_ref": cols["events_ref"],
             "mass_lost_ref": (1e-4 if split == "57" else 4e-4) * cols["events_ref"]}
        write_table(os.path.join(out, "camp", "tables", f"A__split{split}.csv"), {"study": f"split{split}"}, t)


def main(out):
    write_campaign_outputs(out)
    write_probe_outputs(out)
    write_envelope(out)
    write_deviatoric_envelope(out)
    write_oedometer(out)
    write_table2(out)
    write_campaign(out)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
