"""What the scripts that run the FMUs in other FMI tools share (run_libcosim.py,
run_ecos.py, run_container.py): the command line, the outputs of an FMU, the input table
of the plant-alone case, and the run's facts (tool, version, steps, time) as JSON.

Every such script has two cases with the same options:

    run_<tool>.py plant FMU --input in.csv --output out.csv [--stop 10] [--step 0.001]
    run_<tool>.py loop SYSTEM --output out.csv [--stop 10] [--step 0.001]

`plant` writes `time` + every output by its plain name (the columns of `cosim
simulate`), `loop` writes `time` + `instance.variable` of every output (those of `cosim
run`). Rows are labelled with the grid time start + k*h of the step count k; the tool's
own time, where it reports one, is checked against it (`--time-tol`, default 1e-11 s: ecos's accumulated time is off by
up to 1.0e-12 s in 10,000 steps of 1 ms).
`--facts facts.json` writes what the agreement table shows about the run.
"""

import argparse
import json
import os
import time

from fmpy import read_model_description

import resultcsv


def parse_args(description, system_help, add_options=None):
    """The shared command line; `add_options(parser)` adds a tool's own options."""
    parser = argparse.ArgumentParser(description=description, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("case", choices=["plant", "loop"], help="the plant alone, or the closed loop")
    parser.add_argument("model", help="plant: the FMU; loop: " + system_help)
    parser.add_argument("--input", "-i", help="plant: input CSV with one row per communication point")
    parser.add_argument("--output", "-o", required=True)
    parser.add_argument("--stop", type=float, default=10.0)
    parser.add_argument("--step", type=float, default=1e-3)
    parser.add_argument("--time-tol", type=float, default=1e-11, help="largest |tool time - grid time| accepted, s")
    parser.add_argument("--facts", help="write the run's facts (tool, version, steps, seconds) to this JSON file")
    if add_options:
        add_options(parser)
    args = parser.parse_args()
    if args.case == "plant" and not args.input:
        parser.error("the plant case needs --input")
    return args


def outputs(fmu):
    """The outputs of an FMU as (name, type, value reference), in model-description order."""
    md = read_model_description(fmu)
    return [(v.name, v.type, v.valueReference) for v in md.modelVariables if v.causality == "output"]


def steps_of(args):
    return round(args.stop / args.step)


def input_table(path, step, steps):
    """The input CSV as {input name: [value at t_k for k = 0..steps]}; it must have exactly
    one row per communication point t_k = k*h, so that no tool has to interpolate."""
    names, columns = resultcsv.read(path)
    times = columns[0]
    grid = [resultcsv.grid_time(0.0, step, k) for k in range(steps + 1)]
    if len(times) < len(grid) or times[: len(grid)] != grid:
        raise SystemExit("%s: expected one row per communication point k*%r, k = 0..%d" % (path, step, steps))
    return {name: column[: steps + 1] for name, column in zip(names[1:], columns[1:])}


class TimeCheck:
    """The largest |tool time - k*h| over a run, checked against the tolerance at the end
    (a tool may call back into Python, where an exception would be lost)."""

    def __init__(self, step, tolerance):
        self.step, self.tolerance, self.worst, self.worst_step = step, tolerance, 0.0, 0

    def see(self, k, tool_time):
        error = abs(tool_time - resultcsv.grid_time(0.0, self.step, k))
        if error > self.worst:
            self.worst, self.worst_step = error, k

    def verify(self):
        if self.worst > self.tolerance:
            raise SystemExit(
                "the tool's time left the grid by %.3g s at step %d (tolerance %.3g s)"
                % (self.worst, self.worst_step, self.tolerance)
            )


class Stopwatch:
    """Wall-clock time of the tool's stepping loop (recording included)."""

    def __enter__(self):
        self.start = time.perf_counter()
        return self

    def __exit__(self, *_):
        self.seconds = time.perf_counter() - self.start


def write_result(args, columns, rows):
    resultcsv.write(args.output, ["time"] + columns, rows)


def write_facts(args, tool, version, steps, seconds, time_error):
    if not args.facts:
        return
    facts = dict(tool=tool, version=version, steps=steps, seconds=seconds, max_time_error=time_error)
    with open(args.facts, "w") as out:
        json.dump(facts, out, indent=1)


def load_system(path):
    """A cosim system JSON without parameters, start values or signals (as systems/robot.json):
    (instances as [(name, FMU path)], connections as (from, output, to, input) with the
    shorthand "a -> b" expanded to every output of a named as an input of b, the
    Gauss-Seidel order, the algorithm)."""
    with open(path) as f:
        system = json.load(f)
    unsupported = [k for k in ("signals", "input_csv") if system.get(k)]
    unsupported += ["%s of %s" % (k, f["name"]) for f in system["fmus"] for k in ("parameters", "start", "step_multiple") if f.get(k)]
    if unsupported:
        raise SystemExit("%s: not supported here: %s" % (path, ", ".join(unsupported)))
    base = os.path.dirname(os.path.abspath(path))
    instances = [(f["name"], os.path.join(base, f["path"])) for f in system["fmus"]]
    variables = {name: read_model_description(fmu).modelVariables for name, fmu in instances}
    connections = []
    for text in system.get("connections", []):
        source, target = (text["from"], text["to"]) if isinstance(text, dict) else text.split("->")
        (a, _, output), (b, _, input_) = source.strip().partition("."), target.strip().partition(".")
        if output:
            connections.append((a, output, b, input_))
            continue
        inputs = {v.name for v in variables[b] if v.causality == "input"}
        connections += [(a, v.name, b, v.name) for v in variables[a] if v.causality == "output" and v.name in inputs]
    order = system.get("order") or [name for name, _ in instances]
    return instances, connections, order, system.get("algorithm", "gauss-seidel")
