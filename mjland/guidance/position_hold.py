"""Hold the vehicle over the pad centre: pad-relative position and velocity -> tilt set-points; pure numpy.

The inner loop (``mjland.sim.vehicle``) holds whatever (roll, pitch) it is given; today it
is given a tilt against the ventral flow, a velocity-only hold that drifts with every
gust and lands metres off centre. With the pad's position known (the relative filter),
this is a PID on position, written as the horizontal acceleration it asks for,

    a = -kp e - kd v - ki int e dt,     pitch = a_x / g,   roll = -a_y / g,

(world-horizontal axes, the vehicle's heading held at 0 by the inner loop; ``e`` the
vehicle's offset from the pad centre, ``v`` its velocity). Small-angle: a tilt ``theta``
accelerates the vehicle by ``g tan(theta)``; the signs are the inner loop's (positive
pitch tilts the thrust towards +x, positive roll towards -y).

The integral is the wind trim: the tilt that holds the vehicle still, learned in flight
(nothing here knows the wind). It is split from the correction so that the tilt limit
can tighten near the deck without letting go of the trim: the command is
``trim + clip(correction, limit(h))``, the trim itself bounded by ``trim_max_rad``, and
``limit(h)`` falls linearly from ``tilt_far_rad`` at ``h_far_m`` and above to
``tilt_near_rad`` at ``h_near_m`` and below (touchdown tilt to the deck is what makes a
landing tip over: near the deck only small corrections about the trim are allowed). The
integral keeps integrating while the correction is clipped (a steady wind larger than the
correction limit must end up in the trim), the offset it integrates bounded by
``trim_error_max_m`` and the trim by ``trim_max_rad`` (bounded wind-up).

Aiming the camera (``aim_camera``): the camera is fixed to the body, so a vehicle trimmed
against the wind looks downwind of itself, ``h tan(trim)`` away; held over the pad centre
high up it loses the pad from the frame. With ``aim_camera`` the hold's set-point is where
the trimmed camera looks at the pad, ``e* = h a_trim / g`` (upwind of the pad, ``a_trim``
the trim as acceleration), so ``e - e*`` is what the loop and the integral see: the
set-point closes on the pad centre as the height falls, reaching it at touchdown.

Without a position (pad out of view) ``command`` returns None: the caller falls back to
the velocity-only hold of the inner loop, which keeps its own trim; ``trim_rad`` can
seed that trim (``InnerLoop.set_lateral_gains`` keeps a trim tilt when gains change).
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class PositionHoldParams:
    """Gains (from a natural frequency and damping), trim rate, tilt schedule and limits (SI, rad)."""

    omega_rad_s: float = 1.0  # position loop bandwidth: well below the attitude loop's
    damping_ratio: float = 0.8
    trim_time_s: float = 4.0  # the integral's time constant: slower than the loop, faster than a landing
    tilt_far_rad: float = math.radians(15.0)  # correction limit high above the deck
    tilt_near_rad: float = math.radians(4.0)  # ... and just above it
    h_far_m: float = 3.0
    h_near_m: float = 0.5
    trim_max_rad: float = math.radians(25.0)  # the trim's own bound (below the inner loop's 30 deg)
    trim_error_max_m: float = 1.0  # offsets beyond this integrate as this: a far start winds up no more
    gravity_mps2: float = 9.81
    aim_camera: bool = False  # hold where the trimmed camera looks at the pad (module docstring)

    def __post_init__(self):
        for name in ("omega_rad_s", "damping_ratio", "trim_time_s", "tilt_far_rad", "tilt_near_rad",
                     "h_far_m", "h_near_m", "trim_max_rad", "trim_error_max_m", "gravity_mps2"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"PositionHoldParams.{name}: must be a number > 0, got {v!r}")
        if not self.h_near_m < self.h_far_m:
            raise ValueError("PositionHoldParams: need h_near_m < h_far_m")
        if self.tilt_near_rad > self.tilt_far_rad:
            raise ValueError("PositionHoldParams: need tilt_near_rad <= tilt_far_rad")

    @property
    def gains(self) -> tuple[float, float, float]:
        """(kp, kd, ki) in m/s^2 per m, per m/s, per m s: ``s^2 + 2 zeta w s + w^2``, ``ki = kp / T``."""
        kp = self.omega_rad_s**2
        return kp, 2.0 * self.damping_ratio * self.omega_rad_s, kp / self.trim_time_s


def tilt_limit_rad(height_m: float | None, params: PositionHoldParams) -> float:
    """The correction's tilt limit at ``height_m`` above the deck (the near limit if unknown)."""
    p = params
    if height_m is None or not math.isfinite(height_m):
        return p.tilt_near_rad
    s = min(max((height_m - p.h_near_m) / (p.h_far_m - p.h_near_m), 0.0), 1.0)
    return p.tilt_near_rad + s * (p.tilt_far_rad - p.tilt_near_rad)


