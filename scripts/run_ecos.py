#!/usr/bin/env python3
"""Runs the plant alone or the closed loop in ecos (a C++ SSP master) through ecospy, and
writes the result CSV.

- plant: the FMU as the only model of an ecos simulation structure; a pre-step listener
  sets its (Real) inputs from the input CSV (the value of row k during the step from t_k).
- loop: the SSP archive as ecos reads it (`EcosSimulation(ssp_path=...)`).

`init()` initializes every model (fmi2SetupExperiment, initialization mode, one exchange
of the connections, exit), so the row at t = 0 is read right after it. Each step: every
model steps (on worker threads), then the connections copy outputs to inputs: a Jacobi
exchange. ecos accumulates its time in floating point (`t += h`: 10,000 steps of 1 ms
end at 9.999999999999897), so rows are labelled k*h and the tool's time is checked
against k*h within --time-tol (1e-11 s; measured: 1.0e-12 s). Outputs are read with `get_real` / `get_integer`
/ `get_bool` ("instance::variable") in a post-step listener.

    .venv/bin/python scripts/run_ecos.py plant target/fmu/BalancingRobot.fmu \\
        --input plant_in.csv --output ecos_plant.csv
    .venv/bin/python scripts/run_ecos.py loop target/fmu/BalancingRobotSystem.ssp \\
        --output ecos_loop.csv
"""

import os
import zipfile
from importlib.metadata import version as package_version
from tempfile import TemporaryDirectory
import xml.etree.ElementTree as ET

from ecospy import EcosLib, EcosSimulation, EcosSimulationStructure, SimulationListener

import resultcsv
import toolrun

SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
PLANT = "plant"  # the instance name of the plant-alone case


def ssp_components(path, folder):
    """(name, FMU path) of every component of the SSP, the FMUs extracted into `folder`."""
    with zipfile.ZipFile(path) as archive:
        archive.extractall(folder)
    root = ET.parse(os.path.join(folder, "SystemStructure.ssd")).getroot()
    return [(c.get("name"), os.path.join(folder, c.get("source"))) for c in root.iter(SSD + "Component")]


class Recorder(SimulationListener):
    """Sets the inputs of step k before it and records every output after it."""

    def __init__(self, simulation, components, qualified, table, time_check):
        self.simulation, self.table, self.time_check = simulation, table, time_check
        getters = {
            "Real": simulation.get_real,
            "Integer": simulation.get_integer,
            "Boolean": lambda name: int(simulation.get_bool(name)),
        }
        # FMI 3.0's names of the same types (ecos imports either version).
        getters.update(Float64=getters["Real"], Int32=getters["Integer"])
        self.reads, self.columns = [], []
        for instance, fmu in components:
            for name, kind, _ in toolrun.outputs(fmu):
                self.reads.append((getters[kind], "%s::%s" % (instance, name)))
                self.columns.append("%s.%s" % (instance, name) if qualified else name)
        self.k, self.rows, self.error = 0, [], None

    def record(self):
        time = resultcsv.grid_time(0.0, self.time_check.step, self.k)
        self.rows.append([time] + [get(name) for get, name in self.reads])

    def pre(self, info):
        self.guarded(self.set_inputs)

    def post(self, info):
        self.guarded(self.after_step, info.time)

    def set_inputs(self):
        for name, values in self.table.items():
            self.simulation.set_real("%s::%s" % (PLANT, name), float(values[self.k]))

    def after_step(self, tool_time):
        self.k += 1
        self.time_check.see(self.k, tool_time)
        self.record()

    def guarded(self, action, *args):
        """ecos calls the listener from C++, where a Python exception would only be printed:
        keep the first one for `main` to raise."""
        try:
            action(*args)
        except Exception as error:  # noqa: BLE001 - re-raised by main
            self.error = self.error or error


def main():
    args = toolrun.parse_args(__doc__, "the SSP archive")
    EcosLib.set_log_level("warn")
    steps = toolrun.steps_of(args)
    with TemporaryDirectory(prefix="run_ecos_") as folder:
        if args.case == "plant":
            components = [(PLANT, args.model)]
            structure = EcosSimulationStructure()
            structure.add_model(PLANT, args.model)
            simulation = EcosSimulation(structure=structure, step_size=args.step)
            table = toolrun.input_table(args.input, args.step, steps)
        else:
            components = ssp_components(args.model, folder)
            simulation = EcosSimulation(ssp_path=args.model, step_size=args.step)
            table = {}
        recorder = Recorder(simulation, components, args.case == "loop", table, toolrun.TimeCheck(args.step, args.time_tol))
        simulation.add_listener("recorder", recorder)
        with toolrun.Stopwatch() as watch:
            if not simulation.init():
                raise SystemExit("ecos: init failed: %s" % EcosLib.get_last_error())
            recorder.record()
            simulation.step(steps)
        simulation.terminate()
        simulation.free()
    if recorder.error:
        raise recorder.error
    if recorder.k != steps or len(recorder.rows) != steps + 1:
        raise SystemExit("ecos: %d steps and %d rows, %d steps expected" % (recorder.k, len(recorder.rows), steps))
    recorder.time_check.verify()
    toolrun.write_result(args, recorder.columns, recorder.rows)
    version = "ecospy %s (ecos %s)" % (package_version("ecospy"), EcosLib.version())
    toolrun.write_facts(args, "ecos", version, steps, watch.seconds, recorder.time_check.worst)


if __name__ == "__main__":
    main()
