#!/usr/bin/env python3
"""The wobble table of docs/tutorial.md and the push limits of docs/controller.md and
README.md, as distributions, from `cosim sweep` studies of examples/:

- examples/wobble.json: each sensor and drive effect alone (the others off), started from
  0.1 rad, 10 noise seeds: max |θ| and max |p| from 10 to 30 s, the median over the seeds and
  their range (a row without noise is the same for every seed);
- examples/push-limit.json (tutorial set) and examples/push-limit-vex.json (VEX-like): a
  0.1 s push at the centre of mass, its amplitude on a grid in both directions, at 4 times,
  3 noise seeds. In each case (seed, time, direction) the limit is the largest push of the
  grid below the first one that tips the robot over; the table gives the smallest, the
  median and the largest limit of the cases.

    python3 scripts/fidelity_tables.py [--write | --check] [--cosim BIN]

`--check` is the test `fidelity_tables_in_the_docs_are_the_scripts` (tests/parameter_sets.rs);
`cargo xtask docs` runs `--write`. About 2,000 closed-loop runs, 25 s of CPU (on both
cores). See docblocks.py.
"""

import json
import statistics
import tempfile
from decimal import ROUND_HALF_UP, Decimal

import docblocks
from docblocks import ROOT, claim, model_default, sweep, table

WOBBLE = "examples/wobble.json"
PUSH_STUDIES = [("tutorial (default)", "tutorial", "examples/push-limit.json"),
                ("VEX-like", "vex", "examples/push-limit-vex.json")]
PUSH = "plant.disturbance_force"

# Each effect: the plant parameters that switch it on (at their defaults) or off (these).
EFFECTS = {
    "noise": {"plant.ir_noise_std": 0.0},
    "hold": {"plant.ir_update_period": 0.0},
    "latency": {"plant.ir_latency": 0.0},
    "backlash": {"plant.backlash": 0.0},
    "motor": {"plant.motor_update_period": 0.0, "plant.motor_command_integer": 0.0},
}
# The quantisation of the IR counts and the encoders, in both FMUs.
QUANTISATION = ["plant.adc_bits", "plant.encoder_counts_per_rev",
                "controller.adc_bits", "controller.encoder_counts_per_rev"]


def default(qualified):
    instance, name = qualified.split(".", 1)
    return model_default({"plant": "BalancingRobot", "controller": "PDController"}[instance], name)


def label(on):
    """A row's name from the effects it has on."""
    hold, latency = default("plant.ir_update_period"), default("plant.ir_latency")
    names = {
        "noise": "noise",
        "hold": f"{1e3 * hold:g} ms hold",
        "latency": f"{1e3 * latency:g} ms latency",
        "backlash": "backlash",
        "motor": "motor refresh and integer command",
    }
    if not on:
        return "all effects off"
    if len(on) == len(EFFECTS):
        return "all effects on (the default)"
    if len(on) == 1:
        return f"{names[on[0]]} only"
    return " + ".join(names[effect].split(" ")[-1] for effect in on)


def effects_on(values, point):
    """The effects a design point has on, checked: each at its defaults or off."""
    on = []
    for effect, off in EFFECTS.items():
        if all(values[name] == value for name, value in off.items()):
            continue
        for name in off:
            claim(values[name] == default(name),
                  f"{WOBBLE} point {point}: {name} = {values[name]} is neither off nor the model's default "
                  f"{default(name)} (the table's rows are each effect on at its default)")
        on.append(effect)
    return on


def spread(values, text):
    """One number when every seed gave it, else the median and the range."""
    if max(values) == min(values):
        return text(values[0])
    return f"{text(statistics.median(values))} ({text(min(values))}–{text(max(values))})"


def wobble(cosim, folder):
    study = json.loads((ROOT / WOBBLE).read_text())
    theta0 = study["parameters"]["plant.theta0"]
    seeds = study["seeds"]["count"]
    rows, _ = sweep(cosim, WOBBLE, folder)
    names = study["design"]["parameters"]
    claim(all(float(row["fell"]) == 0 for row in rows), f"{WOBBLE}: the robot stays up in every run")
    lines = [
        f"| effects on (tutorial set, θ0 = {theta0:g} rad; max from 10 to 30 s: median (range) over {seeds} noise seeds) "
        "| max \\|θ\\| | max \\|p\\| |",
        "|---|---|---|",
    ]
    worst, together = {}, None
    for point in range(len(study["design"]["points"])):
        runs = rows[point * seeds:(point + 1) * seeds]
        values = {name: float(runs[0][name]) for name in names}
        fine = any(values[name] != default(name) for name in QUANTISATION)
        on = effects_on(values, point)
        name = label(on)
        if fine:
            claim(not on and all(values[n] >= 2 * default(n) for n in QUANTISATION),
                  f"{WOBBLE} point {point}: finer quantisation only with every effect off")
            name = "all effects off, no ADC or encoder quantisation"
        theta = [float(run["max_tilt"]) for run in runs]
        p = [float(run["max_position"]) for run in runs]
        if "noise" not in on:
            claim(max(theta) == min(theta), f"{name}: without noise every seed gives the same run")
        worst[name] = (max(theta), max(p))
        if len(on) == len(EFFECTS):
            together = theta
        theta_text = (lambda x: f"{x:.1e}") if fine else (lambda x: f"{x:.4f}")
        lines.append(f"| {name} | {spread(theta, theta_text)} rad | {spread(p, lambda x: f'{1e3 * x:.1f}')} mm |")
    alone = [theta for name, (theta, _) in worst.items() if name.endswith(" only")]
    claim(together is not None and statistics.median(together) > 2 * max(alone), "each effect alone adds little; together they multiply")
    off_theta, _ = worst["all effects off"]
    _, fine_p = worst["all effects off, no ADC or encoder quantisation"]
    radius = default("plant.wheel_radius")
    claim(abs(fine_p - radius * theta0) < 2e-4,
          "without quantisation p settles at r·θ0 (the encoders count from the tilted start pose)")
    return {"docs/tutorial.md": {"wobble": table(lines), "limit-cycle": f"{1e3 * off_theta:.1f}"}}


