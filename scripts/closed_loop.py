#!/usr/bin/env python3
"""Runs a system of FMUs with fmpy's FMU2Slave (FMU3Slave for an FMI 3.0 FMU) in the exact
call order of `cosim run`.

An independent re-implementation of the master's fixed-step algorithms (src/algorithm.rs,
docs/master.md), so that `cosim run` and fmpy can be compared to the last bit:

- each instance in declaration order: fmi2Instantiate, then its parameters (by name, in
  sorted order) and start values;
- fmi2SetupExperiment(start, stop) for all, fmi2EnterInitializationMode for all; every
  instance's outputs read once; one pass in data-flow order (an instance whose connected
  output depends on its inputs at initialization, per its InitialUnknowns, before the
  instances it feeds; else declared order), each instance getting its connected inputs set
  and its outputs read (repeated until nothing changes where those dependencies loop);
  fmi2ExitInitializationMode for all; every output read again; the row at the start time
  recorded;
- base step k, t_k = start + k*h (from the integer k, never accumulated):
  Jacobi: for every instance in order set inputs, fmi2DoStep(t_k, h); then read the
  outputs of all. Gauss-Seidel: for every instance in order set inputs, fmi2DoStep, read
  its outputs at once (later instances see them in the same step).
- per instance and type one get/set call, value references sorted ascending.
- an FMI 3.0 FMU as cosim calls it (docs/master.md, "FMI 3.0 FMUs"): its start and stop
  time go to fmi3EnterInitializationMode, Float64/Int32/Boolean travel as Real/Integer/
  Boolean, an Enumeration parameter is set with fmi3SetInt64.
- an FMI 3.0 FMU with a periodic input clock as cosim runs it (docs/master.md, "Clocked
  FMI 3.0 FMUs"): instantiated with eventModeUsed; its clock's interval and shift read in
  Initialization Mode (fmi3GetIntervalDecimal, fmi3GetShiftDecimal) unless written in the
  model description; after fmi3ExitInitializationMode fmi3UpdateDiscreteStates and
  fmi3EnterStepMode (a tick at the start time first); in a step its inputs are only
  copied, and at the end of a step that reaches a tick: fmi3EnterEventMode, fmi3SetClock,
  the copied inputs set, fmi3UpdateDiscreteStates, its outputs read, fmi3EnterStepMode.
  Between ticks its outputs hold.

The system is a cosim system JSON (the subset: fmus with path, name, parameters, start;
connections "a.x -> b.y", "a -> b" or {from, to}; start_time, stop_time, step_size,
output_interval, algorithm, order, record) or an SSP 1.0 archive (components,
connections, DefaultExperiment; step 1 ms as in cosim). The result has the columns of
`cosim run`: `time`, then `instance.variable` of every output of every instance (or the
`record` list), written with round-trip precision.

    .venv/bin/python scripts/closed_loop.py target/fmu/BalancingRobotSystem.ssp \\
        --algorithm jacobi --output loop_fmpy.csv [--param plant.m=0.21] [--stop 10]
"""

import argparse
import json
import os
import shutil
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
import zipfile

import fmpy
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave, fmi3Float64, fmi3IntervalQualifier, fmi3ValueReference

import resultcsv
import toolrun

SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
WIRE = {
    "Real": "Real",
    "Float64": "Real",
    "Integer": "Integer",
    "Int32": "Integer",
    "Enumeration": "Integer",
    "Boolean": "Boolean",
}


