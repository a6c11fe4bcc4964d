#!/usr/bin/env python3
"""The peers of icgen's MPC figures, on the very QPs icgen solves.

Reads the condensed MPC problems that `ICGEN_MPC_DUMP=DIR cargo bench -p icgen --bench
mpc -- implicit` writes (the `MpcProblem` of each law in the units its QP is solved in,
and the nominal closed loop's states) and measures
  - PPOPT's geometric mpQP algorithm on Ex. 4.1 (N = 14): time and critical regions
    (an independent count of icgen's 127), and
  - DAQP per step on the same states (median and 99th percentile of its own reported
    solve time, cold: DAQP's Python interface does not keep a working set between calls).

Usage: scripts/peers.sh DIR (makes a virtual environment with ppopt and daqp from PyPI).
"""

import json
import sys
import time
from pathlib import Path

import numpy as np


def matrix(v):
    data, rows, cols = v
    if cols is None:
        return np.array(data, dtype=float).reshape(rows, 1)
    return np.array(data, dtype=float).reshape(cols, rows).T


def load(path):
    doc = json.loads(Path(path).read_text())
    m = doc["mpc"]
    states = [matrix(x) for x in doc["states"]]
    return m, states


def qp_data(m):
    h2 = 2.0 * matrix(m["h"])
    f = matrix(m["f"])  # nx x N nu
    g = matrix(m["g"])
    s = matrix(m["s"])
    e = matrix(m["e"])
    return h2, f, g, s, e


def ppopt_regions(m):
    from ppopt.mpqp_program import MPQP_Program
    from ppopt.mp_solvers.solve_mpqp import mpqp_algorithm, solve_mpqp

    h2, f, g, s, e = qp_data(m)
    xa, xb = matrix(m["x_set"]["a"]), matrix(m["x_set"]["b"])
    n = h2.shape[0]
    # min 1/2 u'(2H)u + x'(2F)u  s.t.  G u <= S + E x,  x in X.
    t0 = time.perf_counter()
    prog = MPQP_Program(g, s, np.zeros((n, 1)), 2.0 * f.T, h2, xa, xb, e)
    sol = solve_mpqp(prog, mpqp_algorithm.geometric)
    return len(sol.critical_regions), time.perf_counter() - t0


def daqp_per_step(m, states, passes):
    import daqp
    from ctypes import c_double, c_int

    h2, f, g, s, e = qp_data(m)
    times, iterations = [], []
    for _ in range(passes):
        for x in states:
            fx = (2.0 * f.T @ x).ravel()
            bu = (s + e @ x).ravel()
            bl = np.full(bu.shape, -1e30)
            sense = np.zeros(bu.shape, dtype=c_int)
            _, _, flag, info = daqp.solve(h2, fx, g, bu, bl, sense)
            if flag < 1:
                raise SystemExit(f"DAQP exit flag {flag} at x = {x.ravel()}")
            times.append(info["solve_time"] * 1e6)
            iterations.append(info["iterations"])
    times.sort()
    return times[len(times) // 2], times[len(times) * 99 // 100], max(iterations)


def main():
    d = Path(sys.argv[1])
    print("| peer, same QPs as icgen | figure |")
    print("|---|---|")
    m, states = load(d / "mpc_ex4_1_mpc.json")
    regions, seconds = ppopt_regions(m)
    print(f"| PPOPT geometric mpQP, Ex. 4.1 N = 14 | {regions} critical regions in {seconds * 1e3:.0f} ms |")
    med, p99, it = daqp_per_step(m, states, 200)
    print(f"| DAQP per step, Ex. 4.1 N = 14 (cold, {len(states)} states) | median {med:.2f} µs, p99 {p99:.2f} µs, at most {it} iterations |")
    m, states = load(d / "mpc_truck.json")
    med, p99, it = daqp_per_step(m, states, 5)
    print(f"| DAQP per step, truck N = 40 (cold, {len(states)} states) | median {med:.1f} µs, p99 {p99:.1f} µs, at most {it} iterations |")


if __name__ == "__main__":
    main()
