"""Reads crushprobe's outputs into numpy/pandas with their units (issue 16); the figure scripts read through it.

    import crushprobe_io as cio
    t = cio.read_table("out/envelope")          # pandas DataFrame; t.attrs["units"][col], t.attrs["attributes"]
    d, attrs = cio.read_array("out/envelope.csv")   # numpy structured array and the table's attributes
    h = cio.read_history("out/history.csv")     # history.csv (a table; before issue 16: units in its names, "sz [Pa]")

A result table (solver/io/results_table.cpp) is <stem>.csv (one header line), <stem>.json (attributes, and each
column's unit, type and meaning: docs/outputs.md) and <stem>.h5. Tables written before format 2 carried their
attributes as '# key: value' lines above the header; both are read."""
import json
import os

import numpy as np


def _stem(path):
    for ext in (".csv", ".json", ".h5"):
        if path.endswith(ext):
            return path[: -len(ext)]
    return path


def read_meta(path):
    """(attributes, {column: unit}, {column: description}) of a table, from its JSON sidecar or CSV preamble."""
    stem = _stem(path)
    if os.path.exists(stem + ".json"):
        with open(stem + ".json", encoding="utf-8") as f:
            m = json.load(f)
        cols = m.get("columns", [])
        return m.get("attributes", {}), {c["name"]: c["unit"] for c in cols}, {c["name"]: c["description"] for c in cols}
    attrs = {}
    with open(stem + ".csv", encoding="utf-8") as f:
        for line in f:
            if not line.startswith("#"):
                break
            key, _, value = line[1:].partition(":")
            attrs[key.strip()] = value.strip()
    return attrs, {}, {}


def _preamble_lines(csv):
    n = 0
    with open(csv, encoding="utf-8") as f:
        for line in f:
            if not line.startswith("#"):
                break
            n += 1
    return n


def read_array(path):
    """(numpy structured array, attributes) of a table; always at least 1-D."""
    csv = _stem(path) + ".csv"
    skip = _preamble_lines(csv)
    # skip_header: with names=True, genfromtxt would otherwise take a '# key: value' line as the header.
    d = np.genfromtxt(csv, delimiter=",", names=True, comments=None if skip == 0 else "#", skip_header=skip)
    return np.atleast_1d(d), read_meta(path)[0]


def read_table(path):
    """pandas DataFrame of a table, with attrs 'attributes', 'units' and 'descriptions'."""
    import pandas as pd
    csv = _stem(path) + ".csv"
    t = pd.read_csv(csv, skiprows=_preamble_lines(csv))
    attrs, units, desc = read_meta(path)
    t.attrs.update({"attributes": attrs, "units": units, "descriptions": desc})
    return t


def read_history(path):
    """pandas DataFrame of history.csv with attrs['units']: a results table since issue 16 (read_table); before it,
    a '#' provenance line and the units in the column names ("sz [Pa]"), taken out into attrs['units']."""
    import pandas as pd
    if _preamble_lines(_stem(path) + ".csv") == 0:
        return read_table(path)
    t = pd.read_csv(_stem(path) + ".csv", comment=None, skiprows=1)
    units = {}
    names = []
    for c in t.columns:
        name, _, unit = c.partition(" [")
        names.append(name)
        units[name] = unit.rstrip("]") if unit else ""
    t.columns = names
    t.attrs["units"] = units
    return t
