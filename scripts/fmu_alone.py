#!/usr/bin/env python3
"""Simulates one FMU alone with fmpy.simulate_fmu and writes its outputs (fmpy format).

The counterpart of `cosim simulate FMU --input in.csv`: same input CSV, same columns
(`time`, then every output by its plain name, in model-description order), written with round-trip precision.

    .venv/bin/python scripts/fmu_alone.py target/fmu/BalancingRobot.fmu \\
        --input plant_in.csv --stop 5 --step 0.001 --output plant_fmpy.csv [--param m=0.21]
"""

import argparse

import fmpy
from fmpy.util import read_csv

import resultcsv
import toolrun


def parse_param(text, variables):
    name, sep, value = text.partition("=")
    if not sep or name not in variables:
        raise SystemExit("--param %s: expected NAME=VALUE with a variable of the FMU" % text)
    kind = variables[name].type
    if kind == "Boolean":
        return name, value.strip().lower() in ("1", "true")
    if kind in ("Integer", "Enumeration"):
        return name, int(float(value))
    return name, float(value)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("fmu")
    parser.add_argument("--input", "-i", help="input CSV: time, then one column per input name")
    parser.add_argument("--output", "-o", required=True)
    parser.add_argument("--start", type=float)
    parser.add_argument("--stop", type=float)
    parser.add_argument("--step", type=float, help="communication step (default: the FMU's DefaultExperiment)")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE")
    parser.add_argument("--facts", help="write the run's facts (tool, version, steps, seconds) to this JSON file")
    args = parser.parse_args()

    md = fmpy.read_model_description(args.fmu)
    variables = {v.name: v for v in md.modelVariables}
    experiment = md.defaultExperiment
    start = args.start if args.start is not None else (experiment.startTime if experiment and experiment.startTime is not None else 0.0)
    stop = args.stop if args.stop is not None else (experiment.stopTime if experiment and experiment.stopTime is not None else start + 1.0)
    step = args.step if args.step is not None else (experiment.stepSize if experiment and experiment.stepSize is not None else (stop - start) / 500)
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    signals = read_csv(args.input) if args.input else None
    with toolrun.Stopwatch() as watch:
        result = fmpy.simulate_fmu(
            args.fmu,
            start_time=float(start),
            stop_time=float(stop),
            output_interval=float(step),
            input=signals,
            output=outputs,
            start_values=dict(parse_param(p, variables) for p in args.param),
        )
    toolrun.write_facts(args, "fmpy", "fmpy " + fmpy.__version__, len(result) - 1, watch.seconds, None)
    # fmpy's recorder groups the columns by type; write them in model-description order.
    names = ["time"] + outputs
    resultcsv.write(args.output, names, ([row[n] for n in names] for row in result))


if __name__ == "__main__":
    main()
