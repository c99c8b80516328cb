"""Vectorised 2-D primitives on complex numbers (points as complex; arrays in, arrays out).

All functions accept numpy arrays (any broadcastable shape) and return arrays of the
broadcast shape; where a result does not exist they return nan (complex nan) and, where it
matters, a boolean mask.
"""
from __future__ import annotations

import numpy as np

from .tolerances import TOL

CNAN = complex(np.nan, np.nan)


def cross(p, q):
    """z-component of the 2-D cross product of complex vectors p and q (p.x q.y - p.y q.x)."""
    return (np.conj(p) * q).imag


def dot(p, q):
    """2-D dot product of complex vectors."""
    return (np.conj(p) * q).real


def to_xy(z) -> np.ndarray:
    """Complex array shape S -> float array shape S + (2,)."""
    z = np.asarray(z)
    return np.stack([z.real, z.imag], axis=-1)


def from_xy(xy) -> np.ndarray:
    """Float array (..., 2) -> complex array (...)."""
    xy = np.asarray(xy, dtype=float)
    return xy[..., 0] + 1j * xy[..., 1]


def rotate(z, angle):
    """Rotate complex vectors z by angle (rad, CCW)."""
    return np.asarray(z) * np.exp(1j * np.asarray(angle))


def circle_circle(c1, r1, c2, r2, sigma):
    """Intersection of circle(c1, r1) and circle(c2, r2) on branch ``sigma``.

    The returned point X satisfies sign(cross(c2 - c1, X - c1)) = sigma (+1: X left of the
    directed line c1 -> c2). Returns (X, ok) where ok is False (and X nan) where the circles do
    not meet, i.e. outside |r1 - r2| <= |c2 - c1| <= r1 + r2 (with a TOL.length margin, clamped).
    """
    c1 = np.asarray(c1, dtype=complex)
    c2 = np.asarray(c2, dtype=complex)
    g = c2 - c1
    dist = np.abs(g)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        cosg = (r1 * r1 + dist * dist - r2 * r2) / (2.0 * r1 * dist)
        slack = TOL.length / np.maximum(np.minimum(r1, dist), TOL.length)
        ok = (dist > TOL.length) & (np.abs(cosg) <= 1.0 + slack)
        cosg = np.clip(cosg, -1.0, 1.0)
        sing = np.sqrt(1.0 - cosg * cosg)
        e = g / np.where(dist > 0, dist, 1.0)
        x = c1 + r1 * e * (cosg + 1j * sigma * sing)
    x = np.where(ok, x, CNAN)
    return x, ok


def line_intersection(p1, d1, p2, d2):
    """Intersection of the lines p1 + s d1 and p2 + t d2 (complex points and directions).

    Returns (X, ok); ok is False (X nan) where the lines are parallel (|sin| below TOL.toggle).
    """
    p1, d1, p2, d2 = (np.asarray(v, dtype=complex) for v in (p1, d1, p2, d2))
    den = cross(d1, d2)
    scale = np.abs(d1) * np.abs(d2)
    with np.errstate(invalid="ignore", divide="ignore"):
        ok = np.abs(den) > TOL.toggle * np.where(scale > 0, scale, 1.0)
        s = cross(p2 - p1, d2) / np.where(ok, den, 1.0)
        x = p1 + s * d1
    return np.where(ok, x, CNAN), ok


def unit(z):
    """z / |z| (nan where |z| == 0)."""
    z = np.asarray(z, dtype=complex)
    a = np.abs(z)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(a > 0, z / np.where(a > 0, a, 1.0), CNAN)


def wrap_angle(a):
    """Wrap angles (rad) into (-pi, pi]."""
    a = np.asarray(a, dtype=float)
    return np.pi - np.mod(np.pi - a, 2.0 * np.pi)
