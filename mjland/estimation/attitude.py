"""Attitude from the IMU alone: a Mahony complementary filter on gyro and accelerometer; pure numpy.

The gyro is integrated (quaternion, body to world); the accelerometer's direction
pulls the estimate's "up" towards the measured specific force with gain ``kp``
and an integral ``ki`` estimates a gyro bias. On a quadrotor without rotor drag
the specific force points along body z whatever the tilt (thrust is the only
non-gravity force), so this correction is a levelling prior, right on average
because the vehicle hovers level on average, not a tilt measurement: the gain is
small and what really holds the attitude is the gyro (docs/vision.md). The
correction is skipped while the specific force is far from 1 g (contact, free
fall), where even that prior is wrong.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class AttitudeParams:
    """Gains of the complementary filter (1/s and 1/s^2) and the accelerometer gate."""

    kp: float = 0.05
    ki: float = 0.0
    gate_fraction: float = 0.5  # use the accelerometer only while | |f| - g | < gate * g
    gravity_mps2: float = 9.81

    def __post_init__(self):
        for name in ("kp", "ki", "gate_fraction", "gravity_mps2"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"AttitudeParams.{name}: must be finite and >= 0, got {v!r}")
        if self.gravity_mps2 <= 0:
            raise ValueError("AttitudeParams.gravity_mps2: must be > 0")


def _quat_mul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


class AttitudeEstimator:
    """Body-to-world attitude from body-axis gyro (rad/s) and accelerometer (m/s^2) samples."""

    def __init__(self, params: AttitudeParams | None = None):
        self.params = params or AttitudeParams()
        self.reset()

    def reset(self, quat_wxyz=(1.0, 0.0, 0.0, 0.0)) -> None:
        """Start at ``quat_wxyz`` (level by default) with no gyro bias."""
        self._q = tuple(float(v) for v in quat_wxyz)
        self._bias = [0.0, 0.0, 0.0]
        self._last_gyro: tuple[float, float, float] | None = None

    def align(self, accel_body) -> bool:
        """Set roll and pitch (yaw 0) so that up is along the specific force; False if not ~1 g."""
        ax, ay, az = (float(v) for v in accel_body)
        norm = math.sqrt(ax * ax + ay * ay + az * az)
        g = self.params.gravity_mps2
        if not abs(norm - g) < self.params.gate_fraction * g:
            return False
        ux, uy, uz = ax / norm, ay / norm, az / norm
        # Shortest rotation taking body u to world z: axis u x z = (uy, -ux, 0).
        s = math.hypot(ux, uy)
        if s < 1e-12:
            self._q = (1.0, 0.0, 0.0, 0.0) if uz > 0 else (0.0, 1.0, 0.0, 0.0)
            return True
        angle = math.atan2(s, uz)
        k = math.sin(0.5 * angle) / s
        self._q = (math.cos(0.5 * angle), uy * k, -ux * k, 0.0)
        return True

    @property
    def quat_list(self) -> list[float]:
        """``quat`` as a list of plain floats (the inner loop's per-step read)."""
        return list(self._q)

    @property
    def quat(self) -> np.ndarray:
        """Estimated attitude, unit quaternion (w, x, y, z), body to world."""
        return np.array(self._q)

    @property
    def gyro_bias(self) -> np.ndarray:
        """Estimated gyro bias (rad/s, body axes)."""
        return np.array(self._bias)

    def rotation(self) -> np.ndarray:
        """Body-to-world rotation matrix of the estimate (3, 3)."""
        w, x, y, z = self._q
        return np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
            ]
        )

    def up_in_body(self) -> tuple[float, float, float]:
        """World up (+z) in body axes: the third row of the body-to-world rotation."""
        w, x, y, z = self._q
        return 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)

    def vertical_acceleration(self, accel_body) -> float:
        """World vertical acceleration (m/s^2, + up) from a specific-force sample: (R f)_z - g."""
        ux, uy, uz = self.up_in_body()
        return ux * accel_body[0] + uy * accel_body[1] + uz * accel_body[2] - self.params.gravity_mps2

    def update(self, gyro_body, accel_body, dt_s: float) -> None:
        """Advance by ``dt_s`` with the newest gyro and accelerometer samples (trapezoidal gyro)."""
        p = self.params
        gx, gy, gz = float(gyro_body[0]), float(gyro_body[1]), float(gyro_body[2])
        if self._last_gyro is not None:
            lx, ly, lz = self._last_gyro
            wx, wy, wz = 0.5 * (gx + lx), 0.5 * (gy + ly), 0.5 * (gz + lz)
        else:
            wx, wy, wz = gx, gy, gz
        self._last_gyro = (gx, gy, gz)
        b = self._bias
        wx, wy, wz = wx - b[0], wy - b[1], wz - b[2]
        if accel_body is not None and (p.kp > 0 or p.ki > 0):
            ax, ay, az = float(accel_body[0]), float(accel_body[1]), float(accel_body[2])
            norm = math.sqrt(ax * ax + ay * ay + az * az)
            if abs(norm - p.gravity_mps2) < p.gate_fraction * p.gravity_mps2:
                ax, ay, az = ax / norm, ay / norm, az / norm
                ux, uy, uz = self.up_in_body()
                # A body rate along e = f_hat x up_hat turns the estimated up towards f_hat.
                ex, ey, ez = ay * uz - az * uy, az * ux - ax * uz, ax * uy - ay * ux
                wx, wy, wz = wx + p.kp * ex, wy + p.kp * ey, wz + p.kp * ez
                if p.ki > 0:
                    b[0] -= p.ki * ex * dt_s
                    b[1] -= p.ki * ey * dt_s
                    b[2] -= p.ki * ez * dt_s
        # Exact rotation over dt for the (constant) corrected rate.
        th = math.sqrt(wx * wx + wy * wy + wz * wz) * dt_s
        if th > 1e-12:
            s = math.sin(0.5 * th) / (th / dt_s)
            dq = (math.cos(0.5 * th), wx * s, wy * s, wz * s)
        else:
            dq = (1.0, 0.5 * wx * dt_s, 0.5 * wy * dt_s, 0.5 * wz * dt_s)
        q = _quat_mul(self._q, dq)
        n = math.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2 + q[3] ** 2)
        self._q = (q[0] / n, q[1] / n, q[2] / n, q[3] / n)
