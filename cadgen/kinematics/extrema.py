"""Interior local extrema of a sampled signal (e.g. the turning-circle diameter against crank
angle), vectorised over the samples. Pure numpy; imports nothing else of cadgen.

A sample i (0 < i < n - 1) is a maximum when it exceeds its left neighbour by more than eps and
its right neighbour by at least eps (eps = 1e-9 |v_i|, so rounding ripples of a constant are no
extrema), a minimum likewise; the three samples must be finite (nan runs stop extrema). Each one
is refined by the parabola through the three samples (uniform spacing h = theta[i+1] - theta[i]).
A plateau of equal samples gives no extremum; neither end of the interval is one.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

__all__ = ["Extremum", "extrema"]


@dataclass(frozen=True, kw_only=True)
class Extremum:
    """A parabola-refined local extremum: kind 'max' or 'min', where (theta) and value."""

    kind: Literal["max", "min"]
    theta: float
    value: float


def extrema(theta, values) -> list[Extremum]:
    """Interior local extrema of ``values`` (n,) sampled at ``theta`` (n,), in sample order."""
    v = np.asarray(values, dtype=float)
    th = np.asarray(theta, dtype=float)
    if v.shape[0] < 3:
        return []
    left, mid, right = v[:-2], v[1:-1], v[2:]
    with np.errstate(invalid="ignore", over="ignore"):
        eps = 1e-9 * np.maximum(np.abs(mid), 1e-300)
        fin = np.isfinite(left) & np.isfinite(mid) & np.isfinite(right)
        is_max = fin & (mid > left + eps) & (mid >= right + eps)
        is_min = fin & (mid < left - eps) & (mid <= right - eps)
    k = np.flatnonzero(is_max | is_min)
    lo, vi, hi = left[k], mid[k], right[k]
    den = lo - 2 * vi + hi
    nz = den != 0
    off = np.zeros(k.shape)
    off[nz] = 0.5 * (lo[nz] - hi[nz]) / den[nz]
    h = th[k + 2] - th[k + 1]
    at = th[k + 1] + off * h
    val = vi - 0.25 * (lo - hi) * off
    kinds = np.where(is_max[k], "max", "min").tolist()
    return [Extremum(kind=s, theta=t, value=x)
            for s, t, x in zip(kinds, at.tolist(), val.tolist())]