class Instance:
    def __init__(self, name, path, parameters, start):
        self.name = name
        self.md = read_model_description(path)
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.unzipdir = extract(path)
        self.fmi3 = self.md.fmiVersion.startswith("3.")
        self.fmu = (FMU3Slave if self.fmi3 else FMU2Slave)(
            guid=self.md.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        clocks = [v for v in self.md.modelVariables if v.type == "Clock"] if self.fmi3 else []
        self.clock = clocks[0] if clocks else None
        self.ticks = None  # (first, every) in steps, once initialized
        self.held = {}  # wire type -> the input values copied at the step's start
        if self.clock is not None:
            self.fmu.instantiate(loggingOn=False, eventModeUsed=True)
        else:
            self.fmu.instantiate(loggingOn=False)
        names = ("Float64", "Int32") if self.fmi3 else ("Real", "Integer")
        self.get = dict(zip(("Real", "Integer"), (getattr(self.fmu, "get" + n) for n in names)))
        self.put = dict(zip(("Real", "Integer"), (getattr(self.fmu, "set" + n) for n in names)))
        for values in (parameters, start):
            for key in sorted(values):
                self.set_one(self.variable(key), values[key])
        self.outputs = [v for v in self.md.modelVariables if v.causality == "output" and v.type in WIRE]
        self.values = {}  # output name -> last value read
        self.get_lists = {}  # wire type -> sorted [(vr, name)]
        self.set_lists = {}  # wire type -> sorted [(vr, name, (source instance, output name))]

    def variable(self, name):
        if name not in self.variables:
            raise SystemExit("instance '%s' has no variable '%s'" % (self.name, name))
        return self.variables[name]

    def set_one(self, variable, value):
        vr = [variable.valueReference]
        wire = WIRE[variable.type]
        if wire == "Real":
            self.put["Real"](vr, [float(value)])
        elif self.fmi3 and variable.type == "Enumeration":
            self.fmu.setInt64(vr, [int(value)])
        elif wire == "Integer":
            self.put["Integer"](vr, [int(value)])
        else:
            self.fmu.setBoolean(vr, [bool(value)])

    def enter_initialization_mode(self, start, stop):
        if self.fmi3:
            self.fmu.enterInitializationMode(startTime=start, stopTime=stop)
        else:
            self.fmu.enterInitializationMode()

    def copy_inputs(self):
        self.held = {
            wire: [source.values.get(out, 0) for _, _, (source, out) in entries]
            for wire, entries in self.set_lists.items()
        }

    def set_inputs(self):
        self.copy_inputs()
        self.set_held()

    def set_held(self):
        for wire, entries in self.set_lists.items():
            if not entries:
                continue
            vrs = [vr for vr, _, _ in entries]
            values = self.held[wire]
            if wire == "Real":
                self.put["Real"](vrs, [float(v) for v in values])
            elif wire == "Integer":
                self.put["Integer"](vrs, [int(v) for v in values])
            else:
                self.fmu.setBoolean(vrs, [bool(v) for v in values])

    def get_outputs(self):
        for wire, entries in self.get_lists.items():
            if not entries:
                continue
            vrs = [vr for vr, _ in entries]
            if wire in self.get:
                got = self.get[wire](vrs)
            else:
                got = [1 if b else 0 for b in self.fmu.getBoolean(vrs)]
            for (_, name), value in zip(entries, got):
                self.values[name] = value

    def schedule(self, h):
        """The clock's first tick and distance in steps of h, from the model description or
        (fixed without intervalDecimal) from the FMU in Initialization Mode."""
        if self.clock.intervalDecimal is not None:
            interval, shift = float(self.clock.intervalDecimal), float(self.clock.shiftDecimal or 0.0)
        else:
            vr = (fmi3ValueReference * 1)(self.clock.valueReference)
            intervals, qualifiers, shifts = (fmi3Float64 * 1)(), (fmi3IntervalQualifier * 1)(), (fmi3Float64 * 1)()
            self.fmu.getIntervalDecimal(vr, intervals, qualifiers)
            self.fmu.getShiftDecimal(vr, shifts)
            interval, shift = intervals[0], shifts[0]
        every, first = round(interval / h), round(shift / h)
        if every <= 0 or abs(every * h - interval) > 1e-9 * interval or abs(first * h - shift) > 1e-9 * max(h, shift):
            raise SystemExit("instance '%s': the clock does not tick on communication points" % self.name)
        self.ticks = (first, every)

    def ticks_at(self, k):
        first, every = self.ticks
        return k >= first and (k - first) % every == 0

    def tick_in_event_mode(self):
        self.fmu.setClock([self.clock.valueReference], [True])
        self.set_held()
        while self.fmu.updateDiscreteStates()[0]:
            pass
        self.get_outputs()

    def after_step(self, k):
        if self.clock is None:
            self.get_outputs()
        elif self.ticks_at(k):
            self.fmu.enterEventMode()
            self.tick_in_event_mode()
            self.fmu.enterStepMode()

    def leave_initial_event_mode(self):
        if self.ticks_at(0):
            self.tick_in_event_mode()
        else:
            self.fmu.updateDiscreteStates()
        self.fmu.enterStepMode()

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.unzipdir, ignore_errors=True)


def load_json(path):
    with open(path) as f:
        d = json.load(f)
    unsupported = [k for k in ("signals", "input_csv") if d.get(k)]
    unsupported += ["step_multiple of %s" % f["name"] for f in d["fmus"] if f.get("step_multiple", 1) != 1]
    if unsupported:
        raise SystemExit("%s: not supported by this loop: %s" % (path, ", ".join(unsupported)))
    base = os.path.dirname(os.path.abspath(path))
    fmus = [
        dict(name=f["name"], path=os.path.join(base, f["path"]), parameters=dict(f.get("parameters", {})), start=dict(f.get("start", {})))
        for f in d["fmus"]
    ]
    connections = []
    for c in d.get("connections", []):
        if isinstance(c, dict):
            connections.append((c["from"].strip(), c["to"].strip()))
        else:
            a, sep, b = c.partition("->")
            if not sep:
                raise SystemExit("connection %r: expected 'source -> destination'" % c)
            connections.append((a.strip(), b.strip()))
    return dict(
        fmus=fmus,
        connections=connections,
        start=float(d.get("start_time", 0.0)),
        stop=float(d["stop_time"]),
        step=float(d["step_size"]),
        output_interval=d.get("output_interval"),
        algorithm=d.get("algorithm", "gauss-seidel"),
        order=d.get("order", []),
        record=d.get("record", []),
        tmp=None,
    )


