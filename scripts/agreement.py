#!/usr/bin/env python3
"""Runs every installed FMI tool on the same cases, compares each run with the `cosim` run
that has the same exchange semantics, and writes the agreement table (docs/agreement.md).

The cases: the plant alone (the motor-command profile of input_profile.py) and the
closed loop (target/fmu/BalancingRobotSystem.ssp, or systems/robot.json for the FMU
container and libcosim's API), 10 s at 1 ms, every realistic sensor effect on. Each tool runs through its
script in this folder (fmu_alone.py, closed_loop.py, run_ssp.py, run_libcosim.py,
run_ecos.py, run_container.py), `cosim` with the matching command and `--algorithm`;
compare_results.py's comparison decides: exact (every output of every common row equal)
or not. A closed loop also fails when the robot falls in the tool's run (`plant.fallen`
ever 1). Semantics: docs/cross-tool.md.

The `-fmi3` cases run the tool on the FMI 3.0 builds (target/fmu/fmi3/) and compare it with
`cosim` on the FMI 2.0 ones: the same model behind either export layer, so the same rows.
Tools that cannot import FMI 3.0 are listed with why (FMI3_NOT_RUN).

    .venv/bin/python scripts/agreement.py --cosim target/release/cosim --fmu-dir target/fmu \\
        [--case ecos-loop ...] [--markdown docs/agreement.md] [--work DIR]

Without --case every case of every installed tool runs, and a tool that is not installed
is listed as not run, with why; a case named with --case must run. Exit status: 0 when
every case that ran agrees, 1 when one does not (or fails to run), 2 on bad usage.
"""

import argparse
import importlib
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass

import compare_results
import resultcsv

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

# What each tool needs importable, and what installs it.
SETUP = "run scripts/setup-venv.sh"
TOOLS = {
    "fmpy": ("fmpy", SETUP),
    "fmpy.ssp": ("fmpy.ssp.simulation", SETUP),
    "libcosim": ("libcosimpy.CosimExecution", SETUP),
    "ecos": ("ecospy", SETUP + "; ecos also needs the Debian package libtbb12"),
    "FMU container": ("fmu_manipulation_toolbox", SETUP),
}

# Every run, the tool's and cosim's, ends with these: the same span and step for both.
TIMES = ["--stop", "{stop}", "--step", "{step}"]
PLANT_TOOL_ARGS = ["plant", "{plant}", "--input", "{input}"]
PLANT_COSIM = ["simulate", "{plant}", "--input", "{input}"]


def loop_cosim(system, algorithm):
    return ["run", system, "--no-plot", "--algorithm", algorithm]


@dataclass
class Case:
    name: str
    tool: str
    kind: str  # "plant" or "loop"
    script: list  # the tool's script and its arguments ({placeholders} filled in by run_case)
    cosim: list  # the cosim command that has the same semantics
    semantics: str


def tool_plant(name, tool, script, semantics):
    """A tool's plant case: its script in plant mode, against `cosim simulate`."""
    return Case(name, tool, "plant", [script] + PLANT_TOOL_ARGS, PLANT_COSIM, semantics)


def tool_jacobi_loop(name, tool, script, system, semantics):
    """A tool's closed loop on `system` (its script in loop mode), against `cosim run` Jacobi."""
    return Case(name, tool, "loop", [script, "loop", system], loop_cosim(system, "jacobi"), semantics)


