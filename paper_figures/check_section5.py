#!/usr/bin/python3
"""Paper §5 observations checked against a Table-4 campaign, with the numbers (issue 11):
 1. the flow direction of each plastic component does not depend on I_G (spread over the states of one eta, where
    the direction is defined: see 4);
 2. the plastic-uncrushable magnitude grows with I_G (at every eta);
 3. at eta = 0 all the plastic strain comes from crushing (share of the uncrushable component);
 4. the crushing flow is closer to the stress path's direction than the uncrushable flow (angle between the flow
    (de_v, de_q) and the path (dp, dq) ~ (1, eta) in the triaxial plane); not judged (n/a) where a component's
    direction is not defined: its flow_scatter_deg above 20 deg (the uncrushable one at eta = 0, a strain of noise);
and two more of §5's list (its points 2): 5. the uncrushable flow is more deviatoric than the crushing flow (larger
atan2(de_q, de_v)); 6. at one I_G level (the states' letter A, B, C) both flows turn more deviatoric as eta grows
(over the states where the direction is defined).
States without rows in the summary (not gathered yet) are left out.
Magnitudes are the peaks of the truncated-cosine fits of campaign_summary.csv (fit_A + fit_B, the largest plastic
strain over the probe directions); directions are its flow_direction_deg (Rendulic) of components 2
(plastic-uncrushable), 3 (plastic-crushing), 4 (total plastic). States are grouped by eta_path of tables/states.csv
and ordered by I_G. Prints a Markdown table and writes it (section5_checks.md) and CAMPAIGN_OUTPUT/tables/section5_checks.csv.
Usage: /usr/bin/python3 check_section5.py CAMPAIGN_OUTPUT [--study N]"""
import argparse
import math
import os
import sys

import pandas as pd

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import crushprobe_io  # noqa: E402
import figlib  # noqa: E402


SCATTER_MAX = 20.0  # deg: a flow direction with more scatter over the probes is not defined (noise)


def vq_deg(alpha_deg):
    """Direction atan2(de_q, de_v) [deg] of a Rendulic strain direction (de_r = sqrt2 de_x = cos a, de_z = sin a)."""
    a = math.radians(alpha_deg)
    ex, ez = math.cos(a) / math.sqrt(2), math.sin(a)
    return math.degrees(math.atan2(2.0 / 3.0 * (ez - ex), ez + 2 * ex))


