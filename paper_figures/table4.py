#!/usr/bin/python3
"""Paper Table 4 ("Initial conditions for iso-I_G stress probes in triaxial plane") side by side with a Table-4
campaign's prepared states: I_G, p, q, |Δσ| (1 % of σ1) and the number of particles N_i, with crushprobe's
stress ratio reached, porosity and particles per generation. Reads CAMPAIGN_OUTPUT/tables/states.csv
(probes/campaign.cpp write_states_table); writes OUT.csv (one row per state, units in the header names) and prints
the Markdown table. States are matched to the paper's by name (A0 ... C1).
Usage: /usr/bin/python3 table4.py CAMPAIGN_OUTPUT OUT.csv"""
import os
import sys

import pandas as pd

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import crushprobe_io  # noqa: E402

# The paper's Table 4: state, eta, I_G, p [kPa], q [kPa], dsigma [kPa], N_i.
PAPER_TABLE4 = [
    ("A0", 0.0, 0.75, 33175, 0, 332, 10618), ("B0", 0.0, 0.8, 52183, 0, 522, 24736),
    ("C0", 0.0, 0.818, 103770, 0, 1038, 42130), ("A03", 0.3, 0.75, 31083, 9325, 373, 10644),
    ("B03", 0.3, 0.8, 51456, 15437, 617, 25568), ("C03", 0.3, 0.818, 100000, 30000, 1200, 40115),
    ("A075", 0.75, 0.75, 23387, 17540, 351, 10696), ("B075", 0.75, 0.8, 41964, 31473, 629, 26075),
    ("C075", 0.75, 0.818, 86579, 64934, 1299, 41155), ("A1", 1.0, 0.75, 18500, 18500, 308, 10748),
    ("B1", 1.0, 0.8, 37311, 37311, 622, 26205), ("C1", 1.0, 0.818, 72915, 72915, 1215, 41896),
]


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__.splitlines()[-1])
    folder, out = sys.argv[1:]
    s = crushprobe_io.read_table(os.path.join(folder, "tables", "states.csv"))
    s = s.set_index("state_name")
    rows = []
    for name, eta, ig, p, q, ds, n in PAPER_TABLE4:
        if name not in s.index:
            continue
        r = s.loc[name]
        rows.append({
            "state": name, "eta_paper": eta, "eta_reached": r["q_over_p"],
            "I_G_paper": ig, "I_G": r["grading_index"],
            "p_paper_kPa": p, "p_kPa": r["p"] / 1e3, "q_paper_kPa": q, "q_kPa": r["q"] / 1e3,
            "dsigma_paper_kPa": ds, "dsigma_kPa": r["dsigma"] / 1e3,
            "N_paper": n, "N": int(r["particles"]),
            "gen1": int(r["particles_gen1"]), "gen2": int(r["particles_gen2"]), "gen3": int(r["particles_gen3"]),
            "events": int(r["events"]), "porosity_mc": r["porosity_mc"],
        })
    if not rows:
        sys.exit(f"table4.py: {folder}/tables/states.csv: no state named as the paper's (A0 ... C1)")
    t = pd.DataFrame(rows)
    t.to_csv(out, index=False, float_format="%.6g")
    print("| state | η paper / reached | I_G paper / reached | p [MPa] paper / crushprobe | q [MPa] paper / crushprobe "
          "| Δσ [kPa] paper / crushprobe | N_i paper / crushprobe (gen 1/2/3) | n_mc |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['state']} | {r['eta_paper']:g} / {r['eta_reached']:.3f} | {r['I_G_paper']:g} / {r['I_G']:.3f} "
              f"| {r['p_paper_kPa'] / 1e3:.1f} / {r['p_kPa'] / 1e3:.1f} | {r['q_paper_kPa'] / 1e3:.1f} / {r['q_kPa'] / 1e3:.1f} "
              f"| {r['dsigma_paper_kPa']:.0f} / {r['dsigma_kPa']:.0f} | {r['N_paper']} / {r['N']} ({r['gen1']}/{r['gen2']}/{r['gen3']}) "
              f"| {r['porosity_mc']:.3f} |")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