def load_ssp(path):
    tmp = tempfile.mkdtemp(prefix="closed_loop_")
    with zipfile.ZipFile(path) as z:
        z.extractall(tmp)
    root = ET.parse(os.path.join(tmp, "SystemStructure.ssd")).getroot()
    system = root.find(SSD + "System")
    fmus = []
    for c in system.find(SSD + "Elements").findall(SSD + "Component"):
        if c.find(SSD + "ParameterBindings") is not None:
            raise SystemExit("%s: parameter bindings are not supported by this loop" % path)
        fmus.append(dict(name=c.get("name"), path=os.path.join(tmp, c.get("source")), parameters={}, start={}))
    connections = [
        ("%s.%s" % (c.get("startElement"), c.get("startConnector")), "%s.%s" % (c.get("endElement"), c.get("endConnector")))
        for c in system.find(SSD + "Connections").findall(SSD + "Connection")
    ]
    experiment = root.find(SSD + "DefaultExperiment")
    start = float(experiment.get("startTime", 0.0)) if experiment is not None else 0.0
    stop = float(experiment.get("stopTime", 1.0)) if experiment is not None else 1.0
    return dict(
        fmus=fmus, connections=connections, start=start, stop=stop, step=1e-3, output_interval=None,
        algorithm="gauss-seidel", order=[], record=[], tmp=tmp,
    )


def depends_on_inputs(inst, output):
    """As cosim: whether an output's initial value may depend on an input of its instance
    (no evidence in the model description counts as yes)."""
    variable = inst.variables[output]
    if variable.initial == "exact":
        return False
    has_inputs = any(v.causality == "input" for v in inst.md.modelVariables)
    structure = inst.md.initialUnknowns + inst.md.outputs
    entry = next((u for u in structure if u.variable is variable), None)
    if entry is None or entry.dependencies is None:
        return has_inputs
    return any(d.causality == "input" for d in entry.dependencies)


def initial_order(instances, pairs):
    """As cosim: producers of input-dependent outputs before their consumers, else (and to
    break a loop) declared order; and whether there is a loop to iterate."""
    count = len(instances)
    edges = [
        (instances.index(s), instances.index(d))
        for s, out, d, _ in pairs
        if s is not d and depends_on_inputs(s, out)
    ]
    done, order, looped = [False] * count, [], False
    while len(order) < count:
        ready = [c for c in range(count) if not done[c] and all(to != c or done[a] for a, to in edges)]
        if not ready:
            looped = True
        nxt = ready[0] if ready else next(c for c in range(count) if not done[c])
        done[nxt] = True
        order.append(nxt)
    return [instances[i] for i in order], looped


def gauss_seidel_order(names, declared, links):
    """As cosim: the declared order, else sources before the instances they feed; in a
    loop the instance declared first goes first."""
    if declared:
        return [names.index(n) for n in declared]
    done, order = [False] * len(names), []
    while len(order) < len(names):
        ready = [c for c in range(len(names)) if not done[c] and all(to != c or done[a] or a == c for a, to in links)]
        nxt = ready[0] if ready else next(c for c in range(len(names)) if not done[c])
        done[nxt] = True
        order.append(nxt)
    return order


