#!/usr/bin/python3
"""Static branching of the split patterns (issue 11, the 57-ball avalanches of Figs 10-11): from the tables of
`crushprobe proximity CHECKPOINT --split-test ... [--hold-steps N]`, (a) the mean number of other grains that one
split of a grain close to failing makes fail at once, per pattern (and fragment_inset), with the share of splits
that make at least one fail; (b) with hold tables, the same at the end of a hold of N steps after the split (what
a criterion checked every N steps would see) against N (0: at once).
Usage: /usr/bin/python3 plot_split_test.py static_split_test.csv out.png [--hold hold_split_test.csv ...]"""
import argparse
import os
import re
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import figlib


def variants(attrs):
    """{index: label} from the table's 'pattern' attribute ("0 = 14 (fragment_inset 0), 1 = 57 ...")."""
    text = str(attrs.get("pattern", ""))
    out = {}
    for k, name, inset in re.findall(r"(\d+) = (\S+) \(fragment_inset ([0-9.eE+-]+)\)", text):
        out[int(k)] = name if float(inset) == 0 else f"{name}, inset {float(inset):g} R"
    if not out:  # tables written before fragment_inset: "0 = 14, 1 = 57"
        out = {int(k): name for k, name in re.findall(r"(\d+) = ([^,\s]+)", text)}
    return out


def hold_steps(attrs):
    m = re.search(r"of a (\d+)-step hold", str(attrs.get("others_failing_window", "")))
    return int(m.group(1)) if m else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("static")
    ap.add_argument("png")
    ap.add_argument("--hold", action="append", default=[], help="split-test tables written with --hold-steps")
    a = ap.parse_args()
    d, attrs = figlib.read_table(a.static)
    names = variants(attrs)
    idx = sorted(set(int(v) for v in d["pattern"]))
    mean = [d["others_failing"][d["pattern"] == k].mean() for k in idx]
    share = [(d["others_failing"][d["pattern"] == k] > 0).mean() for k in idx]
    ngr = int((d["pattern"] == idx[0]).sum())
    fig, axes = plt.subplots(1, 2 if a.hold else 1, figsize=(11 if a.hold else 6, 4.2), squeeze=False)
    ax = axes[0][0]
    y = np.arange(len(idx))
    ax.barh(y, mean, color="tab:red", alpha=0.8, label="mean other grains failing at once")
    ax.plot(share, y, "ko", ms=5, label="share of splits with at least one")
    ax.set_yticks(y, [names.get(k, str(k)) for k in idx])
    ax.invert_yaxis()
    ax.axvline(1.0, color="0.5", ls=":", lw=1)
    ax.set_xlabel(f"per split of one of the {ngr} grains closest to failing [-]")
    ax.set_title("a) static branching (nothing moved)", loc="left", fontsize=10)
    figlib.legend_below(ax, ncol=1, fontsize=8)
    if a.hold:
        ax = axes[0][1]
        series = {}
        for path in a.hold:
            h, hat = figlib.read_table(path)
            n = hold_steps(hat)
            hn = variants(hat)
            for k in sorted(set(int(v) for v in h["pattern"])):
                m = h["pattern"] == k
                s = series.setdefault(hn.get(k, str(k)), {0: h["others_failing"][m].mean()})
                s[n] = h["others_failing_end"][m].mean()
        styles = ["-o", "--s", "-.^", ":v"]
        for j, (label, s) in enumerate(sorted(series.items())):
            xs = sorted(s)
            ax.plot(xs, [s[x] for x in xs], styles[j % len(styles)], label=label)
        ax.set_xlabel("steps after the split before the criterion is tested [-]")
        ax.set_ylabel("mean other grains failing then [-]")
        ax.set_title("b) after a hold (a check every N steps)", loc="left", fontsize=10)
        ax.set_ylim(bottom=0)
        figlib.legend_below(ax, ncol=2, fontsize=8)
    fig.tight_layout()
    figlib.save_png(fig, a.png, {"Title": "crushprobe split test", "Source": ", ".join([a.static] + a.hold)})
    print(f"wrote {a.png}")


if __name__ == "__main__":
    main()
