"""Checks `robot design --json FILE` against scipy.

The continuous and discrete Riccati solutions X against scipy.linalg.solve_continuous_are
and solve_discrete_are, the gains K = R⁻¹BᵀX and (R + BᵀXB)⁻¹BᵀXA from scipy's X, and the
zero-order-hold discretisation (Ad, Bd) against scipy.signal.cont2discrete; each to a
relative 1e-9 in the Frobenius norm. Prints one line per figure; exits 1 on the first
that differs.

Usage: python scripts/riccati_check.py design.json
"""

import json
import sys

import numpy as np
from scipy.linalg import solve_continuous_are, solve_discrete_are
from scipy.signal import cont2discrete

TOLERANCE = 1e-9


def relative(ours, theirs):
    return np.linalg.norm(np.asarray(ours) - theirs) / np.linalg.norm(theirs)


def main(path):
    with open(path) as file:
        design = json.load(file)
    a, b = np.array(design["A"]), np.array(design["B"])
    q, r, period = np.array(design["Q"]), np.array(design["R"]), design["period"]
    ad, bd, *_ = cont2discrete((a, b, np.eye(4), np.zeros((4, 1))), period, method="zoh")
    x_c = solve_continuous_are(a, b, q, r)
    x_d = solve_discrete_are(ad, bd, q, r)
    figures = [
        ("Ad (zoh)", design["discrete"]["Ad"], ad),
        ("Bd (zoh)", design["discrete"]["Bd"], bd),
        ("continuous X", design["continuous"]["X"], x_c),
        ("continuous K", design["continuous"]["K"], np.linalg.solve(r, b.T @ x_c)),
        ("discrete X", design["discrete"]["X"], x_d),
        ("discrete K", design["discrete"]["K"], np.linalg.solve(r + bd.T @ x_d @ bd, bd.T @ x_d @ ad)),
    ]
    ok = True
    for name, ours, theirs in figures:
        error = relative(ours, theirs)
        print(f"{name}: relative difference {error:.2e} {'ok' if error <= TOLERANCE else 'TOO LARGE'}")
        ok = ok and error <= TOLERANCE
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main(sys.argv[1])