def run(system, algorithm, output):
    names = [f["name"] for f in system["fmus"]]
    instances = [Instance(f["name"], f["path"], f["parameters"], f["start"]) for f in system["fmus"]]
    by_name = dict(zip(names, instances))

    def split(text):
        inst, sep, var = text.partition(".")
        if inst not in by_name:
            raise SystemExit("no instance named '%s' (instances: %s)" % (inst, ", ".join(names)))
        return by_name[inst], var if sep else None

    # Connections, the shorthand "a -> b" expanded to same-named outputs and inputs.
    pairs = []
    for a, b in system["connections"]:
        (src, out), (dst, inp) = split(a), split(b)
        if out is None and inp is None:
            for v in src.outputs:
                if v.name in dst.variables and dst.variables[v.name].causality == "input":
                    pairs.append((src, v.name, dst, v.name))
        else:
            pairs.append((src, out, dst, inp))
    # Recorded columns: every output of every instance, or the record list.
    recorded = []
    for entry in system["record"] or names:
        inst, var = split(entry)
        recorded += [(inst, v.name) for v in inst.outputs] if var is None else [(inst, var)]
    for inst in instances:
        wanted = {name for i, name in recorded if i is inst} | {out for s, out, _, _ in pairs if s is inst}
        for wire in ("Real", "Integer", "Boolean"):
            inst.get_lists[wire] = sorted(
                (inst.variables[n].valueReference, n) for n in wanted if WIRE[inst.variables[n].type] == wire
            )
            inst.set_lists[wire] = sorted(
                (dst.variables[inp].valueReference, inp, (src, out))
                for src, out, dst, inp in pairs
                if dst is inst and WIRE[dst.variables[inp].type] == wire
            )
    links = [(instances.index(s), instances.index(d)) for s, _, d, _ in pairs]
    if algorithm == "jacobi":
        order = [instances[i] for i in range(len(instances))]
    else:
        order = [instances[i] for i in gauss_seidel_order(names, system["order"], links)]

    start, stop, h = system["start"], system["stop"], system["step"]
    steps = round((stop - start) / h)
    decimation = round(system["output_interval"] / h) if system["output_interval"] else 1
    columns = ["time"] + ["%s.%s" % (i.name, v) for i, v in recorded]

    def row(k):
        return [resultcsv.grid_time(start, h, k)] + [i.values[v] for i, v in recorded]

    for inst in instances:
        if not inst.fmi3:
            inst.fmu.setupExperiment(startTime=start, stopTime=stop)
    for inst in instances:
        inst.enter_initialization_mode(start, stop)
    for inst in instances:
        inst.get_outputs()
    init_order, looped = initial_order(instances, pairs)
    for _ in range(100):
        before = [dict(inst.values) for inst in instances]
        for inst in init_order:
            inst.set_inputs()
            inst.get_outputs()
        if not looped or before == [inst.values for inst in instances]:
            break
    clocked = [inst for inst in instances if inst.clock is not None]
    for inst in clocked:
        inst.schedule(h)
    for inst in instances:
        inst.fmu.exitInitializationMode()
    for inst in clocked:
        inst.leave_initial_event_mode()
    for inst in instances:
        if inst.clock is None:
            inst.get_outputs()
    rows = [row(0)]
    loop_start = time.perf_counter()
    for k in range(steps):
        t = resultcsv.grid_time(start, h, k)
        if algorithm == "jacobi":
            for inst in order:
                inst.copy_inputs() if inst.clock is not None else inst.set_inputs()
                inst.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            for inst in order:
                inst.after_step(k + 1)
        else:
            for inst in order:
                inst.copy_inputs() if inst.clock is not None else inst.set_inputs()
                inst.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
                inst.after_step(k + 1)
        if (k + 1) % decimation == 0:
            rows.append(row(k + 1))
    seconds = time.perf_counter() - loop_start
    for inst in instances:
        inst.free()
    resultcsv.write(output, columns, rows)
    return steps, seconds


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("system", help="a cosim system .json or an SSP 1.0 .ssp")
    parser.add_argument("--algorithm", choices=["jacobi", "gauss-seidel"], help="default: the system's (SSP: gauss-seidel)")
    parser.add_argument("--output", "-o", default="results_fmpy.csv")
    parser.add_argument("--start", type=float)
    parser.add_argument("--stop", type=float)
    parser.add_argument("--step", type=float)
    parser.add_argument("--param", action="append", default=[], metavar="INSTANCE.NAME=VALUE")
    parser.add_argument("--facts", help="write the run's facts (tool, version, steps, seconds) to this JSON file")
    args = parser.parse_args()
    system = load_ssp(args.system) if args.system.endswith(".ssp") else load_json(args.system)
    try:
        for key in ("start", "stop", "step"):
            if getattr(args, key) is not None:
                system[key] = getattr(args, key)
        for p in args.param:
            target, sep, value = p.partition("=")
            inst, dot, name = target.partition(".")
            spec = [f for f in system["fmus"] if f["name"] == inst]
            if not (sep and dot and spec):
                raise SystemExit("--param %s: expected INSTANCE.NAME=VALUE with an instance of the system" % p)
            spec[0]["parameters"][name] = value.lower() == "true" if value.lower() in ("true", "false") else float(value)
        steps, seconds = run(system, args.algorithm or system["algorithm"], args.output)
        toolrun.write_facts(args, "fmpy FMU2Slave loop", "fmpy " + fmpy.__version__, steps, seconds, None)
    finally:
        if system["tmp"]:
            shutil.rmtree(system["tmp"], ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
