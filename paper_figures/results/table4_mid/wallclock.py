#!/usr/bin/python3
"""The Table-4 campaign's wall-clock on R ranks, replayed from measured times: the state preparations
(prep_times.csv: each chain A -> B -> C runs on one rank, chains handed out longest first) and then the probe
tasks (task_durations.csv, measured on 1 thread each), handed out as the campaign's dispatcher does: the next
task, longest first, to whichever rank is free. Prints per rank its finish time and the spread between ranks.
The measured times come from runs at nice 19 beside other work and from several binaries (RUN.md), so the result
is an estimate of one uninterrupted 2-rank run, not a measurement of one.
Usage: wallclock.py [RANKS]   (run from this folder)"""
import csv, heapq, os, sys

ranks = int(sys.argv[1]) if len(sys.argv) > 1 else 2
here = os.path.dirname(os.path.abspath(__file__))

def dispatch(jobs, ranks, start=None):
    """jobs: [(seconds, name)]; longest first to the earliest free rank. Returns per-rank finish times."""
    free = [(t, r) for r, t in enumerate(start or [0.0] * ranks)]
    heapq.heapify(free)
    for sec, _ in sorted(jobs, reverse=True):
        t, r = heapq.heappop(free)
        heapq.heappush(free, (t + sec, r))
    out = [0.0] * ranks
    for t, r in free:
        out[r] = t
    return out

chains, measured_prep = {}, 0
with open(os.path.join(here, "prep_times.csv")) as f:
    for row in csv.DictReader(f):
        chains.setdefault(row["chain"], 0.0)
        chains[row["chain"]] += float(row["seconds"])
        measured_prep += row["kind"] == "measured"
last = {}  # a task computed again (a superseded result, RUN.md) counts with its last duration
with open(os.path.join(here, "task_durations.csv")) as f:
    for row in csv.DictReader(f):
        last[row["key"]] = float(row["seconds"])
tasks, per_level = [(sec, key) for key, sec in last.items()], {}
for sec, key in tasks:
    per_level[key[0]] = per_level.get(key[0], 0.0) + sec
prep = dispatch([(s, c) for c, s in chains.items()], ranks)
print(f"preparation: {len(chains)} chains on {ranks} ranks, ranks done at " + ", ".join(f"{t:.0f} s" for t in prep)
      + f" ({measured_prep} of the states' times measured, the rest estimated: prep_times.csv)")
# Assumed: the probes start when the last chain is done (an upper bound if a rank may probe while the other prepares).
t0 = max(prep)
done = dispatch(tasks, ranks, [t0] * ranks)
longest = max(tasks)
print(f"probes: {len(tasks)} tasks, {sum(s for s, _ in tasks):.0f} s of 1-thread work ("
      + ", ".join(f"level {k} {v:.0f} s" for k, v in sorted(per_level.items())) + f"); longest {longest[1]} {longest[0]:.0f} s")
print(f"whole campaign on {ranks} ranks: ranks done at " + ", ".join(f"{t:.0f} s" for t in done)
      + f"; wall-clock {max(done):.0f} s = {max(done) / 3600:.2f} h; ranks {max(done) - min(done):.1f} s ({100 * (max(done) - min(done)) / max(done):.2f} %) apart")
