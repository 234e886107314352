#!/usr/bin/python3
"""Reference solution of the discrete algebraic Riccati equation for test_optcon.

Usage: solve_dare.py INPUT OUTPUT
INPUT:  "nx nu" on the first line, then A (nx x nx), B (nx x nu), Q (nx x nx),
        R (nu x nu), row-major, whitespace-separated.
OUTPUT: P (nx x nx) then K = (R + B'PB)^-1 B'PA (nu x nx), row-major, 17 digits.
scipy.linalg.solve_discrete_are uses a generalized Schur (QZ) method, which is
independent of the doubling algorithm under test.
"""
import sys

import numpy as np
import scipy.linalg


def main(argv):
    if len(argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    with open(argv[1]) as f:
        nx, nu = (int(v) for v in f.readline().split())
        data = np.array(f.read().split(), dtype=float)
    sizes = [nx * nx, nx * nu, nx * nx, nu * nu]
    if data.size != sum(sizes):
        sys.stderr.write("solve_dare.py: expected %d numbers, got %d\n" % (sum(sizes), data.size))
        return 1
    parts = np.split(data, np.cumsum(sizes)[:-1])
    A = parts[0].reshape(nx, nx)
    B = parts[1].reshape(nx, nu)
    Q = parts[2].reshape(nx, nx)
    R = parts[3].reshape(nu, nu)
    P = scipy.linalg.solve_discrete_are(A, B, Q, R)
    K = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
    with open(argv[2], "w") as f:
        for v in np.concatenate([P.ravel(), K.ravel()]):
            f.write("%.17g\n" % v)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
