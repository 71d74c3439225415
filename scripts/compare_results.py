#!/usr/bin/env python3
"""Compares a result CSV with a reference CSV inside tolerance bands in time and value.

In the spirit of fmpy.validation.validate_result: around every reference sample t_i the
band is [min - tol, max + tol] of the reference over [t_i - dt, t_i + dt]; the result,
evaluated at t_i (linear interpolation when the time grids differ), must lie inside it.
The time band `dt` absorbs a shift of whole steps (tools that see a value one step later),
the value band `tol = atol + rtol * (max - min of the reference)` absorbs rounding.

For every variable it prints the largest plain deviation |result - reference| (time,
value, reference) and, when points leave the band, how many and the worst excess.
Exit status: 0 all inside, 1 some variable out of band, 2 bad usage or missing columns.

    .venv/bin/python scripts/compare_results.py REFERENCE.csv RESULT.csv \\
        [--atol 1e-9] [--rtol 0] [--time-tol 0] [--band plant.theta=1e-4[:0.002]] \\
        [--variables a,b] [--rename-prefix plant.=] [--quiet]

Only variables of the reference are compared (all of them unless --variables is given);
a reference variable missing from the result is an error. Only the common time range
of the two files is compared.
"""

import argparse
import math
import sys

import numpy as np

import resultcsv


def band_limits(t, y, dt):
    """Lower and upper envelope of y over [t_i - dt, t_i + dt] for every sample i."""
    if dt <= 0:
        return y.copy(), y.copy()
    n = len(t)
    slack = dt * 1e-9 + 1e-12
    lo_index = np.searchsorted(t, t - dt - slack, side="left")
    hi_index = np.searchsorted(t, t + dt + slack, side="right") - 1
    reach = int(max(np.max(np.arange(n) - lo_index), np.max(hi_index - np.arange(n)), 0))
    lo, hi = y.copy(), y.copy()
    index = np.arange(n)
    for offset in range(-reach, reach + 1):
        j = np.clip(index + offset, 0, n - 1)
        inside = np.abs(t[j] - t) <= dt + slack
        lo = np.where(inside, np.minimum(lo, y[j]), lo)
        hi = np.where(inside, np.maximum(hi, y[j]), hi)
    return lo, hi


def parse_band(text):
    name, sep, spec = text.rpartition("=")
    if not sep or not name:
        raise SystemExit("--band %s: expected NAME=ATOL[:TIME_TOL]" % text)
    atol, _, time_tol = spec.partition(":")
    return name, (float(atol), float(time_tol) if time_tol else None)


