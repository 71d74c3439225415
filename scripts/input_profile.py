#!/usr/bin/env python3
"""Writes an input CSV (fmpy format) for the plant alone: a motor_command profile.

One row per communication point t_k = start + k*h, the time written with repr(), so every
tool evaluates the input exactly at a table row: linear interpolation between rows
(fmpy: w0*v0 + w1*v1; cosim: v0 + (v1-v0)*(t-t0)/(t1-t0)) rounds differently, a table
point does not. The profile: still, a short push forward and back, then a slow sine.

    .venv/bin/python scripts/input_profile.py --stop 5 --output plant_in.csv
"""

import argparse
import math

import resultcsv


def motor_command(t):
    if t < 0.2:
        return 0.0
    if t < 0.3:
        return 60.0
    if t < 0.4:
        return -60.0
    return 20.0 * math.sin(3.0 * (t - 0.4))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--start", type=float, default=0.0)
    parser.add_argument("--stop", type=float, default=5.0)
    parser.add_argument("--step", type=float, default=1e-3)
    parser.add_argument("--output", "-o", default="plant_in.csv")
    args = parser.parse_args()
    steps = round((args.stop - args.start) / args.step)
    rows = []
    for k in range(steps + 1):
        t = resultcsv.grid_time(args.start, args.step, k)
        rows.append((t, motor_command(t)))
    resultcsv.write(args.output, ["time", "motor_command"], rows)


if __name__ == "__main__":
    main()