CASES = [
    Case("fmpy-plant", "fmpy", "plant", ["fmu_alone.py", "{plant}", "--input", "{input}"],
         PLANT_COSIM, "`fmpy.simulate_fmu`: the input of row k set before the step from t_k, outputs read after it, t_k = k·h"),
    Case("fmpy-loop-jacobi", "fmpy", "loop", ["closed_loop.py", "{ssp}", "--algorithm", "jacobi"],
         loop_cosim("{ssp}", "jacobi"), "FMU2Slave in cosim's own Jacobi order (docs/master.md): one exchange at initialization, t_k = k·h"),
    Case("fmpy-loop-gauss-seidel", "fmpy", "loop",
         ["closed_loop.py", "{ssp}", "--algorithm", "gauss-seidel"],
         loop_cosim("{ssp}", "gauss-seidel"), "FMU2Slave in cosim's own Gauss-Seidel order, plant then controller"),
    Case("fmpy-ssp-loop", "fmpy.ssp", "loop", ["run_ssp.py", "{ssp}", "--label", "grid"],
         loop_cosim("{ssp}", "jacobi") + ["--no-initial-exchange"],
         "Jacobi; no exchange at initialization (every input 0.0 in the first step); rows labelled with the step's start, "
         "relabelled (k+1)·h; time accumulated (`t += h`, 10,001 steps)"),
    tool_plant("libcosim-plant", "libcosim", "run_libcosim.py",
               "override manipulator sets the input before each step; time in integer nanoseconds"),
    tool_jacobi_loop("libcosim-loop", "libcosim", "run_libcosim.py", "{ssp}",
                     "Jacobi (every slave steps on a worker thread, then the connections carry outputs to inputs); "
                     "one exchange at initialization; time in integer nanoseconds; first row t = h"),
    tool_jacobi_loop("libcosim-loop-json", "libcosim", "run_libcosim.py", "{system}",
                     "the same, wired through libcosimpy's API from `systems/robot.json` (with the workaround for "
                     "Integer connections)"),
    tool_plant("ecos-plant", "ecos", "run_ecos.py",
               "pre-step listener sets the input before each step; time accumulated (≤ 1.0e-12 s off k·h)"),
    tool_jacobi_loop("ecos-loop", "ecos", "run_ecos.py", "{ssp}",
                     "Jacobi (models step on worker threads, then the connections copy outputs to inputs); one "
                     "exchange at initialization; time accumulated (≤ 1.0e-12 s off k·h)"),
    Case("ecos-loop-fmi3", "ecos", "loop", ["run_ecos.py", "loop", "{ssp3}"], loop_cosim("{ssp}", "jacobi"),
         "ecos-loop on the SSP of the FMI 3.0 pair (ecos skips the Enumeration parameters, which the SSP does not set); "
         "cosim on the FMI 2.0 pair"),
    Case("fmpy-plant-fmi3", "fmpy", "plant", ["fmu_alone.py", "{plant3}", "--input", "{input}"],
         PLANT_COSIM, "the FMI 3.0 plant under `fmpy.simulate_fmu` (FMU3Slave), as fmpy-plant; cosim on the FMI 2.0 plant"),
    Case("fmpy-loop-gauss-seidel-fmi3", "fmpy", "loop",
         ["closed_loop.py", "{ssp3}", "--algorithm", "gauss-seidel"],
         loop_cosim("{ssp}", "gauss-seidel"),
         "the FMI 3.0 pair as FMU3Slaves in cosim's own Gauss-Seidel order (times into fmi3EnterInitializationMode); "
         "cosim on the FMI 2.0 pair"),
    Case("fmpy-loop-clocked-fmi3", "fmpy", "loop",
         ["closed_loop.py", "{system3clocked}", "--algorithm", "gauss-seidel"],
         loop_cosim("{system}", "gauss-seidel"),
         "the FMI 3.0 plant and the clocked FMI 3.0 controller as FMU3Slaves in cosim's own Gauss-Seidel order, the "
         "controller's ticks in Event Mode (fmi3SetClock, fmi3UpdateDiscreteStates; docs/master.md); cosim on the "
         "FMI 2.0 pair of `systems/robot.json`"),
    tool_plant("container-plant", "FMU container", "run_container.py",
               "the plant alone in a container, inputs exposed, run by `fmpy.simulate_fmu`"),
    Case("container-loop-jacobi", "FMU container", "loop",
         ["run_container.py", "loop", "{system}", "--algorithm", "jacobi"],
         loop_cosim("{system}", "jacobi"),
         "default (parallel) schedule: every FMU steps from the previous step's values (Jacobi); links not exchanged "
         "at initialization; run by `fmpy.simulate_fmu`"),
    Case("container-loop-gauss-seidel", "FMU container", "loop",
         ["run_container.py", "loop", "{system}", "--algorithm", "gauss-seidel"],
         loop_cosim("{system}", "gauss-seidel"),
         "`sequential` schedule in the system's order, plant then controller (Gauss-Seidel); run by `fmpy.simulate_fmu`"),
]


# The tools here that cannot import FMI 3.0 FMUs, and why (checked with their releases in the venv).
FMI3_NOT_RUN = [
    ("libcosim", "libcosim 0.11 imports FMI 1.0 and 2.0 only (its FMI 3.0 import is not released)"),
    ("FMU container", "fmu-manipulation-toolbox 2.0 builds containers of FMI 2.0 FMUs only"),
    ("fmpy.ssp", "fmpy's SSP simulation instantiates FMI 2.0 slaves only (fmpy.ssp.simulation uses FMU2Slave)"),
]


def installed(tool):
    """None when the tool can run here, else why not."""
    module, setup = TOOLS[tool]
    try:
        importlib.import_module(module)
    except Exception as error:  # noqa: BLE001 - any import failure means "not run"
        return "%s cannot be imported: %s (%s)" % (module, error, setup)
    return None


def run(command, what):
    """Runs a command; returns what it printed (stdout and stderr)."""
    done = subprocess.run(command, capture_output=True, text=True, cwd=ROOT)
    printed = done.stdout + done.stderr
    if done.returncode != 0:
        raise RuntimeError("%s failed (exit %d): %s\n%s" % (what, done.returncode, " ".join(command), printed))
    return printed


