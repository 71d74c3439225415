"""Checks the margins of `robot analyze --continuous --json FILE` against python-control.

Builds the continuous textbook loop again from the model in the JSON (A, B, the sensor
gains, the filter's time constant and the law), in python-control's own algebra, and
compares every gain crossing (the gain factor at a -180 degree crossing) and every phase
crossing (the phase margin at |L| = 1) with robot analyze's, both ways, to a relative 1e-4.
Prints one line per crossing; exits 1 on the first disagreement.

Usage: python scripts/margins_check.py analysis.json
"""

import json
import math
import sys

import control
import numpy as np

TOLERANCE = 1e-4


def open_loop(model):
    """L = -(what comes back)/(what is injected) with the loop broken at the plant input."""
    a, b = np.array(model["A"]), np.array(model["B"]).reshape(4, 1)
    plant = control.ss(a, b, np.eye(4), np.zeros((4, 1)))
    position, tilt = plant[0, 0], plant[1, 0]
    two_a, r, tau = 2 * model["ir_sensor_distance"], model["wheel_radius"], model["filter_time_constant"]
    derivative = control.tf([1, 0], [tau, 1])
    integral = control.tf([-1], [1, 0])
    law = model["law"]
    if law["kind"] == "fig5":
        on_d = law["k_tilt"] + law["k_tilt_rate"] * derivative
        on_x = -law["k_position"] + law["k_speed"] * derivative
    else:
        k, angle, rate = law["k"], 1 / two_a, derivative * (1 / two_a)
        on_d = integral * (law["ki_position"] * (-r * angle) + law["ki_tilt"] * angle)
        on_d = on_d - (k[0] * (-r * angle) + k[1] * angle + k[2] * (-r) * rate + k[3] * rate)
        on_x = integral * law["ki_position"] - (k[0] + k[2] * derivative)
    return -(on_d * two_a * tilt + on_x * (position + r * tilt))


def matched(ours, theirs, what):
    """Every crossing of one list has its partner in the other (value and frequency)."""
    ok = True
    for side, a, b in (("python-control", theirs, ours), ("robot analyze", ours, theirs)):
        for value, omega in a:
            partner = [
                (v, w) for v, w in b
                if abs(v / value - 1) < TOLERANCE and abs(w / omega - 1) < TOLERANCE
            ]
            status = "ok" if partner else "MISSING in the other"
            print(f"{what} from {side}: {value:.6f} at {omega:.6f} rad/s: {status}")
            ok = ok and bool(partner)
    return ok


def main(path):
    with open(path) as file:
        analysis = json.load(file)
    loop = open_loop(analysis["model"])
    gm, pm, _, wpc, wgc, _ = control.stability_margins(loop, returnall=True)
    lowest, highest = 2 * math.pi * 0.01, 2 * math.pi * 1000
    theirs_gain = [(g, w) for g, w in zip(np.atleast_1d(gm), np.atleast_1d(wpc)) if lowest < w < highest]
    theirs_phase = [(p, w) for p, w in zip(np.atleast_1d(pm), np.atleast_1d(wgc)) if lowest < w < highest]
    ours_gain = [(c["value"], 2 * math.pi * c["frequency"]) for c in analysis["gain_crossings"]]
    ours_phase = [(c["value"], 2 * math.pi * c["frequency"]) for c in analysis["phase_crossings"]]
    ok = matched(ours_gain, theirs_gain, "gain margin") and matched(ours_phase, theirs_phase, "phase margin")
    if not (ours_gain or ours_phase):
        print("no crossings at all: nothing was compared")
        ok = False
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main(sys.argv[1])
