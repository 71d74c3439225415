#!/usr/bin/env python3
"""Runs the plant alone or the closed loop in libcosim (the Open Simulation Platform's
master) through libcosimpy, and writes the result CSV.

- plant: the FMU as the only slave of a fixed-step execution; its inputs are set from
  the input CSV through an override manipulator before each step (the value of row k
  during the step from t_k).
- loop, an `.ssp`: the archive as libcosim reads it (`cosim_ssp_fixed_step_execution_create`),
  connections, Integer ones included, made by libcosim's own SSP loader.
- loop, a `.json`: a cosim system file without parameters or signals (as
  systems/robot.json), wired through libcosimpy's API: one local slave per instance, one
  `connect_*_variables` per connection. libcosimpy 0.0.6's `connect_integer_variables`
  raises AttributeError (it calls `__connect_integer_variables`, but the wrapper is
  stored as `__connect_int_variables`); the workaround gives the execution the name it
  looks for.

libcosim counts time in integer nanoseconds (1 ms = 1,000,000 ns); the first call to
`step` initializes the execution (start values, then fmi2SetupExperiment, initialization
mode with one exchange, then the step), so the initialized state at t = 0 cannot be
observed from Python: the result's rows start at t = h. Outputs are read with a
last-value observer after every step; each step is Jacobi-like: every slave steps (on
libcosim's worker threads), then the connections carry the outputs to the inputs.

    .venv/bin/python scripts/run_libcosim.py plant target/fmu/BalancingRobot.fmu \\
        --input plant_in.csv --output libcosim_plant.csv
    .venv/bin/python scripts/run_libcosim.py loop target/fmu/BalancingRobotSystem.ssp \\
        --output libcosim_loop.csv
    .venv/bin/python scripts/run_libcosim.py loop systems/robot.json --output libcosim_json.csv
"""

from ctypes import Structure, c_int

from libcosimpy.__about__ import __version__ as libcosimpy_version
from libcosimpy._internal import libcosimc, wrap_function
from libcosimpy.CosimEnums import CosimVariableCausality, CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

import resultcsv
import toolrun

NANOSECONDS = 1_000_000_000


class Version(Structure):
    _fields_ = [("major", c_int), ("minor", c_int), ("patch", c_int)]


def version():
    libcosim = wrap_function(lib=libcosimc(), funcname="cosim_libcosim_version", argtypes=[], restype=Version)()
    return "libcosimpy %s (libcosim %d.%d.%d)" % (libcosimpy_version, libcosim.major, libcosim.minor, libcosim.patch)


class Recorder:
    """Reads every output of every slave after a step: one observer call per slave and type."""

    def __init__(self, execution, observer, qualified):
        self.observer = observer
        self.columns, self.reads = [], []
        slaves = sorted(execution.slave_infos(), key=lambda s: s.index)
        for slave in slaves:
            variables = [v for v in execution.slave_variables(slave.index) if v.causality == CosimVariableCausality.OUTPUT.value]
            for kind in (CosimVariableType.REAL, CosimVariableType.INTEGER, CosimVariableType.BOOLEAN):
                chosen = [v for v in variables if v.type == kind.value]
                if chosen:
                    self.reads.append((slave.index, kind, [v.reference for v in chosen]))
                    prefix = slave.name.decode() + "." if qualified else ""
                    self.columns += [prefix + v.name.decode() for v in chosen]

    def row(self, time):
        values = [time]
        for index, kind, references in self.reads:
            if kind == CosimVariableType.REAL:
                values += self.observer.last_real_values(index, references)
            elif kind == CosimVariableType.INTEGER:
                values += self.observer.last_integer_values(index, references)
            else:
                values += [int(b) for b in self.observer.last_boolean_values(index, references)]
        return values