def prepare(work, fmu_dir, stop, step):
    """The files every case shares: the input CSV and the robot system with absolute paths."""
    places = dict(
        plant=os.path.join(fmu_dir, "BalancingRobot.fmu"),
        ssp=os.path.join(fmu_dir, "BalancingRobotSystem.ssp"),
        plant3=os.path.join(fmu_dir, "fmi3", "BalancingRobot.fmu"),
        ssp3=os.path.join(fmu_dir, "fmi3", "BalancingRobotSystem.ssp"),
        input=os.path.join(work, "plant_in.csv"),
        system=os.path.join(work, "robot.json"),
        system3clocked=os.path.join(work, "robot-fmi3-clocked.json"),
        stop=repr(stop),
        step=repr(step),
    )
    for key in ("plant", "ssp", "plant3", "ssp3"):
        if not os.path.exists(places[key]):
            raise SystemExit("%s is missing: run `cargo xtask package` first" % places[key])
    run([sys.executable, os.path.join(HERE, "input_profile.py"), "--stop", repr(stop), "--step", repr(step), "--output", places["input"]],
        "input_profile.py")
    with open(os.path.join(ROOT, "systems", "robot.json")) as f:
        system = json.load(f)
    for fmu in system["fmus"]:
        fmu["path"] = os.path.join(fmu_dir, os.path.basename(fmu["path"]))
    with open(places["system"], "w") as out:
        json.dump(system, out, indent=1)
    # The same system with the FMI 3.0 plant and the clocked FMI 3.0 controller.
    for fmu in system["fmus"]:
        name = os.path.basename(fmu["path"])
        clocked = os.path.join("fmi3", "clocked") if name == "PDController.fmu" else "fmi3"
        fmu["path"] = os.path.join(fmu_dir, clocked, name)
    with open(places["system3clocked"], "w") as out:
        json.dump(system, out, indent=1)
    return places


def fill(arguments, places):
    return [argument.format(**places) for argument in arguments]


def column(names_columns, name):
    names, columns = names_columns
    return columns[names.index(name)]


def compare(case, cosim_csv, tool_csv):
    """The comparison's per-variable reports and the list of what is wrong."""
    reference, result = resultcsv.read(cosim_csv), resultcsv.read(tool_csv)
    reports, _ = compare_results.compare(reference, result, reference[0][1:], 0.0, 0.0, 0.0, {})
    wrong = [
        "%s differs at %d points (worst by %.3g at t=%.6g)" % (r["name"], r["out"], r["excess"], r["excess_at"])
        for r in reports
        if r["out"]
    ]
    if case.kind == "loop" and any(column(result, "plant.fallen")):
        wrong.append("the robot fell in the %s run" % case.tool)
    return reports, wrong


def run_case(case, places, work, cosim):
    """Runs the tool and cosim; returns the row of the table as a dict."""
    out = dict(case=case.name, tool=case.tool, kind=case.kind, semantics=case.semantics)
    tool_csv, facts = os.path.join(work, case.name + ".csv"), os.path.join(work, case.name + ".json")
    cosim_csv = os.path.join(work, case.name + "-cosim.csv")
    script = [sys.executable, os.path.join(HERE, case.script[0])] + fill(case.script[1:] + TIMES, places)
    run(script + ["--output", tool_csv, "--facts", facts], case.script[0])
    cosim_command = [cosim] + fill(case.cosim + TIMES, places) + ["--output", cosim_csv]
    cosim_out = run(cosim_command, "cosim")
    with open(facts) as f:
        out["facts"] = json.load(f)
    per_step = re.search(r"\(([0-9.]+) µs per step\)", cosim_out)
    out["cosim_us_per_step"] = float(per_step.group(1)) if per_step else None
    out["compared_with"] = cosim_label(case)
    reports, wrong = compare(case, cosim_csv, tool_csv)
    by_name = {r["name"]: r for r in reports}
    theta, p = ("theta", "p") if case.kind == "plant" else ("plant.theta", "plant.p")
    out["max_dtheta"] = by_name[theta]["max_diff"]
    out["max_dp"] = by_name[p]["max_diff"]
    out["wrong"] = wrong
    return out


def cosim_label(case):
    """`cosim simulate` or `cosim run --algorithm NAME [--no-initial-exchange]`: what the case is compared with."""
    if "--algorithm" in case.cosim:
        options = case.cosim[case.cosim.index("--algorithm"):]
        return "`cosim %s %s`" % (case.cosim[0], " ".join(options))
    return "`cosim %s`" % case.cosim[0]


def verdict(row):
    if "error" in row:
        return "FAILED: " + row["error"].splitlines()[0]
    if row["wrong"]:
        return "DIFFERS: " + "; ".join(row["wrong"])
    return "exact"


