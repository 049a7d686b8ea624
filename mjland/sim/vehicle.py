"""The vehicle's inner loop: vertical acceleration command u -> four rotor thrusts.

The model and its conventions: docs/architecture.md, "The world" and "Conventions".

Pure numpy (no MuJoCo): the Scene builds it from the model's numbers.
Collective thrust ``F = m (g + u) / (cos roll cos pitch)`` (tilt compensated),
an attitude PD that holds the vehicle level (or at the small tilt the lateral
hold asks for) and its initial heading, and a fixed mixer from the rotor
geometry. The loop does not know about ground effect: the rotors' thrust is
scaled by zeta in the physics, so ``a = zeta (g + u) - g`` emerges (paper eq. 1).

Lateral hold: ``ventral_flow = (vx/h, vy/h)`` in image axes (u right = body +x,
v down = body -y) commands a tilt against the lateral velocity, ``pitch = -k fu``,
``roll = -k fv``, clipped to ``max_tilt``. It needs no height: the loop gain rises
like 1/h near the deck, which the tilt clip bounds (``[vehicle] lateral_hold_min_height_m``
stops the rise below a height the sensor estimates: ``flow_for_hold``, applied by the episode).
``lateral_hold_ki`` > 0 adds an
integral of the ventral flow (``- ki int f dt``, its share clipped to ``max_tilt``):
in a steady wind the proportional term alone leaves the vehicle drifting downwind
(docs/at_sea.md); the integral is the wind trim. Without a flow (the failsafe flying
blind) the loop holds that trim, frozen, rather than levelling into the wind.
Drag feed-forward (``[vehicle] drag_feedforward``): the thrust acts along body z, so the
accelerometer's body-plane share is the air's force on the vehicle over its mass (the drag,
gusts included). The hold adds the tilt that balances it, ``tan(pitch) = -D_x / (m g)`` and
``tan(roll) = D_y cos(pitch) / (m g)`` in the heading frame, from the attitude estimate and the
specific force low-passed over ``DRAG_FILTER_S`` (``drag_tilt``): the gust is met when the
accelerometer feels it, not after the drift it causes shows in the flow, and the integral keeps
only what the feed-forward misses (its neglect of drag along body z, the IMU's bias).
``set_lateral_gains`` changes the gains bumplessly (the trim tilt is kept), for the
settling hover before a landing (``mjland.control.preroll``). A ``LateralCommand``
(guidance holding the position over the pad, ``mjland.guidance.lateral``) replaces the
flow hold for its step: its tilt is flown (clipped to ``max_tilt``) and its trim becomes
the flow hold's integral share, so that the flow hold resumes from it (bumpless).

Motor lag compensation (a time constant > 0: by default the rotors' own, ``[motors]
time_constant_s``): the loop models its rotors as first-order lags of that nominal time
constant and commands each one the input that brings its modelled thrust to the desired
thrust by the end of the control period (the exact inverse of the lag over one period,
clipped to the motor's range), the usual inversion of known actuator dynamics; it never
reads the motors' true state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mjland.config import VehicleConfig
from mjland.types import LateralCommand


@dataclass(frozen=True)
class VehicleParams:
    """The physical numbers the inner loop needs, read from the model."""

    mass_kg: float
    gravity_mps2: float
    inertia_kgm2: tuple[float, float, float]
    rotor_xy_m: tuple[tuple[float, float], ...]
    yaw_torque_per_n: tuple[float, ...]
    thrust_max_n: float

    def __post_init__(self):
        if len(self.rotor_xy_m) != 4 or len(self.yaw_torque_per_n) != 4:
            raise ValueError("VehicleParams: expected exactly 4 rotors")
        if not (self.mass_kg > 0 and self.thrust_max_n > 0 and self.gravity_mps2 > 0):
            raise ValueError("VehicleParams: mass, gravity and thrust_max must be > 0")


def quat_to_rpy(w: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """Roll, pitch, yaw (rad, ZYX convention) of a unit quaternion (w, x, y, z)."""
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    s = 2.0 * (w * y - z * x)
    pitch = math.asin(1.0 if s > 1.0 else -1.0 if s < -1.0 else s)
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw


def flow_for_hold(ventral_flow: tuple[float, float], height_m: float | None,
                  min_height_m: float) -> tuple[float, float]:
    """The ventral flow the lateral hold acts on: ``v / max(h, min_height_m)`` rather than ``v / h``.

    ``height_m``: the sensor's estimate of the camera's height (None or not finite: unknown,
    the flow unchanged); ``min_height_m`` <= 0: off. Below ``min_height_m`` the flow is scaled
    by ``h / min_height_m``: the hold's gain on the drift stops rising like 1/h near the deck.
    """
    if min_height_m <= 0.0 or height_m is None or not height_m < min_height_m:  # (NaN: unknown)
        return ventral_flow
    s = max(float(height_m), 0.0) / min_height_m
    return ventral_flow[0] * s, ventral_flow[1] * s


#: The drag feed-forward's low-pass time constant (s): above the 100 Hz loop's noise, below a gust.
DRAG_FILTER_S = 0.05
#: The least body-plane specific force it acts on (m/s^2): one count of a 16-bit accelerometer at
#: +-2 g (MPU-6000: 6.1e-5 g). Below it there is no drag to measure (in still air the reading is
#: MuJoCo's rounding), and the calm landings fly as they did without the feed-forward.
ACCEL_RESOLUTION_MPS2 = 6.1e-5 * 9.80665


def drag_tilt(specific_force_xy: tuple[float, float], quat, gravity_mps2: float,
              yaw_rad: float | None = None) -> tuple[float, float]:
    """(roll, pitch) in rad that balance the body-plane specific force ``(f_x, f_y)`` (m/s^2).

    The thrust acts along body z, so ``(f_x, f_y)`` is the air's force on the body over its mass;
    rotated to the heading frame by ``quat`` (w, x, y, z; the attitude estimate) it is the drag
    ``D / m`` that a tilt ``tan(pitch) = -D_x / (m g)``, ``tan(roll) = D_y cos(pitch) / (m g)``
    cancels (the ZYX angles the inner loop flies: pitch tilts the thrust towards +x, roll towards -y).
    ``yaw_rad``: the quaternion's ZYX yaw where the caller has it already (``quat_to_rpy``).
    """
    w, x, y, z = (float(v) for v in quat)
    fx, fy = float(specific_force_xy[0]), float(specific_force_xy[1])
    # Body x and y axes in world coordinates (the rotation's first two columns).
    dx = fx * (1.0 - 2.0 * (y * y + z * z)) + fy * 2.0 * (x * y - z * w)
    dy = fx * 2.0 * (x * y + z * w) + fy * (1.0 - 2.0 * (x * x + z * z))
    yaw = quat_to_rpy(w, x, y, z)[2] if yaw_rad is None else yaw_rad
    c, s = math.cos(yaw), math.sin(yaw)
    hx, hy = c * dx + s * dy, -s * dx + c * dy
    pitch = math.atan(-hx / gravity_mps2)
    return math.atan(hy * math.cos(pitch) / gravity_mps2), pitch


class InnerLoop:
    """u (m/s^2, relative to hover) + attitude + gyro -> four rotor thrusts (N) and a saturation flag."""

    def __init__(self, params: VehicleParams, config: VehicleConfig, dt_s: float = 0.01,
                 rotors_tau_s: float = 0.0):
        """``rotors_tau_s``: the rotors' nominal time constant (``[motors] time_constant_s``)."""
        self.params = params
        self.dt_s = float(dt_s)
        self.config = config
        rows = [
            [1.0, 1.0, 1.0, 1.0],
            [xy[1] for xy in params.rotor_xy_m],  # roll torque: y_i T_i
            [-xy[0] for xy in params.rotor_xy_m],  # pitch torque: -x_i T_i
            list(params.yaw_torque_per_n),  # yaw reaction torque
        ]
        mix = np.array(rows)
        if abs(np.linalg.det(mix)) < 1e-9:
            raise ValueError("InnerLoop: rotor layout gives a singular mixer")
        # Rows of the inverse mixer as plain floats: this runs every control step.
        self._unmix = tuple(tuple(float(v) for v in row) for row in np.linalg.inv(mix))
        self._max_tilt_rad = math.radians(config.max_tilt_deg)
        self.yaw_ref_rad = 0.0
        self.saturated = False
        self.flow_integral = [0.0, 0.0]  # int fu dt, int fv dt (lateral_hold_ki > 0 only)
        self.k_p, self.k_i = config.lateral_hold_gain, config.lateral_hold_ki
        tau = config.motor_tau_s(rotors_tau_s)
        self._lag_keep = math.exp(-self.dt_s / tau) if tau > 0.0 else None  # e^(-dt/tau)
        self.motor_model = [self.hover_thrust_n] * 4  # the modelled rotor thrusts (N)
        self._drag_keep = math.exp(-self.dt_s / DRAG_FILTER_S) if config.drag_feedforward else None
        self.specific_force_xy = [0.0, 0.0]  # low-passed body-plane specific force (feed-forward only)
        self.drag_tilt_rad = (0.0, 0.0)  # the feed-forward's (roll, pitch) at the latest command

    def reset(self) -> None:
        """Heading reference 0, no saturation, the configured gains, the flow integral emptied."""
        self.yaw_ref_rad = 0.0
        self.saturated = False
        self.k_p, self.k_i = self.config.lateral_hold_gain, self.config.lateral_hold_ki
        self.flow_integral = [0.0, 0.0]
        self.motor_model = [self.hover_thrust_n] * 4
        self.specific_force_xy = [0.0, 0.0]
        self.drag_tilt_rad = (0.0, 0.0)

    @property
    def hover_thrust_n(self) -> float:
        """Per-rotor thrust that holds the vehicle out of ground effect."""
        return self.params.mass_kg * self.params.gravity_mps2 / 4.0

    def set_lateral_gains(self, k_p: float, k_i: float) -> None:
        """New lateral-hold gains; the integral is rescaled so the trim tilt ``k_i int f dt`` is kept."""
        if k_i > 0.0 and self.k_i > 0.0:
            s = self.k_i / k_i
            self.flow_integral = [self.flow_integral[0] * s, self.flow_integral[1] * s]
        elif k_i <= 0.0:
            self.flow_integral = [0.0, 0.0]
        self.k_p, self.k_i = float(k_p), float(k_i)

    @property
    def trim_rad(self) -> tuple[float, float]:
        """The lateral hold's integral share (roll, pitch): the wind trim it has settled on."""
        ki, lim = self.k_i, self._max_tilt_rad
        if ki <= 0.0 or not self.config.lateral_hold:
            return 0.0, 0.0
        i = self.flow_integral
        return min(max(-ki * i[1], -lim), lim), min(max(-ki * i[0], -lim), lim)

    @property
    def wind_tilt_rad(self) -> tuple[float, float]:
        """The tilt (roll, pitch) the hold flies against the wind: its trim and the drag feed-forward."""
        (r, p), (fr, fp), lim = self.trim_rad, self.drag_tilt_rad, self._max_tilt_rad
        return min(max(r + fr, -lim), lim), min(max(p + fp, -lim), lim)

    def _bounded_integral(self, value: float, feedforward_rad: float) -> float:
        """The flow integral clipped so its trim and the feed-forward stay within the tilt limit together."""
        lim, ki = self._max_tilt_rad, self.k_i
        return min(max(value, (feedforward_rad - lim) / ki), (feedforward_rad + lim) / ki)

    def tilt_command(self, ventral_flow) -> tuple[float, float]:
        """Desired (roll, pitch) in rad from the ventral flow; the held trim when None, level when off.

        With the drag feed-forward on, its tilt (``drag_tilt_rad``, set by ``command``) is added.
        """
        if not self.config.lateral_hold:
            return 0.0, 0.0
        if ventral_flow is None:
            return self.wind_tilt_rad
        k = self.k_p
        lim = self._max_tilt_rad
        fu, fv = float(ventral_flow[0]), float(ventral_flow[1])
        ki = self.k_i
        fr, fp = self.drag_tilt_rad
        if ki > 0.0:
            i = self.flow_integral
            i[0] = self._bounded_integral(i[0] + fu * self.dt_s, fp)
            i[1] = self._bounded_integral(i[1] + fv * self.dt_s, fr)
            pitch = min(max(fp - k * fu - ki * i[0], -lim), lim)
            roll = min(max(fr - k * fv - ki * i[1], -lim), lim)
            return roll, pitch
        pitch = min(max(fp - k * fu, -lim), lim)
        roll = min(max(fr - k * fv, -lim), lim)
        return roll, pitch

    def hold_tilt(self, lateral: LateralCommand) -> tuple[float, float]:
        """Desired (roll, pitch) from guidance's tilts, clipped; its trim seeds the flow hold's integral."""
        if not self.config.lateral_hold:
            return 0.0, 0.0
        lim = self._max_tilt_rad
        ki = self.k_i
        if ki > 0.0:  # the flow hold's trim -ki int f is the guidance's: a lost pad resumes from it
            fr, fp = self.drag_tilt_rad  # (the flow hold adds the feed-forward to its trim)
            self.flow_integral = [self._bounded_integral((fp - lateral.trim_pitch_rad) / ki, fp),
                                  self._bounded_integral((fr - lateral.trim_roll_rad) / ki, fr)]  # fmt: skip
        return (min(max(float(lateral.roll_rad), -lim), lim), min(max(float(lateral.pitch_rad), -lim), lim))

    def command(self, u_mps2: float, quat, body_rates, ventral_flow=None,
                lateral: LateralCommand | None = None, accel=None) -> list[float]:
        """Four rotor thrust commands (N, clipped to [0, thrust_max]); sets ``saturated``.

        ``lateral``: guidance's tilt set-points, flown instead of the ventral-flow hold.
        ``accel``: the IMU's specific force (m/s^2, body axes), read by the drag feed-forward.
        """
        p = self.params
        c = self.config
        roll, pitch, yaw = quat_to_rpy(quat[0], quat[1], quat[2], quat[3])
        drag_keep = self._drag_keep
        if drag_keep is not None and accel is not None:
            sf = self.specific_force_xy
            sf[0] = drag_keep * sf[0] + (1.0 - drag_keep) * float(accel[0])
            sf[1] = drag_keep * sf[1] + (1.0 - drag_keep) * float(accel[1])
            if abs(sf[0]) + abs(sf[1]) >= ACCEL_RESOLUTION_MPS2:
                self.drag_tilt_rad = drag_tilt((sf[0], sf[1]), quat, p.gravity_mps2, yaw)
            else:
                self.drag_tilt_rad = (0.0, 0.0)
        if lateral is None:
            roll_ref, pitch_ref = self.tilt_command(ventral_flow)
        else:
            roll_ref, pitch_ref = self.hold_tilt(lateral)
        tilt_cos = max(math.cos(roll) * math.cos(pitch), 0.5)
        fz = p.mass_kg * (p.gravity_mps2 + u_mps2) / tilt_cos
        ix, iy, iz = p.inertia_kgm2
        wx, wy, wz = body_rates[0], body_rates[1], body_rates[2]
        yaw_err = (self.yaw_ref_rad - yaw + math.pi) % (2.0 * math.pi) - math.pi
        tx = ix * (c.attitude_kp * (roll_ref - roll) - c.attitude_kd * wx)
        ty = iy * (c.attitude_kp * (pitch_ref - pitch) - c.attitude_kd * wy)
        tz = iz * (c.yaw_kp * yaw_err - c.yaw_kd * wz)
        t_max = p.thrust_max_n
        out = []
        saturated = False
        for r0, r1, r2, r3 in self._unmix:
            t = r0 * fz + r1 * tx + r2 * ty + r3 * tz
            if t < 0.0:
                t = 0.0
                saturated = True
            elif t > t_max:
                t = t_max
                saturated = True
            out.append(t)
        self.saturated = saturated
        keep = self._lag_keep
        if keep is not None:  # invert the modelled lag over one period
            model = self.motor_model
            for i, (t, a) in enumerate(zip(out, model, strict=True)):
                cmd = min(max(a + (t - a) / (1.0 - keep), 0.0), t_max)
                out[i] = cmd
                model[i] = cmd + (a - cmd) * keep
        return out
