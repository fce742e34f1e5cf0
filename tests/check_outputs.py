#!/usr/bin/python3
"""Checks that crushprobe's outputs describe themselves (issue 16), reading them as a user would (h5py, json, csv)
and docs/outputs.md as a user reads it (not through the code that writes the files).

Usage: check_outputs.py DOCS_OUTPUTS_MD DIR [DIR ...]

For every HDF5 file under each DIR: the root has format, format_version and crushprobe_version (with the git
commit), and every dataset has non-empty `units` and `description` attributes. For every table (an .h5 of format
crushprobe-table and every .csv): the CSV has one header line naming the same columns, in order, as its JSON
sidecar and its .h5; every column matches a row of docs/outputs.md's table; the storage type is the documented one
(int64 for counts, ids, steps and flags; float64; string); the unit is the documented one unless the table gives
the column its own meaning (its own unit and description in the sidecar). Checkpoints: labelled /extra arrays have
one label and one unit per value. Prints what it checked; exits 1 on the first failure."""
import csv
import glob
import json
import os
import re
import sys

import h5py
import numpy as np


def fail(msg):
    print(f"check_outputs: FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def text(v):
    if isinstance(v, (bytes, np.bytes_)):
        return v.decode()
    if isinstance(v, np.ndarray):
        return [text(x) for x in v]
    return str(v)


def docs_table(path):
    """[(regex, pattern, unit, type, meaning)] of the rows of docs/outputs.md's column table."""
    rows = []
    row = re.compile(r"^\| `([^`]+)` \| ([^|]+) \| (int64|float64|string) \| (.*) \|$")
    for line in open(path, encoding="utf-8"):
        m = row.match(line.rstrip("\n"))
        if not m:
            continue
        pattern, unit, typ, meaning = m.group(1), m.group(2).strip(), m.group(3), m.group(4)
        r = ""
        k = 0
        while k < len(pattern):
            if pattern.startswith("<m>", k):
                r += "[a-z][a-z0-9_]*?"
                k += 3
            elif pattern.startswith("<key>", k):  # a job-file key, section.key
                r += r"[a-z][a-z0-9_]*\.[a-z][a-z0-9_]*"
                k += 5
            elif pattern[k] == "[":
                e = pattern.index("]", k)
                r += pattern[k : e + 1]
                k = e + 1
            else:
                r += re.escape(pattern[k])
                k += 1
        rows.append((re.compile(r + r"\Z"), pattern, unit, typ, meaning))
    if len(rows) < 20:
        fail(f"{path}: only {len(rows)} column rows found")
    return rows


def documented(rows, name):
    for r in rows:  # first match, as the dictionary's lookup (specific names come first)
        if r[0].match(name):
            return r
    return None


def dtype_of(ds):
    if h5py.check_string_dtype(ds.dtype) is not None:
        return "string"
    if ds.dtype == np.int64:
        return "int64"
    if ds.dtype == np.float64:
        return "float64"
    return str(ds.dtype)


def check_h5(path, stats):
    with h5py.File(path, "r") as f:
        for a in ("format", "format_version", "crushprobe_version"):
            if a not in f.attrs:
                fail(f"{path}: root attribute '{a}' missing")
        if "(git " not in text(f.attrs["crushprobe_version"]):
            fail(f"{path}: crushprobe_version has no commit: {text(f.attrs['crushprobe_version'])}")
        fmt = text(f.attrs["format"])

        def visit(name, obj):
            if not isinstance(obj, h5py.Dataset):
                return
            for a in ("units", "description"):
                if a not in obj.attrs:
                    fail(f"{path}: dataset /{name} has no '{a}' attribute")
            if not text(obj.attrs["description"]).strip():
                fail(f"{path}: dataset /{name} has an empty description")
            if "labels" in obj.attrs:
                labels, units = text(obj.attrs["labels"]), text(obj.attrs["units"])
                if not (len(labels) == len(units) == obj.shape[0]):
                    fail(f"{path}: /{name}: {len(labels)} labels, {len(units)} units for {obj.shape[0]} values")
                stats["labelled"] += 1
            stats["datasets"] += 1

        f.visititems(visit)
        return fmt


def check_table(stem, rows, stats):
    csv_path, js_path, h5_path = stem + ".csv", stem + ".json", stem + ".h5"
    for p in (csv_path, js_path, h5_path):
        if not os.path.exists(p):
            fail(f"{stem}: table without {os.path.basename(p)}")
    with open(csv_path, encoding="utf-8", newline="") as f:
        header = next(csv.reader(f))
    meta = json.load(open(js_path, encoding="utf-8"))
    cols = meta["columns"]
    if [c["name"] for c in cols] != header:
        fail(f"{csv_path}: header {header} differs from the sidecar's columns {[c['name'] for c in cols]}")
    attrs = meta["attributes"]
    for a in ("format", "format_version", "crushprobe_version"):
        if a not in attrs:
            fail(f"{js_path}: attribute '{a}' missing")
    with h5py.File(h5_path, "r") as h5:
        if sorted(h5.keys()) != sorted(header):
            fail(f"{h5_path}: datasets {sorted(h5.keys())} differ from the CSV's columns {sorted(header)}")
        for c in cols:
            name = c["name"]
            doc = documented(rows, name)
            if doc is None:
                fail(f"{stem}: column '{name}' is not in docs/outputs.md")
            _, pattern, unit, typ, meaning = doc
            if c["type"] != typ:
                fail(f"{js_path}: column '{name}' is {c['type']}, docs/outputs.md says {typ} (`{pattern}`)")
            ds = h5[name]
            if dtype_of(ds) != typ:
                fail(f"{h5_path}: dataset '{name}' is {dtype_of(ds)}, docs/outputs.md says {typ}")
            h5_unit, h5_desc = text(ds.attrs["units"]), text(ds.attrs["description"])
            if (h5_unit, h5_desc) != (c["unit"], c["description"]):
                fail(f"{stem}: column '{name}': HDF5 ({h5_unit!r}, {h5_desc!r}) and sidecar ({c['unit']!r}, {c['description']!r}) differ")
            # A table may give a column its own meaning (ResultsTable::meaning): then its own unit and description.
            if c["unit"] != unit and c["description"] == meaning:
                fail(f"{stem}: column '{name}' has unit {c['unit']!r}, docs/outputs.md says {unit!r} (`{pattern}`)")
            stats["columns"] += 1
            stats["names"].add(name)
    stats["tables"] += 1


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    rows = docs_table(sys.argv[1])
    stats = {"tables": 0, "columns": 0, "datasets": 0, "labelled": 0, "checkpoints": 0, "names": set()}
    kinds = set()
    for d in sys.argv[2:]:
        h5s = sorted(glob.glob(os.path.join(d, "**", "*.h5"), recursive=True))
        csvs = sorted(glob.glob(os.path.join(d, "**", "*.csv"), recursive=True))
        if not h5s and not csvs:
            fail(f"{d}: no outputs")
        for p in h5s:
            fmt = check_h5(p, stats)
            if fmt == "crushprobe-checkpoint":
                stats["checkpoints"] += 1
            elif fmt != "crushprobe-table":
                fail(f"{p}: unknown format {fmt!r}")
        for p in csvs:
            stem = p[:-4]
            check_table(stem, rows, stats)
            kinds.add(re.sub(r"_[A-Z]$", "_X", os.path.basename(stem)))
    print(f"check_outputs: {stats['tables']} tables ({', '.join(sorted(kinds))}), {stats['columns']} columns "
          f"({len(stats['names'])} names) in docs/outputs.md with their types and units; {stats['datasets']} HDF5 datasets "
          f"with units and descriptions ({stats['checkpoints']} checkpoints, {stats['labelled']} labelled arrays)")


if __name__ == "__main__":
    main()
