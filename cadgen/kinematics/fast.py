"""A fused, multi-core four-bar kernel (numba) for bulk evaluation: optimisers, sweeps, benchmarks.

Same equations and conventions as :mod:`.fourbar` (which stays the reference and the API for
everything else): positions, velocities and accelerations of A, B and a tracer (u, v) for many
crank angles at 1 rad/s, in one pass over the data with ``prange`` over all cores. numba is
imported only when this module is; the compiled kernel is cached on disk after the first call.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange


@njit(parallel=True, cache=True, fastmath=True)
def _kernel(theta, a, b, c, d, sigma, u, v, out):
    n = theta.shape[0]
    for k in prange(n):
        th = theta[k]
        ca, sa = math.cos(th), math.sin(th)
        ax, ay = a * ca, a * sa
        gx, gy = d - ax, -ay
        L = math.sqrt(gx * gx + gy * gy)
        cg = (b * b + L * L - c * c) / (2.0 * b * L)
        if not (L > 0.0) or cg > 1.0 or cg < -1.0:
            for j in range(out.shape[1]):
                out[k, j] = np.nan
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
        yx, yy = -ax, -ay
        w3 = (yx * z4y - yy * z4x) / den
        w4 = (yx * z3y - yy * z3x) / den
        # acceleration: al3 z3 - al4 z4 = -i (z2 + w3^2 z3 - w4^2 z4)
        kx = ax + w3 * w3 * z3x - w4 * w4 * z4x
        ky = ay + w3 * w3 * z3y - w4 * w4 * z4y
        yx, yy = ky, -kx
        al3 = (yx * z4y - yy * z4x) / den
        al4 = (yx * z3y - yy * z3x) / den
        # tracer r = (u + i v) e^{i t3} = (u z3 + v i z3) / b
        rx = (u * z3x - v * z3y) / b
        ry = (u * z3y + v * z3x) / b
        px, py = ax + rx, ay + ry
        # v_P = i z2 + i w3 r ; a_P = -z2 + (i al3 - w3^2) r
        vx = -ay - w3 * ry
        vy = ax + w3 * rx
        accx = -ax - al3 * ry - w3 * w3 * rx
        accy = -ay + al3 * rx - w3 * w3 * ry
        out[k, 0] = ax
        out[k, 1] = ay
        out[k, 2] = bx
        out[k, 3] = by
        out[k, 4] = px
        out[k, 5] = py
        out[k, 6] = vx
        out[k, 7] = vy
        out[k, 8] = accx
        out[k, 9] = accy
        out[k, 10] = w3
        out[k, 11] = w4
        out[k, 12] = al3
        out[k, 13] = al4


COLUMNS = ("Ax", "Ay", "Bx", "By", "Px", "Py", "vPx", "vPy", "aPx", "aPy",
           "omega3", "omega4", "alpha3", "alpha4")


def fourbar_arrays(fb, theta: np.ndarray, tracer=None) -> dict[str, np.ndarray]:
    """Columns of :data:`COLUMNS` (each shape (n,)) for a FourBar over crank angles theta (rad).

    Unassembled poses are nan in every column.
    """
    th = np.ascontiguousarray(theta, dtype=np.float64)
    out = np.empty((th.shape[0], len(COLUMNS)))
    u, v = fb.tracer if tracer is None else tracer
    _kernel(th, float(fb.crank), float(fb.coupler), float(fb.walker), float(fb.ground),
            float(fb.sigma), float(u), float(v), out)
    return {name: out[:, i] for i, name in enumerate(COLUMNS)}
