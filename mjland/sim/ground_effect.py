"""Sanchez-Cuevas et al. (2017) multirotor ground-effect thrust ratio: pure numpy.

How the Scene applies it: docs/architecture.md, "The world".

zeta(z) = T_IGE / T_OGE = 1 / (1 - (R/4z)^2 - R^2 z/(d^2+4z^2)^1.5
          - (R^2/2) z/(2d^2+4z^2)^1.5 - 2 R^2 z K_b/(b^2+4z^2)^1.5)

R rotor radius, d distance between adjacent rotors, b distance from a rotor to
the body centre, K_b empirical body coefficient, z the rotor's height above the
surface straight below it.

Cap: the denominator falls to 0 (and below) as z -> 0; the formula is a fit
valid only above about z = R/2. We return ``min(formula, max_factor)`` for a
positive denominator and ``max_factor`` wherever the denominator is at or below
``1/max_factor``; that is the same thing written so it stays finite: zeta =
1 / max(denominator, 1/max_factor). No surface below (z = inf or a negative
ray distance) gives zeta = 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RotorGeometry:
    """R, d, b of the formula (m), taken from the model's rotor sites and discs."""

    rotor_radius_m: float
    adjacent_distance_m: float
    centre_distance_m: float

    def __post_init__(self):
        for name in ("rotor_radius_m", "adjacent_distance_m", "centre_distance_m"):
            v = getattr(self, name)
            if not np.isfinite(v) or v <= 0:
                raise ValueError(f"RotorGeometry.{name}: must be a finite number > 0, got {v!r}")


def denominator(z_m, geometry: RotorGeometry, k_b: float):
    """The denominator of the Sanchez-Cuevas ratio at rotor height(s) ``z_m`` (> 0)."""
    z = np.asarray(z_m, dtype=float)
    r2 = geometry.rotor_radius_m**2
    d2 = geometry.adjacent_distance_m**2
    b2 = geometry.centre_distance_m**2
    four_z2 = 4.0 * z * z
    with np.errstate(divide="ignore", invalid="ignore"):
        return (
            1.0
            - (geometry.rotor_radius_m / (4.0 * z)) ** 2
            - r2 * z / (d2 + four_z2) ** 1.5
            - 0.5 * r2 * z / (2.0 * d2 + four_z2) ** 1.5
            - 2.0 * r2 * z * k_b / (b2 + four_z2) ** 1.5
        )


def ground_effect_factor(z_m, geometry: RotorGeometry, k_b: float, max_factor: float):
    """zeta(z) in [1, max_factor]: the capped Sanchez-Cuevas ratio at rotor height(s) ``z_m``.

    ``z_m`` may be a float or an array; the result has its shape. ``np.inf``
    means no surface below (zeta = 1: callers map a missed ray, mj_ray's -1,
    to inf); a height <= 0 or NaN gives the cap.
    """
    z = np.asarray(z_m, dtype=float)
    den = denominator(np.where(z > 0, z, 1.0), geometry, k_b)
    floor = 1.0 / max_factor
    zeta = np.where(den > floor, 1.0 / np.maximum(den, floor), max_factor)
    zeta = np.where(z > 0, zeta, max_factor)
    zeta = np.where(np.isinf(z), 1.0, zeta)
    zeta = np.maximum(zeta, 1.0)
    return float(zeta) if z.ndim == 0 else zeta


def cap_height_m(geometry: RotorGeometry, k_b: float, max_factor: float) -> float:
    """The rotor height below which zeta is capped (bisection on the denominator)."""
    lo, hi = 1e-4, 10.0 * geometry.rotor_radius_m
    target = 1.0 / max_factor
    if denominator(hi, geometry, k_b) <= target:
        return hi
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if denominator(mid, geometry, k_b) <= target:
            lo = mid
        else:
            hi = mid
    return hi


def make_factor_function(geometry: RotorGeometry, k_b: float, max_factor: float):
    """A fast scalar zeta(z) (plain floats, no numpy) for the per-substep ground-effect hook.

    Same values as ``ground_effect_factor``; it exists because numpy's per-call overhead
    on 4-element arrays would dominate the substep hook (docs/architecture.md, "Costs
    behind the code").
    """
    r = geometry.rotor_radius_m
    r2 = r * r
    d2 = geometry.adjacent_distance_m**2
    b2 = geometry.centre_distance_m**2
    two_d2 = 2.0 * d2
    half_r2 = 0.5 * r2
    body = 2.0 * r2 * k_b
    floor = 1.0 / max_factor
    inf = float("inf")

    def factor(z: float) -> float:
        if z == inf:
            return 1.0
        if not z > 0.0:
            return max_factor
        q = r / (4.0 * z)
        fz2 = 4.0 * z * z
        den = (
            1.0
            - q * q
            - r2 * z / (d2 + fz2) ** 1.5
            - half_r2 * z / (two_d2 + fz2) ** 1.5
            - body * z / (b2 + fz2) ** 1.5
        )
        if den <= floor:
            return max_factor
        zeta = 1.0 / den
        return zeta if zeta > 1.0 else 1.0

    return factor