def spread(angles):
    """Largest difference between the angles [deg] (all within half a turn of the first)."""
    a0 = angles[0]
    un = [a0 + ((x - a0 + 180) % 360 - 180) for x in angles]
    return max(un) - min(un)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("src")
    ap.add_argument("--study", type=int, default=0)
    a = ap.parse_args()
    s, attrs = figlib.read_table(os.path.join(a.src, "tables", "campaign_summary.csv"))
    st = crushprobe_io.read_table(os.path.join(a.src, "tables", "states.csv"))
    index = {int(k[6:]): str(v).split(" (")[0] for k, v in attrs.items() if k.startswith("state_")}
    comp = {}  # (state name, component) -> (flow deg, peak magnitude, probes used)
    for r in range(len(s)):
        if int(s["study"][r]) != a.study:
            continue
        name = index.get(int(s["state"][r]))
        peak = float(s["fit_A"][r] + s["fit_B"][r]) if figlib.has(s, "fit_A", "fit_B") else float("nan")
        comp[(name, int(s["component"][r]))] = (float(s["flow_direction_deg"][r]), max(peak, 0.0), int(s["flow_probes_used"][r]),
                                                 float(s["flow_scatter_deg"][r]) if figlib.has(s, "flow_scatter_deg") else 0.0)
    rows = []
    print("| eta | check | states (by I_G) | numbers | holds |")
    print("|---|---|---|---|---|")
    have = {n for n, _ in comp}
    st = st[st["state_name"].isin(have)]
    for eta in sorted(set(st["eta_path"])):
        g = st[st["eta_path"] == eta].sort_values("grading_index")
        names = list(g["state_name"])
        label = ", ".join(f"{n} ({ig:.3f})" for n, ig in zip(names, g["grading_index"]))
        for c, cname in ((2, "uncrushable"), (3, "crushing")):
            dirs = [comp[(n, c)][0] for n in names if (n, c) in comp and comp[(n, c)][2] > 0 and comp[(n, c)][3] <= SCATTER_MAX]
            if len(dirs) >= 2:
                sp = spread(dirs)
                rows.append((eta, f"1 {cname} flow independent of I_G", label, f"directions {', '.join(f'{d:.1f}' for d in dirs)} deg; spread {sp:.1f} deg", sp <= 10))
        mags = [comp[(n, 2)][1] for n in names if (n, 2) in comp]
        if len(mags) >= 2:
            grows = all(y > x for x, y in zip(mags, mags[1:]))
            rows.append((eta, "2 uncrushable magnitude grows with I_G", label, "peaks " + ", ".join(f"{m:.3g}" for m in mags), grows))
        if eta == 0:
            for n in names:
                pu, pc = comp.get((n, 2), (0, 0, 0))[1], comp.get((n, 3), (0, 0, 0))[1]
                share = pu / (pu + pc) if pu + pc > 0 else float("nan")
                rows.append((eta, "3 plastic strain all from crushing at eta = 0", n, f"uncrushable share of the peaks {share:.2f}", share <= 0.1))
        path = math.degrees(math.atan2(eta, 1.0))
        for n in names:
            if (n, 2) in comp and (n, 3) in comp and comp[(n, 2)][2] > 0 and comp[(n, 3)][2] > 0:
                du = abs((vq_deg(comp[(n, 2)][0]) - path + 180) % 360 - 180)
                dc = abs((vq_deg(comp[(n, 3)][0]) - path + 180) % 360 - 180)
                su, sc = comp[(n, 2)][3], comp[(n, 3)][3]
                text = f"angle to the path: crushing {dc:.1f}, uncrushable {du:.1f} deg"
                if max(su, sc) > SCATTER_MAX:
                    weak = "uncrushable" if su > sc else "crushing"
                    rows.append((eta, "4 crushing flow closer to the stress path", n,
                                 f"{text}; {weak} direction scatter {max(su, sc):.0f} deg: not judged", None))
                else:
                    rows.append((eta, "4 crushing flow closer to the stress path", n, text, dc < du))
                    vu, vc = vq_deg(comp[(n, 2)][0]), vq_deg(comp[(n, 3)][0])
                    rows.append((eta, "5 uncrushable flow more deviatoric than crushing", n,
                                 f"atan2(de_q, de_v): uncrushable {vu:.1f}, crushing {vc:.1f} deg", vu > vc))
    # 6: at each I_G level (the letter of the state's name), the flows over eta.
    for lvl in sorted({n[0] for n in st["state_name"]}):
        g = st[st["state_name"].str[0] == lvl].sort_values("eta_path")
        for c, cname in ((2, "uncrushable"), (3, "crushing")):
            pts = [(e, n, vq_deg(comp[(n, c)][0])) for e, n in zip(g["eta_path"], g["state_name"])
                   if (n, c) in comp and comp[(n, c)][2] > 0 and comp[(n, c)][3] <= SCATTER_MAX]
            if len(pts) >= 2:
                turns = all(b[2] > a[2] for a, b in zip(pts, pts[1:]))
                rows.append((pts[0][0], f"6 {cname} flow more deviatoric as eta grows", ", ".join(p[1] for p in pts),
                             "atan2(de_q, de_v) " + ", ".join(f"{p[2]:.1f}" for p in pts) + " deg", turns))
    word = {True: "yes", False: "no", None: "n/a"}
    md = ["| eta | check | states (by I_G) | numbers | holds |", "|---|---|---|---|---|"]
    md += [f"| {r[0]:g} | {r[1]} | {r[2]} | {r[3]} | {word[r[4]]} |" for r in rows]
    for line in md[2:]:
        print(line)
    out = os.path.join(a.src, "tables", "section5_checks.csv")
    pd.DataFrame([(r[0], r[1], r[2], r[3], -1 if r[4] is None else int(r[4])) for r in rows],
                 columns=["eta", "check", "states", "numbers", "holds"]).to_csv(out, index=False, float_format="%g")
    judged = [r for r in rows if r[4] is not None]
    n_yes = sum(bool(r[4]) for r in judged)
    total = f"{n_yes} of {len(judged)} checks hold ({len(rows) - len(judged)} not judged)"
    with open(out[:-4] + ".md", "w") as f:
        f.write("\n".join(md) + f"\n\n{total}\n")
    print(f"\n{total}; written to {out} and {out[:-4]}.md")


if __name__ == "__main__":
    main()
