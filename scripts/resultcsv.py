"""Result CSVs as every tool of this project reads and writes them (fmpy format).

A header line `time,<name>,...`, then one row per communication point. Reals are written
with repr(float), the shortest text that reads back as the same double, so two runs that
computed the same numbers produce the same file (fmpy's own write_csv uses "%.16g", which
does not round-trip). Integers and Booleans (0/1) are written as integers.
"""

import csv


def format_value(value):
    """The CSV text of one value: ints and bools as integers, floats round-trip exact."""
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, int):
        return str(value)
    if hasattr(value, "dtype"):  # numpy scalars
        kind = value.dtype.kind
        if kind == "b":
            return "1" if bool(value) else "0"
        if kind in "iu":
            return str(int(value))
        value = float(value)
    return repr(float(value))


def write(path, names, rows):
    """Writes `rows` (sequences of values, time first) under the header `names`."""
    with open(path, "w", newline="") as out:
        writer = csv.writer(out, lineterminator="\n")
        writer.writerow(names)
        for row in rows:
            writer.writerow([format_value(v) for v in row])


def write_structured(path, array):
    """Writes a numpy structured array (fmpy's result) with full precision."""
    names = list(array.dtype.names)
    write(path, names, ([row[n] for n in names] for row in array))


def parse_number(text):
    text = text.strip()
    lowered = text.lower()
    if lowered == "true":
        return 1.0
    if lowered == "false":
        return 0.0
    return float(text)


def read(path):
    """Reads a result CSV: (names, columns) with columns as lists of floats, `time` first."""
    with open(path, newline="") as f:
        lines = [line for line in f if line.strip() and not line.startswith("#")]
    reader = csv.reader(lines)
    names = [n.strip() for n in next(reader)]
    if not names or names[0] != "time":
        raise ValueError("%s: the first column must be 'time', found %r" % (path, names[:1]))
    columns = [[] for _ in names]
    for number, row in enumerate(reader, start=2):
        if len(row) != len(names):
            raise ValueError("%s:%d: %d fields, the header has %d" % (path, number, len(row), len(names)))
        for column, text in zip(columns, row):
            column.append(parse_number(text))
    return names, columns


def grid_time(start, step, k):
    """The k-th communication point, computed from the integer k (never accumulated)."""
    return start + k * step

