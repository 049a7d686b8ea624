"""The touchdown figures relative to the deck at the first foot-deck contact, and the tip-over prediction.

Pure arithmetic on the state the Scene reads at that substep (no MuJoCo here). With the
default (flat, heaving) deck the normal speed is the vertical closing speed, the same
expression as before the deck could tilt. Tip-over: the vehicle, pivoting about the foot
edge ahead of its motion over the deck, tips if the angular momentum about that edge
carries the centre of mass over it (point-mass toppling, docs/at_sea.md), or if it touches
tilted past that edge's angle.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TipGeometry:
    """The gear's toppling geometry (body axes): the feet's support rectangle, the centre of mass over it."""

    support_half_m: tuple[float, float]  # half sides of the feet's support rectangle (x, y)
    com_above_feet_m: float  # centre of mass height above the feet's contact points

    @classmethod
    def from_feet(cls, foot_pos_body: np.ndarray, foot_radius_m: float, com_z_body: float) -> TipGeometry:
        """From the feet's centres (N x 3, body axes), their radius and the centre of mass height (body)."""
        feet = foot_pos_body
        support = (float(np.abs(feet[:, 0]).min()), float(np.abs(feet[:, 1]).min()))
        return cls(support, float(com_z_body - (feet[:, 2].min() - foot_radius_m)))


@dataclass(frozen=True)
class TiltedDeck:
    """A rolling and pitching deck at contact (world axes); None in ``deck_contact`` for the flat one."""

    normal: tuple[float, float, float]  # the surface's unit normal
    point_velocity: Sequence[float]  # velocity of the deck's material point at the vehicle's origin
    tilt_deg: float  # the normal's angle from world up


def deck_contact(
    vehicle_pos: Sequence[float],
    vehicle_vel: Sequence[float],
    vehicle_xmat: Sequence[float],
    deck_pos: Sequence[float],
    heave_speed_mps: float,
    gravity_mps2: float,
    tip: TipGeometry,
    tilted: TiltedDeck | None = None,
) -> dict:
    """Touchdown relative to the deck: speed along its normal, tilt, offset from its centre, tip-over.

    ``vehicle_xmat``: body-to-world rotation, row-major (9 values); ``deck_pos``: the deck's
    surface centre; ``heave_speed_mps``: the deck's vertical speed (world axes, SI units).
    """
    q, s, v, r = vehicle_pos, deck_pos, vehicle_vel, vehicle_xmat
    vertical_speed = -(v[2] - heave_speed_mps)
    if tilted is None:
        n: Sequence[float] = (0.0, 0.0, 1.0)
        normal_speed = vertical_speed
        rel = (v[0], v[1], v[2] - heave_speed_mps)
        offset = math.hypot(q[0] - s[0], q[1] - s[1])
        deck_tilt = 0.0
    else:
        n = tilted.normal
        pv = tilted.point_velocity
        rel = (v[0] - pv[0], v[1] - pv[1], v[2] - pv[2])
        normal_speed = -(rel[0] * n[0] + rel[1] * n[1] + rel[2] * n[2])
        dq = (q[0] - s[0], q[1] - s[1], q[2] - s[2])
        along = dq[0] * n[0] + dq[1] * n[1] + dq[2] * n[2]
        offset = math.sqrt(max(sum(x * x for x in dq) - along * along, 0.0))
        deck_tilt = tilted.tilt_deg
    cos_rel = r[2] * n[0] + r[5] * n[1] + r[8] * n[2]  # body z . deck normal
    tilt_rel = math.degrees(math.acos(min(1.0, max(-1.0, cos_rel))))
    vb = (r[0] * rel[0] + r[3] * rel[1] + r[6] * rel[2], r[1] * rel[0] + r[4] * rel[1] + r[7] * rel[2])
    g = gravity_mps2
    hc = tip.com_above_feet_m
    tipped = False
    for speed, a in ((vb[0], tip.support_half_m[0]), (vb[1], tip.support_half_m[1])):
        arm = math.hypot(a, hc)
        if 0.5 * (speed * hc / arm) ** 2 > g * (arm - hc) or tilt_rel > math.degrees(math.atan2(a, hc)):
            tipped = True
    return {
        "touchdown_normal_speed_mps": float(normal_speed),
        "touchdown_vertical_speed_mps": float(vertical_speed),
        "touchdown_lateral_speed_mps": float(math.hypot(vb[0], vb[1])),
        "deck_tilt_at_contact_deg": float(deck_tilt),
        "vehicle_tilt_to_deck_deg": float(tilt_rel),
        "touchdown_offset_m": float(offset),
        "tipped_on_deck": tipped,
    }
