#!/usr/bin/env python3
"""Packs the plant alone, or the closed loop of a cosim system file, into one FMU
container with fmu-manipulation-toolbox's `fmucontainer`, runs the container in
`fmpy.simulate_fmu`, and writes the result CSV.

- plant: a container holding the FMU alone, its inputs exposed (`auto_input`), every
  output exposed under its own name; fmpy feeds the inputs from the input CSV.
- loop: a system JSON in cosim's format (fmus with path and name, connections
  "a.y -> b.u" or the shorthand "a -> b", as `systems/robot.json`), no parameters,
  start values or signals; each connection becomes a container link, every output is
  exposed as `instance.variable`. The container's internal step is the system's step.
  `--algorithm jacobi` (default: the system's `algorithm`) keeps the container's default
  schedule (every FMU steps from the values of the previous step: Jacobi);
  `gauss-seidel` builds it `sequential`, the FMUs in the system's `order`, so each sees
  the outputs of the ones before it in the same step.

The container's links are not exchanged during initialization (fmucontainer warns:
"Loop of links through the embedded FMU 'plant_BalancingRobot.fmu': it is initialized without the values
its inputs get from the loop"): the controller's output at t = 0 is its start value either
way, so this changes nothing here. fmpy steps the container on the grid t_k = k*h; the
container steps its FMUs inside.

    .venv/bin/python scripts/run_container.py plant target/fmu/BalancingRobot.fmu \\
        --input plant_in.csv --output container_plant.csv
    .venv/bin/python scripts/run_container.py loop systems/robot.json \\
        --algorithm jacobi --output container_loop.csv
"""

import json
import os
import shutil
import subprocess
import sys
from importlib.metadata import version as package_version
from tempfile import TemporaryDirectory

import fmpy
from fmpy.util import read_csv

import toolrun

TOOL = "fmu-manipulation-toolbox"


def build(folder, description):
    """Writes the container description and runs fmucontainer on it; returns the FMU path."""
    with open(os.path.join(folder, "container.json"), "w") as out:
        json.dump(description, out, indent=1)
    fmucontainer = os.path.join(os.path.dirname(sys.executable), "fmucontainer")
    built = subprocess.run(
        [fmucontainer, "-container", "container.json", "-fmu-directory", folder],
        cwd=folder,
        capture_output=True,
        text=True,
    )
    container = os.path.join(folder, description["name"])
    if built.returncode != 0 or not os.path.exists(container):
        raise SystemExit("fmucontainer failed:\n%s%s" % (built.stdout, built.stderr))
    return container


def embedded_name(instance, fmu):
    """The file name of an instance's FMU inside the container. Not the bare instance name:
    the container names a link's local variable `<lower-case file stem>.<port>`, which
    would clash with the exposed output `<instance>.<port>`."""
    return "%s_%s" % (instance, os.path.basename(fmu))


def plant_container(folder, fmu, step):
    """The description of a container holding the plant alone: its inputs exposed, its
    outputs under their own names."""
    embedded = embedded_name("plant", fmu)
    shutil.copy(fmu, os.path.join(folder, embedded))
    exposed = [[embedded, name, name] for name, _, _ in toolrun.outputs(fmu)]
    return dict(name="PlantContainer.fmu", step_size=step, auto_input=True, auto_output=False, fmu=[embedded], output=exposed)


def loop_container(folder, system, step, algorithm):
    """The description of a container holding a system's instances and connections."""
    instances, connections, order, declared = toolrun.load_system(system)
    algorithm = algorithm or declared
    files = {name: embedded_name(name, fmu) for name, fmu in instances}
    for name, fmu in instances:
        shutil.copy(fmu, os.path.join(folder, files[name]))
    exposed = [[files[name], output, "%s.%s" % (name, output)] for name, fmu in instances for output, _, _ in toolrun.outputs(fmu)]
    links = [[files[a], output, files[b], input_] for a, output, b, input_ in connections]
    sequence = order if algorithm == "gauss-seidel" else [name for name, _ in instances]
    return dict(
        name="LoopContainer.fmu",
        step_size=step,
        auto_link=False,
        auto_input=True,
        auto_output=False,
        sequential=algorithm == "gauss-seidel",
        fmu=[files[name] for name in sequence],
        link=links,
        output=exposed,
    )


def add_algorithm(parser):
    parser.add_argument("--algorithm", choices=["jacobi", "gauss-seidel"], help="loop: default the system's")


def main():
    args = toolrun.parse_args(__doc__, "a cosim system JSON", add_algorithm)
    steps = toolrun.steps_of(args)
    with TemporaryDirectory(prefix="run_container_") as folder:
        if args.case == "plant":
            description = plant_container(folder, args.model, args.step)
            signals = read_csv(args.input)
            toolrun.input_table(args.input, args.step, steps)  # the rows must lie on the grid
        else:
            description = loop_container(folder, args.model, args.step, args.algorithm)
            signals = None
        container = build(folder, description)
        columns = [name for _, _, name in description["output"]]
        with toolrun.Stopwatch() as watch:
            result = fmpy.simulate_fmu(
                container,
                start_time=0.0,
                stop_time=args.stop,
                step_size=args.step,
                output_interval=args.step,
                input=signals,
                output=columns,
            )
    clock = toolrun.TimeCheck(args.step, args.time_tol)
    for k, time in enumerate(result["time"]):
        clock.see(k, float(time))
    clock.verify()
    toolrun.write_result(args, columns, ([row[n] for n in ["time"] + columns] for row in result))
    toolrun.write_facts(args, "FMU container", "%s %s" % (TOOL, package_version(TOOL)), steps, watch.seconds, clock.worst)


if __name__ == "__main__":
    main()
