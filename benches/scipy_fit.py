#!/usr/bin/env python3
"""The fits fluxcal does, scripted the way a user would with numpy and scipy.

    python benches/scipy_fit.py DATA_DIR [--max-n N] [--runs K] [--quick]

Reads the same CSV files as benches/fit.rs (paper_table1/2.csv, attitudes-N.csv,
level-turn-N.csv) and fits, with scipy.optimize.least_squares on the same residuals
(vectorised numpy, the Jacobian by scipy's default finite differences, no x_scale):

- angles model: r_i = |A^-1 B1_i| - c, parameters alpha, beta, gamma (deg), c;
- full model:   r_i = |(K A)^-1 (B1_i - o)| - c, K = diag(kx, ky, 1), parameters
  alpha, beta, gamma, kx, ky, ox, oy, oz, c;
- tilt: the third row of eq. (2) on the samples corrected by this script's own full fit,
  r_i = -sin(theta) x - sin(phi) cos(theta) y + cos(phi) cos(theta) z - c.

Each fit runs with method='trf' (the default) and method='lm'. Starts: angles 0, gains 1,
offsets 0, c the mean of the uncorrected quantity. One JSON line per fit on stdout:
{case, method, n, seconds (median of k runs), runs, nfev, njev, params, cost, status};
`case` = "parse" is np.loadtxt of the attitudes file. Parameters are in the order
fluxcal's bench prints them (angles in degrees, then kx, ky, then offsets in nT).
"""

import argparse
import json
import os
import statistics
import sys
import time

import numpy as np
from scipy.optimize import least_squares


def load(path):
    """Read bx, by, bz (nT) from a fluxcal CSV: '#' comments, a header naming bx,by,bz."""
    skip = 0
    header = None
    with open(path, encoding="utf-8") as f:
        for line in f:
            skip += 1
            s = line.strip()
            if not s or s.startswith("#"):
                continue
            header = [h.strip().lower() for h in s.split(",")]
            break
    cols = tuple(header.index(c) for c in ("bx", "by", "bz"))
    return np.loadtxt(path, delimiter=",", comments="#", skiprows=skip, usecols=cols)


def axis_matrix(alpha, beta, gamma):
    """A, rows e_x, e_y, e_z (README's conventions), angles in radians."""
    sb, sg = np.sin(beta), np.sin(gamma)
    return np.array(
        [
            [np.cos(alpha), 0.0, -np.sin(alpha)],
            [sg, np.sqrt(1.0 - sb * sb - sg * sg), sb],
            [0.0, 0.0, 1.0],
        ]
    )


def angles_residuals(p, b1):
    m = np.linalg.inv(axis_matrix(*p[:3]))
    return np.linalg.norm(b1 @ m.T, axis=1) - p[3]


def full_model(p):
    k = np.diag([p[3], p[4], 1.0])
    return np.linalg.inv(k @ axis_matrix(*p[:3])), p[5:8]


def full_residuals(p, b1):
    m, o = full_model(p)
    return np.linalg.norm((b1 - o) @ m.T, axis=1) - p[8]


def tilt_residuals(p, b):
    theta, phi = p[0], p[1]
    bz = (
        -np.sin(theta) * b[:, 0]
        - np.sin(phi) * np.cos(theta) * b[:, 1]
        + np.cos(phi) * np.cos(theta) * b[:, 2]
    )
    return bz - p[2]


def fit_angles(b1, method):
    p0 = np.array([0.0, 0.0, 0.0, np.linalg.norm(b1, axis=1).mean()])
    return least_squares(angles_residuals, p0, args=(b1,), method=method)


def fit_full(b1, method):
    p0 = np.array([0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, np.linalg.norm(b1, axis=1).mean()])
    return least_squares(full_residuals, p0, args=(b1,), method=method)


def fit_tilt(raw, full_params, method):
    m, o = full_model(full_params)
    b = (raw - o) @ m.T  # the full orthogonality correction, applied as part of the fit
    p0 = np.array([0.0, 0.0, b[:, 2].mean()])
    return least_squares(tilt_residuals, p0, args=(b,), method=method)


def reported(case, x):
    """fluxcal's parameter order and units: angles in degrees, gains, offsets in nT."""
    x = np.asarray(x, dtype=float)
    if case == "ortho_full":
        return list(np.degrees(x[:3])) + list(x[3:8])
    if case == "tilt":
        return list(np.degrees(x[:2]))
    return list(np.degrees(x[:3]))


def timed(fn, runs):
    times, result = [], None
    for _ in range(runs):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), result


def emit(**kw):
    print(json.dumps(kw), flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("data")
    ap.add_argument("--max-n", type=int, default=10**6)
    ap.add_argument("--runs", type=int, default=0, help="runs per fit (default by size)")
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()

    sets = [("paper", "paper_table1.csv", "paper_table2.csv")]
    for n in (1000, 100_000, 1_000_000):
        if n <= a.max_n:
            sets.append((str(n), f"attitudes-{n}.csv", f"level-turn-{n}.csv"))
    for label, fa, ft in sets:
        pa, pt = os.path.join(a.data, fa), os.path.join(a.data, ft)
        if not (os.path.exists(pa) and os.path.exists(pt)):
            print(f"scipy_fit: skipping {label}: {pa} or {pt} missing", file=sys.stderr)
            continue
        raw = load(pa)
        turn = load(pt)
        n = len(raw)
        if a.runs:
            runs = a.runs
        elif n >= 1_000_000:
            runs = 3
        elif n >= 100_000:
            runs = 3 if a.quick else 5
        else:
            runs = 5 if a.quick else 15
        sec, _ = timed(lambda: load(pa), runs)
        emit(case="parse", method="np.loadtxt", n=n, label=label, seconds=sec, runs=runs)
        for method in ("trf", "lm"):
            for case, fn in (("ortho_angles", fit_angles), ("ortho_full", fit_full)):
                sec, r = timed(lambda: fn(raw, method), runs)
                emit(case=case, method=method, n=n, label=label, seconds=sec, runs=runs,
                     nfev=int(r.nfev), njev=None if r.njev is None else int(r.njev),
                     params=reported(case, r.x), cost=float(r.cost), status=int(r.status))
                if case == "ortho_full":
                    full = r.x
            sec, r = timed(lambda: fit_tilt(turn, full, method), runs)
            emit(case="tilt", method=method, n=len(turn), label=label, seconds=sec, runs=runs,
                 nfev=int(r.nfev), njev=None if r.njev is None else int(r.njev),
                 params=reported("tilt", r.x), cost=float(r.cost), status=int(r.status))


if __name__ == "__main__":
    main()
