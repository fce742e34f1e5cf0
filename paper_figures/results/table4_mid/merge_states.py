#!/usr/bin/python3
"""Merges the tables of states prepared and probed again in another campaign folder (same campaign file, same task
keys) into this results folder: per-state tables, their rows of campaign_summary.csv (state indices of job.toml),
their rows of states.csv, their path and GSD tables, their task durations. Rows of the other states stay as stored;
a state's row that is byte-for-byte the stored one is reported as reproduced.
Usage: merge_states.py RUN_FOLDER/table4_out STATE [STATE ...]   (run from this folder)"""
import csv, os, shutil, sys

src, names = sys.argv[1], sys.argv[2:]
here = os.path.dirname(os.path.abspath(__file__))
order = [l.split('"')[1] for l in open(os.path.join(here, "job.toml")) if l.startswith("name = ") and "table4" not in l]

def rows(path):
    with open(path, newline="") as f:
        return list(csv.reader(f))

def write(path, table):
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        csv.writer(f, lineterminator="\n").writerows(table)
    os.replace(tmp, path)

# states.csv: replace (or add) the rows of the named states, in job.toml's order
old, new = rows(os.path.join(here, "tables/states.csv")), rows(os.path.join(src, "tables/states.csv"))
assert old[0] == new[0], "states.csv columns differ"
by = {r[0]: r for r in old[1:]}
for r in new[1:]:
    if r[0] in names:
        print(f"states.csv {r[0]}: " + ("reproduced (identical row)" if by.get(r[0]) == r else "replaced"))
        by[r[0]] = r
write(os.path.join(here, "tables/states.csv"), [old[0]] + [by[n] for n in order if n in by])

# campaign_summary.csv: rows by state index (job.toml order)
old, new = rows(os.path.join(here, "tables/campaign_summary.csv")), rows(os.path.join(src, "tables/campaign_summary.csv"))
assert old[0] == new[0], "campaign_summary.csv columns differ"
idx = {str(order.index(n)) for n in names}
keep = [r for r in old[1:] if r[0] not in idx] + [r for r in new[1:] if r[0] in idx]
keep.sort(key=lambda r: (int(r[0]), int(r[1]), int(r[2])))
write(os.path.join(here, "tables/campaign_summary.csv"), [old[0]] + keep)

# per-state tables, paths, GSDs
for n in names:
    for f in (f"tables/{n}__base.csv", f"tables/{n}__base.json", f"paths/{n}.csv", f"paths/{n}.json", f"paths/gsd_{n}.csv", f"paths/gsd_{n}.json"):
        same = os.path.exists(os.path.join(here, f)) and open(os.path.join(here, f), "rb").read() == open(os.path.join(src, f), "rb").read()
        shutil.copyfile(os.path.join(src, f), os.path.join(here, f))
        print(f"{f}: " + ("reproduced (identical bytes)" if same else "copied"))

# task durations: the named states' keys from the run folder
old, new = rows(os.path.join(here, "task_durations.csv")), rows(os.path.join(src, "task_durations.csv"))
mine = lambda r: r[0].split("/")[0] in names
write(os.path.join(here, "task_durations.csv"), [old[0]] + [r for r in old[1:] if not mine(r)] + [r for r in new[1:] if mine(r)])