def print_report(row):
    print("%-28s %s" % (row["case"], verdict(row)))
    if "error" in row:
        print(row["error"])
    elif row["wrong"]:
        for line in row["wrong"]:
            print("    " + line)
    else:
        print("    max |dtheta| %.3g rad, max |dp| %.3g m" % (row["max_dtheta"], row["max_dp"]))


def micro(seconds, steps):
    return "%.1f" % (seconds / steps * 1e6)


def markdown(rows, not_run, stop, step):
    lines = [
        "# Agreement of other FMI tools with `cosim`",
        "",
        "Generated by `cargo xtask agreement` (`scripts/agreement.py`) on %s, %s %s, %d cores; do not edit by hand."
        % (time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), platform.system(), platform.machine(), os.cpu_count()),
        "",
        "Every case runs %g s at %g s: the plant alone (the motor-command profile of `scripts/input_profile.py`, "
        "13 outputs) and the closed loop (`BalancingRobotSystem.ssp`, or `systems/robot.json` where the case says so; "
        "21 outputs), every realistic sensor effect on. Δ = tool − `cosim` at the same time, over every row both have. "
        "*exact*: every output of every row identical; [cross-tool.md](cross-tool.md) says how each tool "
        "exchanges values and why. "
        "µs per step: the wall-clock time of the stepping loop divided by the steps (the tool's loop with recording "
        "every output through its Python API; `cosim`'s as it prints it)." % (stop, step),
        "",
        "| tool | version | case | exchange semantics | compared with | max \\|Δθ\\| (rad) | max \\|Δp\\| (m) | agreement | µs/step | µs/step cosim |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        if "error" in row:
            lines.append("| %s | | %s | %s | | | | %s | | |" % (row["tool"], row["case"], row["semantics"], verdict(row)))
            continue
        facts = row["facts"]
        agreement = verdict(row)
        lines.append(
            "| %s | %s | %s | %s | %s | %.3g | %.3g | %s | %s | %s |"
            % (row["tool"], facts["version"], row["case"], row["semantics"], row["compared_with"], row["max_dtheta"],
               row["max_dp"], agreement, micro(facts["seconds"], facts["steps"]),
               "%.2f" % row["cosim_us_per_step"] if row["cosim_us_per_step"] is not None else "")
        )
    lines += ["", "## Not run", ""]
    lines += ["- %s: %s" % (tool, why) for tool, why in not_run] if not_run else ["Every tool ran."]
    lines += ["", "## Not run on FMI 3.0", ""]
    lines += ["- %s: %s" % (tool, why) for tool, why in FMI3_NOT_RUN]
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cosim", required=True, help="the cosim binary")
    parser.add_argument("--fmu-dir", required=True, help="the packed FMUs and BalancingRobotSystem.ssp")
    parser.add_argument("--case", action="append", choices=[c.name for c in CASES], help="run only these (repeatable)")
    parser.add_argument("--markdown", help="write the table here (docs/agreement.md)")
    parser.add_argument("--work", help="folder to keep the result files in (default: a temporary one, removed after)")
    parser.add_argument("--stop", type=float, default=10.0)
    parser.add_argument("--step", type=float, default=1e-3)
    args = parser.parse_args()
    if args.work:
        os.makedirs(args.work, exist_ok=True)
        return run_cases(args, args.work)
    # About 90 MB of result files per run: gone after it, so that runs do not fill the disk.
    with tempfile.TemporaryDirectory(prefix="agreement_") as work:
        return run_cases(args, work)


def run_cases(args, work):
    """Every case of every installed tool, results in `work`; the exit status."""
    places = prepare(work, os.path.abspath(args.fmu_dir), args.stop, args.step)
    rows, not_run = [], []
    for tool in dict.fromkeys(c.tool for c in CASES):
        cases = [c for c in CASES if c.tool == tool and (not args.case or c.name in args.case)]
        why = installed(tool) if cases else None
        if why:
            not_run.append((tool, why))
            for case in cases if args.case else []:
                rows.append(dict(case=case.name, tool=tool, semantics=case.semantics, error="not installed: " + why))
                print_report(rows[-1])
            continue
        for case in cases:
            try:
                row = run_case(case, places, work, os.path.abspath(args.cosim))
            except RuntimeError as error:
                row = dict(case=case.name, tool=tool, semantics=case.semantics, error=str(error))
            print_report(row)
            rows.append(row)
    if args.markdown:
        with open(args.markdown, "w") as out:
            out.write(markdown(rows, not_run, args.stop, args.step))
    failed = [r["case"] for r in rows if "error" in r or r["wrong"]]
    print("%d cases, %d agree%s" % (len(rows), len(rows) - len(failed), "; failed: " + ", ".join(failed) if failed else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
