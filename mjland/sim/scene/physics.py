"""``Scene``: one MjModel/MjData stepped by control period, with the substep hook (see the package)."""

from __future__ import annotations

import math
from collections.abc import Callable

import mujoco
import numpy as np

from mjland.config import Config, resolve_path
from mjland.errors import InputError
from mjland.sim import at_sea
from mjland.sim.deck_contact import TiltedDeck, deck_contact
from mjland.sim.deck_marking import marking_layout
from mjland.sim.deck_texture import deck_texture_for, pad_texture_for
from mjland.sim.deck_tilt import DeckTiltServos
from mjland.sim.ground_effect import make_factor_function
from mjland.sim.model_file import SceneModelError, load_model, substeps_per_control
from mjland.sim.motors import settle_motors
from mjland.sim.platform import heave_profile
from mjland.sim.scene.model_parts import SceneModelParts
from mjland.sim.truth import CAMERA_NAME, SceneTruth
from mjland.sim.vehicle import InnerLoop
from mjland.sim.vehicle_variation import apply_mass_scale

_DOWN = np.array([0.0, 0.0, -1.0])


class Scene(SceneModelParts, SceneTruth):
    """Quadrotor + heaving deck in MuJoCo; ``reset``, ``step``, ``close`` and named getters (SI units)."""

    camera_name = CAMERA_NAME

    def __init__(self, config: Config, textures: bool | None = None):
        """``textures``: load the model's image textures (for a camera); None = iff the vision sensor."""
        self.config = config
        self.textured = config.sensor.kind == "vision" if textures is None else bool(textures)
        deck_image = deck_texture_for(config.platform) if self.textured else None
        pad_image = pad_texture_for(config.platform) if self.textured else None
        self.model = load_model(
            resolve_path(config.scene.model_path), textures=self.textured, deck_texture=deck_image,
            edit=at_sea.spec_edit(config), marking=marking_layout(config.platform.marking),
            pad_image=pad_image,
        )
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.n_substeps = substeps_per_control(config.scene.control_dt_s, m.opt.timestep)
        if m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4:
            raise SceneModelError(
                "scene.model_path: the model's integrator is RK4, which MuJoCo cannot split into "
                "mj_step1/mj_step2 (the ground-effect hook runs between them); use implicitfast, "
                "implicit or Euler"
            )
        self._ids(m)
        # At sea (each None unless its config section is on: the default loop is untouched).
        self._tilt = DeckTiltServos(m) if config.sea.enabled else None
        if config.sea.enabled:
            self.profile = at_sea.sea_profile(config, z0_m=self.deck_rest_surface_z_m)
        else:
            self.profile = heave_profile(config.platform, z0_m=self.deck_rest_surface_z_m)
        self._tilt_ref = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        self.geometry = self._rotor_geometry(m)
        ge = config.ground_effect
        self._ge_enabled = ge.enabled
        self._factor = make_factor_function(self.geometry, ge.k_b, ge.max_factor)
        self.vehicle_params = self._vehicle_params(m)  # nominal: what the inner loop knows
        self.inner_loop = InnerLoop(self.vehicle_params, config.vehicle, config.scene.control_dt_s,
                                    rotors_tau_s=config.motors.time_constant_s)
        self.variation = at_sea.vehicle_variation(config)
        self._thrust_gains: list[float] | None = None
        if self.variation is not None:
            apply_mass_scale(m, self.variation.mass_scale)
            self._thrust_gains = list(self.variation.thrust_gains)
        self._lagged = config.motors.time_constant_s > 0.0
        self._imu = at_sea.ImuChain(config) if config.imu.enabled else None
        self._tipover_cos = math.cos(math.radians(config.vehicle.tipover_deg))
        # Per-substep state written by the substep hook (preallocated: no per-step allocation),
        # and views into MjData/MjModel memory (valid for the data's lifetime).
        d = self.data
        self._heights = [-1.0] * 4  # mj_ray distances (-1: nothing below); plain lists, cheap
        self._factors = [1.0] * 4
        self._gain = m.actuator_gainprm[:, 0]
        self._ctrl = d.ctrl
        self._rotor_xpos = [d.site_xpos[sid] for sid in self._rotor_sites]
        a0 = self._rotor_act[0]
        contiguous = self._rotor_act == list(range(a0, a0 + 4))
        self._rotor_ctrl = slice(a0, a0 + 4) if contiguous else self._rotor_act
        # Live views of MuJoCo's bad-qpos/qvel/qacc warning counters (MuJoCo resets the
        # state itself on these, so a finite state alone would hide the fault).
        self._bad_warnings = [d.warning[i] for i in self._warn_bad]
        # Per-step getters read these row views (plain float reads, no fancy indexing).
        self._foot_xpos = [d.geom_xpos[g] for g in self._feet]
        self._qpos = d.qpos
        f = self._free_qpos
        self._quat_view = d.qpos[f + 3 : f + 7]
        self._gyro_view = d.sensordata[self._gyro]
        self._ref = (0.0, self.profile.z0_m, 0.0, 0.0)  # (t_k, z, v, a) of the deck profile
        self._substep_hooks: list[Callable[[mujoco.MjModel, mujoco.MjData], None]] = []
        self._accel_view = d.sensordata[self._accel]
        self.wind: at_sea.WindForce | None = None
        if config.wind.enabled:
            self.wind = at_sea.WindForce(config, self._quad, self._free_dof)
            self._substep_hooks.append(self.wind)
        self._contact: dict | None = None
        self._closed = False
        self.reset(3.0, 0.0)

    def add_substep_hook(self, hook: Callable[[mujoco.MjModel, mujoco.MjData], None]) -> None:
        """Run ``hook(model, data)`` at every physics substep, after the built-in one.

        It runs between ``mj_step1`` (positions, velocities, sensors current) and
        ``mj_step2`` (forces, integration): the place to write forces (``xfrc_applied``,
        ``qfrc_applied``), actuator gains or set-points for this substep, e.g. wind or
        a motor model. Hooks run in the order added.
        """
        if not callable(hook):
            raise TypeError(f"add_substep_hook: expected a callable (model, data) -> None, got {hook!r}")
        self._substep_hooks.append(hook)

    def on_substep(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        """The per-substep hook (ground effect, deck servo, first contact), as MuJoCo's control callback."""
        self._on_substep(m, d)

    # ---- lifecycle --------------------------------------------------------------
    def set_heave_profile(self, profile) -> None:
        """Fly over another deck motion (a ``mjland.sim.platform.HeaveProfile``) from the next ``reset``."""
        self.profile = profile

    def reset(self, h0_m: float, v0_mps: float, t0_s: float = 0.0) -> None:
        """Vehicle level at camera height h0 above the deck, hdot = v0; deck on its profile at ``t0_s``.

        ``t0_s`` < 0 starts the clock before the landing's t = 0: the settling hover flies
        those seconds (``mjland.control.preroll``), then ``restart`` begins the landing.
        """
        h0 = float(h0_m)
        v0 = float(v0_mps)
        if not math.isfinite(h0) or h0 <= 0:
            raise InputError(f"run.h0_m: initial height must be a finite number > 0, got {h0_m!r}")
        if not math.isfinite(v0):
            raise InputError(f"run.v0_mps: initial velocity must be finite, got {v0_mps!r}")
        if h0 <= self.camera_above_feet_m:
            raise InputError(
                f"run.h0_m: {h0} m puts the feet in the deck; the camera sits "
                f"{self.camera_above_feet_m:.3f} m above the feet, so h0_m must exceed that"
            )
        self._check_open()
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        t0 = float(t0_s)
        d.time = t0
        zp, vp, ap = self.profile.state(t0)
        if self._tilt is not None:
            self._tilt_ref = self.profile.tilt_state(t0)
            self._tilt.set_state(d, self._tilt_ref)
        d.qpos[self._heave_qpos] = zp - self.deck_rest_surface_z_m
        d.qvel[self._heave_dof] = vp
        q = self._free_qpos
        d.qpos[q : q + 3] = (0.0, 0.0, zp + h0)
        d.qpos[q + 3 : q + 7] = (1.0, 0.0, 0.0, 0.0)
        d.qvel[self._free_dof + 2] = vp + v0
        self._ref = (t0, zp, vp, ap)
        d.ctrl[self._rotor_ctrl] = self.inner_loop.hover_thrust_n
        if self._lagged:
            settle_motors(m, d)  # the rotors already at hover speed
        self._gain[self._rotor_act] = 1.0 if self._thrust_gains is None else self._thrust_gains
        self._factors = [1.0] * 4
        self._thrust_cmd = np.full(4, self.inner_loop.hover_thrust_n)
        self.inner_loop.reset()
        self._touchdown_time_s: float | None = None
        self._touchdown_speed: float | None = None
        self._outcome: str | None = None
        self._max_track_err = 0.0
        self._fault_reason: str | None = None
        self._deck_v_substep = vp
        self._bad0 = sum(w.number for w in self._bad_warnings)
        self._contact = None
        if self.wind is not None:
            self.wind.reset(t0)
        self.forward()
        if self._imu is not None:
            self._imu.reset()
            self._imu.sample(self._gyro_view.tolist(), self._accel_view.tolist())

    def restart(self, h0_m: float, v0_mps: float) -> None:
        """The landing's start after the hover flown since ``reset(..., t0_s < 0)``: t = 0, the vehicle kept.

        The deck, the wind's series and the clock start as ``reset`` makes them, and
        the vehicle is put back at camera height h0 over the deck's centre with hdot = v0;
        what the vehicle settled on its own is kept: its attitude, lateral velocity and
        body rates, the rotors' states, the inner loop's trim, gains and motor model, and
        the IMU's errors and attitude estimate. (The simulated world is uniform in x and y:
        moving the vehicle back over the centre changes nothing it could sense.)
        """
        d = self.data
        q, f = self._free_qpos, self._free_dof
        quat = d.qpos[q + 3 : q + 7].copy()
        lateral = d.qvel[f : f + 2].copy()
        rates = d.qvel[f + 3 : f + 6].copy()
        adr = [int(a) for a in self.model.actuator_actadr[self._rotor_act] if a >= 0]
        act = [float(d.act[a]) for a in adr]  # the rotors' lag states (none without lag)
        loop = self.inner_loop
        kept = (list(loop.flow_integral), list(loop.motor_model), loop.yaw_ref_rad, loop.k_p, loop.k_i)
        imu = None if self._imu is None else dict(vars(self._imu))
        self.reset(h0_m, v0_mps)
        d.qpos[q + 3 : q + 7] = quat
        d.qvel[f : f + 2] = lateral
        d.qvel[f + 3 : f + 6] = rates
        for a, v in zip(adr, act, strict=True):
            d.act[a] = v
        loop.flow_integral, loop.motor_model, loop.yaw_ref_rad, loop.k_p, loop.k_i = kept
        if imu is not None and self._imu is not None:
            vars(self._imu).update(imu)
        self.forward()

    def forward(self) -> None:
        """Recompute derived quantities (and the rotor rays) after the state was edited by hand."""
        self._check_open()
        m, d = self.model, self.data
        self._plane_cache = None
        mujoco.mj_forward(m, d)  # poses for the rays
        self._on_substep(m, d)  # gains and servo set-point at this state
        mujoco.mj_forward(m, d)  # forces and accelerations with them

    def close(self) -> None:
        """Mark the Scene closed: later steps raise (idempotent; MuJoCo frees its memory itself)."""
        self._closed = True

    def __enter__(self) -> Scene:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _check_open(self) -> None:
        if self._closed:
            raise RuntimeError("Scene is closed; create a new Scene")

    # ---- stepping ---------------------------------------------------------------
    def step(self, u_mps2: float, ventral_flow: tuple[float, float] | None = None) -> None:
        """One control period: inner loop u -> thrusts, then n_substeps physics steps with ground effect."""
        if self._closed:
            self._check_open()
        if mujoco.get_mjcb_control() is not None:
            raise RuntimeError(
                "mujoco's global control callback (mujoco.set_mjcb_control) is set by other code; "
                "MuJoCo would call it inside this Scene's physics too. Clear it with "
                "mujoco.set_mjcb_control(None)."
            )
        if not math.isfinite(u_mps2):
            if self._outcome is None:
                self._outcome = "fault"
                self._fault_reason = f"non-finite command u = {u_mps2!r}"
            return
        d = self.data
        imu = self._imu
        if imu is None:
            thrusts = self.inner_loop.command(  # plain floats: numpy scalar arithmetic is slower
                float(u_mps2), self._quat_view.tolist(), self._gyro_view.tolist(), ventral_flow
            )
        else:  # the attitude estimate and the gyro as the IMU reports them
            thrusts = self.inner_loop.command(float(u_mps2), imu.quat, imu.gyro, ventral_flow)
        self._thrust_cmd[:] = thrusts
        self._ctrl[self._rotor_ctrl] = thrusts
        t = d.time
        if self._ref[0] != t:  # time changed outside step(): re-evaluate the profile
            self._set_reference(t)
        m = self.model
        step1, step2, hook = mujoco.mj_step1, mujoco.mj_step2, self._on_substep
        for _ in range(self.n_substeps):
            step1(m, d)
            hook(m, d)
            step2(m, d)
        # mj_step2 leaves xpos/xquat/geom/site/camera poses at the start of the last substep;
        # bring them to the integrated qpos so getters and renders match d.time.
        mujoco.mj_kinematics(m, d)
        mujoco.mj_camlight(m, d)
        t = d.time
        ref = self._set_reference(t)
        self._plane_cache = None
        if imu is not None:
            imu.sample(self._gyro_view.tolist(), self._accel_view.tolist())
        err = abs(self._deck_xpos[2] - ref[1])
        if err > self._max_track_err:
            self._max_track_err = err
        if self._outcome is None:
            self._outcome = self._check_end()

    def _set_reference(self, t: float) -> tuple:
        """The deck profile's (t, z, v, a) at ``t`` (and the tilt's, at sea: one evaluation)."""
        if self._tilt is None:
            self._ref = (t, *self.profile.state(t))
        else:
            fs = self.profile.full_state(t)
            self._ref = (t, fs[0], fs[1], fs[2])
            self._tilt_ref = tuple(fs[3:])
        return self._ref

    def _on_substep(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        """Between mj_step1 and mj_step2: ground effect per rotor, deck servo set-point, first contact."""
        # Plain Python floats and one slice write per array: this runs 5 times per control step.
        ray = mujoco.mj_ray
        quad = self._quad
        p0, p1, p2, p3 = self._rotor_xpos  # four rays written out: no comprehension frame per substep
        heights = [
            ray(m, d, p0, _DOWN, None, 1, quad, None), ray(m, d, p1, _DOWN, None, 1, quad, None),
            ray(m, d, p2, _DOWN, None, 1, quad, None), ray(m, d, p3, _DOWN, None, 1, quad, None),
        ]
        self._heights = heights
        if self._ge_enabled:
            factor = self._factor
            z0, z1, z2, z3 = heights  # -1: no surface below
            factors = [
                factor(z0) if z0 >= 0.0 else 1.0, factor(z1) if z1 >= 0.0 else 1.0,
                factor(z2) if z2 >= 0.0 else 1.0, factor(z3) if z3 >= 0.0 else 1.0,
            ]
            self._factors = factors
            k = self._thrust_gains
            if k is not None:  # per-rotor thrust gains of a varied vehicle
                factors = [f * g for f, g in zip(factors, k, strict=True)]
            self._gain[self._rotor_ctrl] = factors
        t_k, z_k, v_k, a_k = self._ref
        s = d.time - t_k
        ctrl = self._ctrl
        ctrl[self._servo] = z_k + (v_k + 0.5 * a_k * s) * s - self.deck_rest_surface_z_m
        ctrl[self._ff] = self._ff_mass * a_k + self._servo_kv * (v_k + a_k * s)
        if self._tilt is not None:
            self._tilt.set_controls(ctrl, self._tilt_ref, s)
        self._deck_v_substep = self._qvel[self._heave_dof]  # for the deck's true acceleration
        if d.ncon and self._touchdown_time_s is None:
            self._detect_touchdown(d)
        for hook in self._substep_hooks:
            hook(m, d)

    def _detect_touchdown(self, d: mujoco.MjData) -> None:
        feet = self._feet_set
        deck = self._deck_geom
        for g1, g2 in d.contact.geom[: d.ncon]:
            if (g1 == deck and g2 in feet) or (g2 == deck and g1 in feet):
                self._touchdown_time_s = float(d.time)
                self._contact = self._deck_contact(d)
                self._touchdown_speed = self._contact["touchdown_normal_speed_mps"]
                return

    @property
    def attitude_estimate(self) -> np.ndarray | None:
        """The inner loop's attitude estimate (w, x, y, z) from the IMU; None when it flies on the truth."""
        return None if self._imu is None else np.array(self._imu.quat)

    @property
    def vertical_specific_force_mps2(self) -> float:
        """The IMU's specific force along the world's vertical (m/s^2, +g at hover).

        The accelerometer's reading turned by the attitude the inner loop flies on: the
        IMU's estimate when ``[imu]`` is on, the exact attitude of the paper's exact IMU
        otherwise.
        """
        f = self.accelerometer
        w, x, y, z = self._imu.quat if self._imu is not None else self._quat_view.tolist()
        return float(2.0 * (x * z - w * y) * f[0] + 2.0 * (y * z + w * x) * f[1]
                     + (1.0 - 2.0 * (x * x + y * y)) * f[2])  # fmt: skip

    @property
    def deck_contact(self) -> dict | None:
        """The deck-relative touchdown figures at first foot-deck contact (None before it)."""
        return None if self._contact is None else dict(self._contact)

    def _deck_contact(self, d: mujoco.MjData) -> dict:
        """The touchdown figures relative to the deck (``mjland.sim.deck_contact``) at this substep."""
        q = self._quad_xpos.tolist()
        f = self._free_dof
        tilted = None
        if self._tilt is not None:
            tilted = TiltedDeck(self.deck_normal, self._deck_point_velocity(q), self.deck_tilt_deg)
        return deck_contact(
            q, d.qvel[f : f + 3].tolist(), self._quad_xmat.tolist(), self._deck_xpos.tolist(),
            float(d.qvel[self._heave_dof]), float(-self.model.opt.gravity[2]), self._tip, tilted,
        )

    def _check_end(self) -> str | None:
        q = self._qpos
        v = self._qvel
        bad = self._bad_warnings
        if (
            not math.isfinite(q @ q + v @ v)
            or bad[0].number + bad[1].number + bad[2].number > self._bad0
        ):
            self._fault_reason = "non-finite or unstable physics state (MuJoCo reset it)"
            return "fault"
        if self._touchdown_time_s is not None:
            return "touchdown"
        _, x, y, _ = self._quat_view.tolist()
        if 1.0 - 2.0 * (x * x + y * y) < self._tipover_cos:
            return "tipover"
        return None


__all__ = ["Scene"]