class PositionHold:
    """``command(position, velocity, height, dt)`` -> (roll, pitch) set-points, or None without a position."""

    def __init__(self, params: PositionHoldParams | None = None):
        self.params = params or PositionHoldParams()
        self.reset()

    def reset(self, trim_rad: tuple[float, float] = (0.0, 0.0)) -> None:
        """Start with the trim ``(roll, pitch)`` (e.g. the inner loop's, from the settling hover)."""
        g = self.params.gravity_mps2
        roll, pitch = trim_rad
        self._trim_acc = [g * math.tan(pitch), -g * math.tan(roll)]  # the trim as acceleration (x, y)

    @property
    def trim_rad(self) -> tuple[float, float]:
        """The learned wind trim (roll, pitch), rad: the tilt that holds the vehicle still."""
        g = self.params.gravity_mps2
        ax, ay = self._trim_acc
        return math.atan(-ay / g), math.atan(ax / g)

    def command(self, position_m, velocity_mps, height_m: float | None, dt_s: float):
        """(roll, pitch) set-points in rad; None when ``position_m`` is None (the caller's fallback).

        ``position_m``: the vehicle's horizontal offset (x, y) from the pad centre, world axes (m);
        ``velocity_mps``: its horizontal velocity relative to the pad (None: taken as 0, position only);
        ``height_m``: above the deck, for the tilt schedule.
        """
        if position_m is None:
            return None
        p = self.params
        kp, kd, ki = p.gains
        g = p.gravity_mps2
        ex, ey = float(position_m[0]), float(position_m[1])
        if p.aim_camera and height_m is not None and math.isfinite(height_m) and height_m > 0.0:
            tx, ty = self._trim_acc  # the set-point e* = h a_trim / g: the trimmed camera looks at the pad
            ex, ey = ex - height_m * tx / g, ey - height_m * ty / g
        vx, vy = (0.0, 0.0) if velocity_mps is None else (float(velocity_mps[0]), float(velocity_mps[1]))
        cx, cy = -kp * ex - kd * vx, -kp * ey - kd * vy  # the correction, as acceleration
        lim_acc = g * math.tan(tilt_limit_rad(height_m, p))
        norm = math.hypot(cx, cy)
        if norm > lim_acc:  # the limit bounds the tilt's magnitude: the direction is kept
            cx, cy = cx * lim_acc / norm, cy * lim_acc / norm
        if dt_s > 0.0:
            # The trim integrates the offset even while the correction is clipped (it is what
            # must take over a steady load the correction cannot hold), at a bounded rate.
            en = math.hypot(ex, ey)
            s = min(1.0, p.trim_error_max_m / en) if en > 0.0 else 1.0
            tx, ty = self._trim_acc
            tx -= ki * ex * s * dt_s
            ty -= ki * ey * s * dt_s
            cap = g * math.tan(p.trim_max_rad)
            n = math.hypot(tx, ty)
            if n > cap:
                tx, ty = tx * cap / n, ty * cap / n
            self._trim_acc = [tx, ty]
        ax, ay = self._trim_acc[0] + cx, self._trim_acc[1] + cy
        return math.atan(-ay / g), math.atan(ax / g)


__all__ = ["PositionHold", "PositionHoldParams", "tilt_limit_rad"]