def impulse(value):
    """N·s to three decimals, halves up."""
    return str(Decimal(repr(round(value, 9))).quantize(Decimal("0.001"), rounding=ROUND_HALF_UP))


def push_signal(path):
    """The push of a system file, or of the file it extends."""
    system = json.loads(path.read_text())
    for signal in system.get("signals", []):
        if signal["to"] == PUSH:
            return signal
    claim("extends" in system, f"{path.name} has a push on {PUSH}")
    return push_signal(path.parent / system["extends"])


def push_limits(cosim, study_path, folder):
    """Per case (seed, push time, direction): the largest push of the grid below the first
    that tips the robot over, N·s; the grid step, N·s; the cases as text; the push's
    duration; the cases in which a push above the first fall was recovered again."""
    study = json.loads((ROOT / study_path).read_text())
    duration = push_signal((ROOT / study_path).parent / study["system"])["duration"]
    rows, _ = sweep(cosim, study_path, folder)
    cases = {}
    for row in rows:
        amplitude = float(row[f"{PUSH}.amplitude"])
        case = (row["plant.noise_seed"], row[f"{PUSH}.time"], amplitude > 0)
        cases.setdefault(case, []).append((abs(amplitude), float(row["fell"]) == 1))
    limits, again = [], 0
    for case, pushes in sorted(cases.items()):
        pushes.sort()
        claim(not pushes[0][1], f"{study_path}: the smallest push of the grid is recovered ({case})")
        first = next((i for i, (_, fell) in enumerate(pushes) if fell), None)
        claim(first is not None, f"{study_path}: the largest push of the grid tips the robot over ({case})")
        limits.append(pushes[first - 1][0] * duration)
        # Near the limit the outcome depends on the wobble at the push: a larger push may be
        # recovered again.
        again += any(not fell for _, fell in pushes[first:])
    magnitudes = sorted({abs(float(row[f"{PUSH}.amplitude"])) for row in rows})
    step = min(b - a for a, b in zip(magnitudes, magnitudes[1:])) * duration
    design = {axis["parameter"]: len(axis["values"]) for axis in study["design"]["parameters"]}
    cases_text = f"{study['seeds']['count']} noise seeds × {design[PUSH + '.time']} push times × 2 directions"
    claim(len(limits) == study["seeds"]["count"] * design[PUSH + ".time"] * 2, f"{study_path}: {cases_text}")
    return limits, step, cases_text, duration, again


def pushes(cosim, folder):
    lines = [
        "| parameter set | largest push recovered: smallest | median | largest | grid step |",
        "|---|---|---|---|---|",
    ]
    blocks, cases = {}, set()
    for name, key, study in PUSH_STUDIES:
        limits, step, cases_text, duration, again = push_limits(cosim, study, folder)
        cases.add((cases_text, duration))
        low, middle, high = impulse(min(limits)), impulse(statistics.median(limits)), impulse(max(limits))
        lines.append(f"| {name} | {low} N·s | {middle} N·s | {high} N·s | {impulse(step)} N·s |")
        blocks[f"push-range-{key}"] = f"{low}–{high} N·s (median {middle})"
        blocks[f"push-median-{key}"] = middle
        blocks[f"push-again-{key}"] = f"{again} of {len(limits)}"
    claim(len(cases) == 1, "both push studies have the same cases and push duration")
    (cases_text, duration), = cases
    blocks["push-cases"] = cases_text
    blocks["push-duration"] = f"{duration:g} s"
    readme = ["push-range-tutorial", "push-range-vex", "push-cases"]
    controller = {key: value for key, value in blocks.items() if not key.startswith("push-range-")}
    return {"docs/controller.md": {"push-limits": table(lines), **controller},
            "README.md": {key: blocks[key] for key in readme}}


def generate(cosim):
    with tempfile.TemporaryDirectory() as folder:
        generated = wobble(cosim, folder)
        for doc, values in pushes(cosim, folder).items():
            generated.setdefault(doc, {}).update(values)
    return generated


if __name__ == "__main__":
    docblocks.main("fidelity_tables.py", generate, docblocks.parser(__doc__.splitlines()[0]).parse_args())