def input_setter(execution, index, table):
    """A function of k that overrides every input of the table with its row-k value."""
    manipulator = CosimManipulator.create_override()
    execution.add_manipulator(manipulator)
    by_name = {v.name.decode(): v for v in execution.slave_variables(index)}
    missing = [name for name in table if name not in by_name]
    if missing:
        raise SystemExit("the FMU has no input %s" % ", ".join(missing))

    def set_inputs(k):
        for name, values in table.items():
            variable = by_name[name]
            if variable.type == CosimVariableType.REAL.value:
                manipulator.slave_real_values(index, [variable.reference], [float(values[k])])
            elif variable.type == CosimVariableType.INTEGER.value:
                manipulator.slave_integer_values(index, [variable.reference], [int(values[k])])
            else:
                manipulator.slave_boolean_values(index, [variable.reference], [bool(values[k])])

    return set_inputs, manipulator


def with_integer_connections(execution):
    """The workaround for libcosimpy 0.0.6's connect_integer_variables (see above)."""
    execution._CosimExecution__connect_integer_variables = execution._CosimExecution__connect_int_variables
    return execution


def execution_from_system(path, step_ns):
    """A system JSON wired through the API; returns the execution and its slaves (which
    must outlive it)."""
    instances, connections, _, _ = toolrun.load_system(path)
    execution = with_integer_connections(CosimExecution.from_step_size(step_ns))
    slaves = [CosimLocalSlave(fmu_path=fmu, instance_name=name) for name, fmu in instances]
    index = {name: execution.add_local_slave(slave) for (name, _), slave in zip(instances, slaves)}
    variables = {name: {v.name.decode(): v for v in execution.slave_variables(i)} for name, i in index.items()}
    connect = {
        CosimVariableType.REAL.value: execution.connect_real_variables,
        CosimVariableType.INTEGER.value: execution.connect_integer_variables,
        CosimVariableType.BOOLEAN.value: execution.connect_boolean_variables,
    }
    for source, output, target, input_ in connections:
        variable = variables[source][output]
        status = connect[variable.type](index[source], variable.reference, index[target], variables[target][input_].reference)
        if status != 0:
            raise SystemExit("libcosim: cannot connect %s.%s -> %s.%s" % (source, output, target, input_))
    return execution, slaves


def no_inputs(_k):
    """The closed loop has no inputs from outside."""


def build(args, step_ns, steps):
    """The execution, the function that sets the inputs of step k, and what must outlive
    the execution."""
    if args.case == "plant":
        execution = CosimExecution.from_step_size(step_ns)
        slave = CosimLocalSlave(fmu_path=args.model, instance_name="plant")
        index = execution.add_local_slave(slave)
        set_inputs, manipulator = input_setter(execution, index, toolrun.input_table(args.input, args.step, steps))
        return execution, set_inputs, [slave, manipulator]
    if args.model.endswith(".json"):
        execution, slaves = execution_from_system(args.model, step_ns)
        return execution, no_inputs, slaves
    return CosimExecution.from_ssp_file(args.model, step_size=step_ns), no_inputs, []


def main():
    args = toolrun.parse_args(__doc__, "the SSP archive or a system JSON")
    log_output_level(CosimLogLevel.WARNING)
    step_ns = round(args.step * NANOSECONDS)
    steps = toolrun.steps_of(args)
    execution, set_inputs, _keep_alive = build(args, step_ns, steps)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    recorder = Recorder(execution, observer, qualified=args.case == "loop")
    clock = toolrun.TimeCheck(args.step, args.time_tol)
    rows = []
    with toolrun.Stopwatch() as watch:
        for k in range(steps):
            set_inputs(k)
            if not execution.step(1):
                raise SystemExit("libcosim: step %d failed: %s" % (k, execution.status()))
            clock.see(k + 1, execution.status().current_time / NANOSECONDS)
            rows.append(recorder.row(resultcsv.grid_time(0.0, args.step, k + 1)))
    clock.verify()
    toolrun.write_result(args, recorder.columns, rows)
    toolrun.write_facts(args, "libcosim", version(), steps, watch.seconds, clock.worst)


if __name__ == "__main__":
    main()
