"""The at-sea world wired into a Scene: which MjSpec edits a config needs, the wind force, the IMU chain.

Every part is off unless its config section turns it on (``[sea]``, ``[wind]``, ``[motors]``,
``[imu]``; docs/at_sea.md), and then the default model and loop are untouched: no MjSpec
edit, no hook, no extra draw from any generator. The models themselves are the tested
modules ``sea``, ``deck_tilt``, ``wind``, ``motors``, ``vehicle_variation``, ``imu`` and
``mjland.estimation.attitude``; this module only assembles them.

Seeds: each part draws from its own ``numpy.random.default_rng`` seeded with
``[section.seed, run.seed]`` (``[sea.seed, platform.seed]`` for the deck), so a sweep that
varies the landing's noise seed or deck seed gets independent wind, IMU, vehicle and sea
draws, and turning one part on leaves the others' draws as they were.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from mjland.config import Config
from mjland.estimation.attitude import AttitudeEstimator, AttitudeParams
from mjland.sim.deck_tilt import add_deck_tilt, set_deck_rest_height
from mjland.sim.imu import MPU6000, ImuNoise
from mjland.sim.motors import add_motor_lag
from mjland.sim.platform import DECK_SURFACE_Z0_M
from mjland.sim.sea import DeckMotionProfile, named_sea_state
from mjland.sim.vehicle_variation import VehicleVariation, draw_variation
from mjland.sim.wind import (
    QUADROTOR_DRAG,
    TURBULENCE_W20_MPS,
    DrydenTurbulence,
    Gust,
    WindField,
    dryden_low_altitude,
)

#: Clearance kept between the ground plane and the deck's lowest possible surface (m).
DECK_GROUND_MARGIN_M = 0.5


def derived_seed(*parts: int) -> int:
    """One non-negative integer seed from several (numpy's SeedSequence: the same everywhere)."""
    return int(np.random.SeedSequence([int(p) for p in parts]).generate_state(1, dtype=np.uint64)[0] >> 1)


def sea_profile(config: Config, z0_m: float = DECK_SURFACE_Z0_M) -> DeckMotionProfile:
    """The deck motion of ``[sea] state`` (2-5), its surface resting at ``z0_m``."""
    sea = config.sea
    seed = derived_seed(sea.seed, config.platform.seed)
    return named_sea_state(sea.state, seed, z0_m=z0_m, gamma=sea.gamma)


def deck_rest_height_m(profile: DeckMotionProfile) -> float:
    """Rest surface height that keeps the deck's lowest possible surface ``DECK_GROUND_MARGIN_M`` up."""
    return max(DECK_SURFACE_Z0_M, profile.max_heave_m + DECK_GROUND_MARGIN_M)


def spec_edit(config: Config):
    """The MjSpec edit the config needs (deck hinges, rest height, motor lag), or None for none."""
    tilt = config.sea.enabled
    tau = config.motors.time_constant_s
    if not tilt and tau <= 0.0:
        return None
    rest = deck_rest_height_m(sea_profile(config)) if tilt else None

    def edit(spec: mujoco.MjSpec) -> None:
        if rest is not None:
            add_deck_tilt(spec)
            if rest != DECK_SURFACE_Z0_M:
                set_deck_rest_height(spec, rest)
        if tau > 0.0:
            add_motor_lag(spec, tau)

    return edit


def vehicle_variation(config: Config) -> VehicleVariation | None:
    """The drawn true mass scale and thrust gains, or None when ``[motors]`` varies nothing."""
    mo = config.motors
    if not mo.varies:
        return None
    rng = np.random.default_rng([mo.seed, config.run.seed])
    return draw_variation(rng, mo.mass_rel_std, mo.thrust_gain_rel_std)


def _unit(deg: float) -> tuple[float, float]:
    a = math.radians(deg)
    return math.cos(a), math.sin(a)


class WindForce:
    """A substep hook: the wind at the vehicle (advanced once per control step) and its drag on the body.

    The drag (``mjland.sim.wind.QUADROTOR_DRAG``) is computed every physics substep from
    the body's velocity and attitude, so it acts as the damping it is; it is written to
    ``xfrc_applied`` of the vehicle body (applied at its centre of mass). The Dryden
    parameters are those at the start height ``run.h0_m`` (held over the landing; below
    10 ft the 10 ft values, docs/at_sea.md).
    """

    def __init__(self, config: Config, body_id: int, dof: int):
        self.cfg = config.wind
        self.run_seed = config.run.seed
        self.dt_s = config.scene.control_dt_s
        self.height_m = config.run.h0_m
        self.body_id = int(body_id)
        self.dof = int(dof)
        self.drag = QUADROTOR_DRAG
        self.reset()

    def reset(self, t0_s: float = 0.0) -> None:
        """The field from its seed afresh (the same series every reset), its first sample at ``t0_s``."""
        w = self.cfg
        rng = np.random.default_rng([w.seed, self.run_seed])
        turbulence = None
        if w.turbulence != "off":
            w20 = w.mean_speed_mps if w.turbulence == "mean" else TURBULENCE_W20_MPS[w.turbulence]
            params = dryden_low_altitude(w20, self.height_m)
            turbulence = DrydenTurbulence(params, w.mean_speed_mps, self.dt_s, rng)
        gusts: tuple[Gust, ...] = ()
        if w.gust_speed_mps > 0.0:
            c, s = _unit(w.gust_direction_deg)
            v = w.gust_speed_mps
            gusts = (Gust(w.gust_start_s, w.gust_rise_s, (v * c, v * s, 0.0), w.gust_hold_s),)
        self.field = WindField(w.mean_speed_mps, w.direction_deg, turbulence, gusts)
        self._next_t = float(t0_s)
        self.force_n = (0.0, 0.0, 0.0)
        self._views_of = None  # the MjData the cached views below belong to

    @property
    def wind_mps(self) -> tuple[float, float, float]:
        """The wind at the vehicle now (world axes, m/s)."""
        return self.field.last

    def __call__(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        """Between mj_step1 and mj_step2: the wind sample (once per period) and the drag force."""
        if self._views_of is not d:  # row views into this MjData: no per-substep array wrappers
            f, b = self.dof, self.body_id
            self._vel, self._xmat, self._xfrc = d.qvel[f : f + 3], d.xmat[b], d.xfrc_applied[b, :3]
            self._views_of = d
        t = d.time
        if t >= self._next_t - 1e-9:  # one wind sample per control period
            self.field.step(t)
            self._next_t += self.dt_s
        force = self.drag.force_world(self._vel.tolist(), self.field.last, self._xmat.tolist())
        self._xfrc[:] = force
        self.force_n = force


class ImuChain:
    """What the vehicle's IMU reports (MuJoCo's gyro and accelerometer + MPU-6000 errors) and its attitude.

    ``sample`` is called once per control step after the physics: it corrupts the true
    readings (``mjland.sim.imu.ImuNoise``) and advances a Mahony filter
    (``mjland.estimation.attitude``) with them; the inner loop flies on ``quat`` and
    ``gyro``, the sensors read ``gyro`` and ``accel``.
    """

    def __init__(self, config: Config):
        self.cfg = config.imu
        self.run_seed = config.run.seed
        self.dt_s = config.scene.control_dt_s
        self.params = MPU6000.scaled(self.cfg.noise_scale)
        self.attitude_params = AttitudeParams(kp=self.cfg.attitude_kp)
        self.reset()

    def reset(self) -> None:
        """Noise from its seed afresh; the attitude estimate level (the vehicle is armed level)."""
        rng = np.random.default_rng([self.cfg.seed, self.run_seed])
        self.noise = ImuNoise(self.params, self.dt_s, rng)
        self.attitude = AttitudeEstimator(self.attitude_params)
        self.gyro = [0.0, 0.0, 0.0]
        self.accel = [0.0, 0.0, 0.0]
        self.quat: list[float] = [1.0, 0.0, 0.0, 0.0]
        self._first = True

    def sample(self, gyro_true, accel_true) -> None:
        """One IMU sample from the true readings; the attitude estimate advances by one period."""
        g, a = self.noise.corrupt(gyro_true, accel_true)
        self.gyro, self.accel = g, a
        self.attitude.update(g, a, 0.0 if self._first else self.dt_s)
        self._first = False
        self.quat = self.attitude.quat_list


__all__ = [
    "DECK_GROUND_MARGIN_M",
    "ImuChain",
    "WindForce",
    "deck_rest_height_m",
    "derived_seed",
    "sea_profile",
    "spec_edit",
    "vehicle_variation",
]