def compare(reference, result, names, atol, rtol, time_tol, bands):
    """Per variable: a dict with the plain worst deviation and the band violations."""
    ref_names, ref_columns = reference
    res_names, res_columns = result
    t_ref = np.array(ref_columns[0])
    t_res = np.array(res_columns[0])
    t0, t1 = max(t_ref[0], t_res[0]), min(t_ref[-1], t_res[-1])
    keep = (t_ref >= t0) & (t_ref <= t1)
    same_grid = len(t_ref) == len(t_res) and np.array_equal(t_ref, t_res)
    reports = []
    for name in names:
        y_ref_all = np.array(ref_columns[ref_names.index(name)])
        y_res_all = np.array(res_columns[res_names.index(name)])
        if same_grid:
            y_res = y_res_all[keep]
        else:
            y_res = np.interp(t_ref[keep], t_res, y_res_all)
        atol_v, time_tol_v = bands.get(name, (None, None))
        if atol_v is not None:
            tol = atol_v
        else:
            tol = atol + rtol * (float(np.ptp(y_ref_all)) if len(y_ref_all) else 0.0)
        dt = time_tol if time_tol_v is None else time_tol_v
        lo, hi = band_limits(t_ref, y_ref_all, dt)
        lo, hi = lo[keep] - tol, hi[keep] + tol
        t = t_ref[keep]
        y = y_ref_all[keep]
        diff = np.abs(y_res - y)
        diff = np.where(np.isnan(diff), np.inf, diff)
        excess = np.maximum(np.maximum(lo - y_res, y_res - hi), 0.0)
        excess = np.where(np.isnan(y_res), np.inf, excess)
        worst = int(np.argmax(diff)) if len(diff) else 0
        out = np.flatnonzero(excess > 0)
        report = {
            "name": name,
            "tol": tol,
            "dt": dt,
            "points": len(t),
            "max_diff": float(diff[worst]) if len(diff) else 0.0,
            "at": float(t[worst]) if len(t) else math.nan,
            "value": float(y_res[worst]) if len(t) else math.nan,
            "reference": float(y[worst]) if len(t) else math.nan,
            "out": len(out),
        }
        if len(out):
            w = int(out[np.argmax(excess[out])])
            report.update(
                excess=float(excess[w]),
                excess_at=float(t[w]),
                excess_value=float(y_res[w]),
                excess_reference=float(y[w]),
                first_out=float(t[out[0]]),
            )
        reports.append(report)
    return reports, (float(t0), float(t1))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("reference")
    parser.add_argument("result")
    parser.add_argument("--atol", type=float, default=0.0, help="absolute value tolerance (default 0)")
    parser.add_argument("--rtol", type=float, default=0.0, help="value tolerance relative to the reference's range")
    parser.add_argument("--time-tol", type=float, default=0.0, help="half width of the time band, s (default 0)")
    parser.add_argument(
        "--band", action="append", default=[], metavar="NAME=ATOL[:TIME_TOL]", help="a variable's own band (repeatable)"
    )
    parser.add_argument("--variables", help="comma-separated reference columns to compare (default: all)")
    parser.add_argument("--quiet", action="store_true", help="print only the variables out of band")
    args = parser.parse_args()

    try:
        reference = resultcsv.read(args.reference)
        result = resultcsv.read(args.result)
    except (OSError, ValueError) as e:
        print("compare_results: %s" % e, file=sys.stderr)
        return 2
    names = [n.strip() for n in args.variables.split(",")] if args.variables else reference[0][1:]
    missing = [n for n in names if n not in reference[0]] + [n for n in names if n not in result[0]]
    if missing:
        print(
            "compare_results: columns missing: %s\n  reference %s has: %s\n  result %s has: %s"
            % (", ".join(missing), args.reference, ", ".join(reference[0]), args.result, ", ".join(result[0])),
            file=sys.stderr,
        )
        return 2
    bands = dict(parse_band(b) for b in args.band)
    unknown = [b for b in bands if b not in names]
    if unknown:
        print("compare_results: --band for variables not compared: %s" % ", ".join(unknown), file=sys.stderr)
        return 2
    reports, (t0, t1) = compare(reference, result, names, args.atol, args.rtol, args.time_tol, bands)
    failed = [r for r in reports if r["out"]]
    width = max([len(n) for n in names] + [8])
    print("compared %d variables over t = %r .. %r: %s vs reference %s" % (len(reports), t0, t1, args.result, args.reference))
    for r in reports:
        if args.quiet and not r["out"]:
            continue
        line = "%-*s max |diff| %-10.3g at t=%-8.6g result %-22r reference %-22r band ±%.3g, ±%gs" % (
            width,
            r["name"],
            r["max_diff"],
            r["at"],
            r["value"],
            r["reference"],
            r["tol"],
            r["dt"],
        )
        if r["out"]:
            line += "\n%-*s OUT OF BAND at %d of %d points (first at t=%.6g); worst by %.3g at t=%.6g: result %r, reference %r" % (
                width,
                "",
                r["out"],
                r["points"],
                r["first_out"],
                r["excess"],
                r["excess_at"],
                r["excess_value"],
                r["excess_reference"],
            )
        else:
            line += "  ok"
        print(line)
    if failed:
        print("FAILED: %d of %d variables left their band: %s" % (len(failed), len(reports), ", ".join(r["name"] for r in failed)))
        return 1
    print("ok: every variable inside its band")
    return 0


if __name__ == "__main__":
    sys.exit(main())
