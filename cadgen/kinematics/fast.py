"""A fused, multi-core four-bar kernel (numba) for bulk evaluation: optimisers, sweeps, benchmarks.

Same equations and conventions as :func:`.loop.solve_loop` (the one closed form, which stays
the reference and the API for everything else; a test holds the two equal to ~1e-9): positions,
velocities and accelerations of A, B and a tracer (u, v) for many crank angles at 1 rad/s, in
one pass over the data with ``prange`` over all cores. Only the columns the caller asks for are
written, each one contiguous (the output is column-major: one row of the (k, n) array per
column). numba is imported only when this module is (the stage package does not import it);
the compiled kernel is cached on disk after the first call. Imports numpy and numba only.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numba import njit, prange

COLUMNS = ("Ax", "Ay", "Bx", "By", "Px", "Py", "vPx", "vPy", "aPx", "aPy",
           "omega3", "omega4", "alpha3", "alpha4")

__all__ = ["COLUMNS", "fourbar_arrays"]


# fast-math without 'nnan' / 'ninf': an unassembled pose must stay nan, never be optimised away
FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}


@lru_cache(maxsize=None)
def _kernel(want: tuple[bool, ...]):
    """The kernel writing the quantities q with want[q] (COLUMNS order) to consecutive rows of
    out (k, n). ``want`` is a compile-time constant of the closure (numba specialises on it and
    caches each specialisation on disk), so the loop body has no branch: it vectorises."""
    W = want

    @njit(parallel=True, cache=True, fastmath=FASTMATH)
    def kernel(theta, a, b, c, d, sigma, u, v, out):
        for k in prange(theta.shape[0]):
            th = theta[k]
            ax, ay = a * math.cos(th), a * math.sin(th)
            gx, gy = d - ax, -ay
            L = math.sqrt(gx * gx + gy * gy)
            cg = (b * b + L * L - c * c) / (2.0 * b * L)
            s2 = 1.0 - cg * cg
            # |cg| > 1 or L = 0 (cg inf / nan): unassembled, nan in every column (a select)
            bad = not (s2 >= 0.0)
            ax = np.nan if bad else ax
            ay = np.nan if bad else ay
            sg = math.sqrt(s2) * sigma if s2 >= 0.0 else np.nan
            ex, ey = gx / L, gy / L
            # z3 = B - A = b (cg e + sg i e)
            z3x = b * (cg * ex - sg * ey)
            z3y = b * (cg * ey + sg * ex)
            bx, by = ax + z3x, ay + z3y
            z4x, z4y = bx - d, by
            den = z3x * z4y - z3y * z4x
            # velocity: w3 z3 - w4 z4 = -z2
            w3 = (-ax * z4y + ay * z4x) / den
            w4 = (-ax * z3y + ay * z3x) / den
            # acceleration: al3 z3 - al4 z4 = -i (z2 + w3^2 z3 - w4^2 z4)
            kx = ax + w3 * w3 * z3x - w4 * w4 * z4x
            ky = ay + w3 * w3 * z3y - w4 * w4 * z4y
            al3 = (ky * z4y + kx * z4x) / den
            al4 = (ky * z3y + kx * z3x) / den
            # tracer r = (u + i v) e^{i t3} = (u z3 + v i z3) / b;
            # v_P = i z2 + i w3 r ; a_P = -z2 + (i al3 - w3^2) r
            rx = (u * z3x - v * z3y) / b
            ry = (u * z3y + v * z3x) / b
            vals = (ax, ay, bx, by, ax + rx, ay + ry, -ay - w3 * ry, ax + w3 * rx,
                    -ax - al3 * ry - w3 * w3 * rx, -ay + al3 * rx - w3 * w3 * ry,
                    w3, w4, al3, al4)
            j = 0
            for q in range(14):          # unrolled; W[q] folds to a constant
                if W[q]:
                    out[j, k] = vals[q]
                    j += 1

    return kernel


def fourbar_arrays(fb, theta: np.ndarray, tracer=None,
                   columns: tuple[str, ...] = COLUMNS) -> dict[str, np.ndarray]:
    """The asked ``columns`` (names from :data:`COLUMNS`; each shape (n,), contiguous) for a
    FourBar over crank angles theta (rad); tracer (u, v) overrides the FourBar's.

    Unassembled poses are nan in every column; toggles give inf / nan rates.
    """
    th = np.ascontiguousarray(theta, dtype=np.float64).ravel()
    unknown = [c for c in columns if c not in COLUMNS]
    if unknown:
        raise ValueError(f"unknown columns {unknown}; known: {', '.join(COLUMNS)}")
    if len(set(columns)) != len(columns):
        raise ValueError(f"columns repeat a name: {list(columns)}")
    want = tuple(name in columns for name in COLUMNS)
    out = np.empty((len(columns), th.shape[0]))
    u, v = fb.tracer if tracer is None else tracer
    _kernel(want)(th, float(fb.crank), float(fb.coupler), float(fb.walker), float(fb.ground),
                  float(fb.sigma), float(u), float(v), out)
    rows = dict(zip([name for name in COLUMNS if name in columns], out))
    return {name: rows[name] for name in columns}
