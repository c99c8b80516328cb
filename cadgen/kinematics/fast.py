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

import numpy as np
from numba import njit, prange

COLUMNS = ("Ax", "Ay", "Bx", "By", "Px", "Py", "vPx", "vPy", "aPx", "aPy",
           "omega3", "omega4", "alpha3", "alpha4")
_INDEX = {name: i for i, name in enumerate(COLUMNS)}

__all__ = ["COLUMNS", "fourbar_arrays"]


@njit(inline="always")
def _put(out, slot, k, value):
    if slot >= 0:
        out[slot, k] = value


@njit(parallel=True, cache=True, fastmath=True)
def _kernel(theta, a, b, c, d, sigma, u, v, slots, out):
    """out[slots[q], k] = quantity q (in COLUMNS order) at theta[k]; slots[q] < 0: not written."""
    n = theta.shape[0]
    m = out.shape[0]
    for k in prange(n):
        th = theta[k]
        ca, sa = math.cos(th), math.sin(th)
        ax, ay = a * ca, a * sa
        gx, gy = d - ax, -ay
        L = math.sqrt(gx * gx + gy * gy)
        cg = (b * b + L * L - c * c) / (2.0 * b * L)
        if not (L > 0.0) or cg > 1.0 or cg < -1.0:
            for j in range(m):
                out[j, k] = np.nan
            continue
        sg = math.sqrt(1.0 - cg * cg) * sigma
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
        # tracer r = (u + i v) e^{i t3} = (u z3 + v i z3) / b
        rx = (u * z3x - v * z3y) / b
        ry = (u * z3y + v * z3x) / b
        # v_P = i z2 + i w3 r ; a_P = -z2 + (i al3 - w3^2) r
        _put(out, slots[0], k, ax)
        _put(out, slots[1], k, ay)
        _put(out, slots[2], k, bx)
        _put(out, slots[3], k, by)
        _put(out, slots[4], k, ax + rx)
        _put(out, slots[5], k, ay + ry)
        _put(out, slots[6], k, -ay - w3 * ry)
        _put(out, slots[7], k, ax + w3 * rx)
        _put(out, slots[8], k, -ax - al3 * ry - w3 * w3 * rx)
        _put(out, slots[9], k, -ay + al3 * rx - w3 * w3 * ry)
        _put(out, slots[10], k, w3)
        _put(out, slots[11], k, w4)
        _put(out, slots[12], k, al3)
        _put(out, slots[13], k, al4)


def fourbar_arrays(fb, theta: np.ndarray, tracer=None,
                   columns: tuple[str, ...] = COLUMNS) -> dict[str, np.ndarray]:
    """The asked ``columns`` (names from :data:`COLUMNS`; each shape (n,), contiguous) for a
    FourBar over crank angles theta (rad); tracer (u, v) overrides the FourBar's.

    Unassembled poses are nan in every column; toggles give inf / nan rates.
    """
    th = np.ascontiguousarray(theta, dtype=np.float64).ravel()
    unknown = [c for c in columns if c not in _INDEX]
    if unknown:
        raise ValueError(f"unknown columns {unknown}; known: {', '.join(COLUMNS)}")
    if len(set(columns)) != len(columns):
        raise ValueError(f"columns repeat a name: {list(columns)}")
    slots = np.full(len(COLUMNS), -1, dtype=np.int64)
    for j, name in enumerate(columns):
        slots[_INDEX[name]] = j
    out = np.empty((len(columns), th.shape[0]))
    u, v = fb.tracer if tracer is None else tracer
    _kernel(th, float(fb.crank), float(fb.coupler), float(fb.walker), float(fb.ground),
            float(fb.sigma), float(u), float(v), slots, out)
    return {name: out[j] for j, name in enumerate(columns)}
