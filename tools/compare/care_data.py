#!/usr/bin/env python3
"""Write the CARE test data of issue 12 to tests/data/ (run from the repository root with the
/opt/cmp venv: numpy, scipy):

- care_random_n100.json: numpy default_rng(1), A = randn(100, 100), B = randn(100, 4), Q = I,
  R = I, with scipy's `solve_continuous_are` solution, its relative residual (hydrorotor's
  measure: ‖Res‖_F / (‖AᵀX‖_F + ‖XA‖_F + ‖XGX‖_F + ‖Q‖_F)) and closed-loop max Re λ.
- carex.json: the CAREX cases with closed-form solutions (Benner, Laub & Mehrmann 1995,
  numbering of their carex.m: 1.1, 1.2, 2.1, 2.3, 2.4, 2.5, 2.6, 4.1, 4.2) at their default
  (ill-conditioning) parameters, with the known X and scipy's relative error against it.
Floats are written with repr (shortest round trip).
"""
import json
import os

import numpy as np
import scipy.linalg as sl

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def rel_residual(a, b, q, r, x):
    g = b @ np.linalg.solve(r, b.T)
    ax, xa, xgx = a.T @ x, x @ a, x @ g @ x
    res = ax + xa - xgx + q
    return float(np.linalg.norm(res) / (np.linalg.norm(ax) + np.linalg.norm(xa) + np.linalg.norm(xgx) + np.linalg.norm(q)))


def mat(m):
    return [[float(v) for v in row] for row in np.atleast_2d(m)]


def random_case():
    rng = np.random.default_rng(1)
    a = rng.standard_normal((100, 100))
    b = rng.standard_normal((100, 4))
    q, r = np.eye(100), np.eye(4)
    x = sl.solve_continuous_are(a, b, q, r)
    k = np.linalg.solve(r, b.T @ x)
    return {
        "a": mat(a), "b": mat(b), "q": mat(q), "r": mat(r),
        "x_scipy": mat(x),
        "residual_scipy": rel_residual(a, b, q, r, x),
        "closed_loop_max_re_scipy": float(np.max(np.linalg.eigvals(a - b @ k).real)),
    }


def carex():
    cases = []

    def add(name, a, b, q, r, x, known=None):
        a, b, q, r = (np.atleast_2d(np.asarray(v, float)) for v in (a, b, q, r))
        xs = sl.solve_continuous_are(a, b, q, r)
        c = {"name": name, "a": mat(a), "b": mat(b), "q": mat(q), "r": mat(r)}
        if x is not None:
            x = np.asarray(x, float)
            c["x"] = mat(x)
            c["scipy_rel_error"] = float(np.linalg.norm(xs - x) / np.linalg.norm(x))
        if known is not None:  # only X[i, j] is known
            i, j, v = known
            c["known_entry"] = [i, j, v]
            c["scipy_rel_error"] = abs(xs[i, j] - v) / abs(v)
        c["residual_scipy"] = rel_residual(a, b, q, r, xs)
        cases.append(c)

    add("1.1", [[0, 1], [0, 0]], [[0], [1]], [[1, 0], [0, 2]], [[1]], [[2, 1], [1, 2]])
    q = np.array([[9, 6], [6, 4]])
    add("1.2", [[4, 3], [-4.5, -3.5]], [[1], [-1]], q, [[1]], (1 + np.sqrt(2)) * q)
    d = 1e-6
    dd = d * d
    s = np.sqrt(1 + dd)
    s2 = 2 + s
    add("2.1 (eps = 1e-6)", [[1, 0], [0, -2]], [[d], [0]], np.ones((2, 2)), [[1]],
        [[(1 + s) / dd, 1 / s2], [1 / s2, (1 - dd / s2**2) / 4]])
    d = 1e6
    s = np.sqrt(1 + 2 * d)
    add("2.3 (eps = 1e6)", [[0, d], [0, 0]], [[0], [1]], np.eye(2), [[1]], [[s / d, 1], [1, s]])
    d = 1e-7
    d1 = d + 1
    x1 = (2 * d1 + np.sqrt(2 * d1**2 + 2) + np.sqrt(2) * d) / 2
    x2 = x1 / (x1 - d1)
    add("2.4 (eps = 1e-7)", [[d1, 1], [1, d1]], np.eye(2), d * d * np.eye(2), np.eye(2), [[x1, x2], [x2, x1]])
    d = 0.0
    add("2.5 (eps = 0, Q indefinite)", [[3 - d, 1], [4, 2 - d]], [[1], [1]],
        [[4 * d - 11, 2 * d - 5], [2 * d - 5, 2 * d - 2]], [[1]], [[2, 1], [1, 1]])
    d = 1e6
    c = np.eye(3) - (2 / 3) * np.ones((3, 3))
    a = d * (c @ np.diag([1, 2, 3]) @ c)
    qq = c @ np.diag([1 / d, 1, d]) @ c
    dd = d * d
    xd = [dd + np.sqrt(1 + dd**2), 2 * dd + np.sqrt(d + 4 * dd**2), 3 * dd + d * np.sqrt(1 + 9 * dd)]
    add("2.6 (eps = 1e6)", a, np.eye(3), (qq + qq.T) / 2, d * np.eye(3), c @ np.diag(xd) @ c)
    n = 64
    a = np.diag(np.ones(n - 1), -1) + np.diag(-2 * np.ones(n)) + np.diag(np.ones(n - 1), 1)
    a[n - 1, 0] = a[0, n - 1] = 1
    cv = np.cos(2 * np.pi * np.arange(n) / n)
    su = -2 + 2 * cv + np.sqrt(5 - 8 * cv + 4 * cv**2)
    add("4.1 (n = 64)", a, np.eye(n), np.eye(n), np.eye(n), np.real(sl.toeplitz(np.fft.fft(su) / n)))
    n = 21
    a = np.diag(np.ones(n - 1), 1)
    b = np.zeros((n, 1))
    b[n - 1, 0] = 1
    q = np.zeros((n, n))
    q[0, 0] = 1
    add("4.2 (n = 21)", a, b, q, [[1]], None, known=(0, n - 1, 1.0))
    return cases


def main():
    with open(os.path.join(ROOT, "tests", "data", "care_random_n100.json"), "w") as f:
        json.dump(random_case(), f)
    cases = carex()
    with open(os.path.join(ROOT, "tests", "data", "carex.json"), "w") as f:
        json.dump(cases, f)
    for c in cases:
        print(c["name"], c["scipy_rel_error"], c["residual_scipy"])


if __name__ == "__main__":
    main()
