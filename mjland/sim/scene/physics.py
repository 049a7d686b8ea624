"""``Scene``: one MjModel/MjData stepped by control period, its world built of parts (see the package)."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from operator import attrgetter
from typing import Any

import mujoco
import numpy as np

from mjland.config import Config, resolve_path
from mjland.errors import InputError
from mjland.interfaces import SceneLayout
from mjland.sim.deck_marking import marking_layout
from mjland.sim.deck_texture import deck_texture_for, pad_texture_for
from mjland.sim.model_file import SceneModelError, load_model, substeps_per_control
from mjland.sim.scene.ending import RunEnding
from mjland.sim.scene.handover import Settled
from mjland.sim.scene.model_parts import ModelParts
from mjland.sim.scene.substeps import HookPart, chain
from mjland.sim.truth import CAMERA_NAME
from mjland.sim.vehicle import InnerLoop
from mjland.sim.world import World, check_part, hooks, world_for
from mjland.types import LateralCommand


def _truth(name: str) -> Any:
    """A read-only Scene attribute that is ``Scene.truth.<name>`` (a C-level getter, no Python frame)."""
    return property(attrgetter(f"truth.{name}"), doc=f"``Scene.truth.{name}``.")


class Scene:
    """Quadrotor + heaving deck in MuJoCo and the world's parts; ``reset``, ``step``, ``close``, getters (SI).

    ``parts``: the user's own world parts (``mjland.sim.world.WorldPart``), after the built-in
    ones (ground effect, the deck's motion, the at-sea sections the config turns on, the IMU).
    """

    camera_name = CAMERA_NAME

    def __init__(self, config: Config, textures: bool | None = None, parts: Iterable[Any] = ()):
        """``textures``: load the model's image textures (for a camera); None = iff the vision sensor."""
        self.config = config
        user = list(parts)
        for part in user:
            check_part(part)
        self.textured = config.sensor.kind == "vision" if textures is None else bool(textures)
        deck_image = deck_texture_for(config.platform) if self.textured else None
        pad_image = pad_texture_for(config.platform) if self.textured else None
        world: World = world_for(config)
        self.ground_effect, self.deck, self.imu = world.ground_effect, world.deck, world.imu
        self.wind, self.variation = world.wind, world.variation
        self.parts: list[Any] = [*world.parts, *user]
        edits = hooks(self.parts, "edit_spec")

        def edit(spec: mujoco.MjSpec) -> None:
            for e in edits:
                e(spec)

        self.model = load_model(
            resolve_path(config.scene.model_path), textures=self.textured, deck_texture=deck_image,
            edit=edit if edits else None, marking=marking_layout(config.platform.marking),
            pad_image=pad_image,
        )
        self.data = mujoco.MjData(self.model)
        m, d = self.model, self.data
        self.n_substeps = substeps_per_control(config.scene.control_dt_s, m.opt.timestep)
        if m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4:
            raise SceneModelError(
                "scene.model_path: the model's integrator is RK4, which MuJoCo cannot split into "
                "mj_step1/mj_step2 (the ground-effect hook runs between them); use implicitfast, "
                "implicit or Euler"
            )
        self.ids = ids = ModelParts(m)
        self.deck_rest_surface_z_m = ids.deck_rest_surface_z_m
        self.geometry = ids.rotor_geometry(m)
        self.vehicle_params = ids.vehicle_params(m)  # nominal: what the inner loop knows
        self.inner_loop = InnerLoop(self.vehicle_params, config.vehicle, config.scene.control_dt_s,
                                    rotors_tau_s=config.motors.time_constant_s)
        for part in self.parts:
            part.bind(self)
        self.truth = self.deck.truth_class(self)
        self.ending = RunEnding(m, d, ids, self.truth, config.vehicle.tipover_deg)
        # Per-hook lists of bound methods, built once: a part costs nothing at a hook it leaves alone.
        self._reset_hooks = hooks(self.parts, "reset")
        self._substep_hooks: list[Callable[[Any, Any], None]] = [
            *hooks(world.parts, "substep"), self.ending.watch_contact, *hooks(user, "substep")
        ]
        self._control_hooks = hooks(self.parts, "control_step")
        self._substep = chain(self._substep_hooks)
        # Views into MjData/MjModel memory (valid for the data's lifetime).
        self._ctrl = d.ctrl
        self._rotor_ctrl = ids.rotor_ctrl
        self._rotor_act = tuple(ids.rotor_act)
        self._closed = False
        self.reset(3.0, 0.0)

    # ---- what the parts bind to ---------------------------------------------------
    @property
    def vehicle_body(self) -> int:
        """MuJoCo id of the vehicle's body (``quad``): where ``xfrc_applied`` pushes it."""
        return self.ids.quad

    @property
    def vehicle_dof(self) -> int:
        """Index in ``data.qvel`` of the vehicle's free joint (3 linear, then 3 angular, body axes)."""
        return self.ids.free_dof

    @property
    def rotor_actuators(self) -> list[int]:
        """MuJoCo ids of the rotor actuators (fl, fr, rl, rr)."""
        return list(self.ids.rotor_act)

    @property
    def rotor_sites(self) -> tuple[int, ...]:
        """MuJoCo ids of the rotor sites (fl, fr, rl, rr)."""
        return tuple(self.ids.rotor_sites)

    @property
    def deck_geom(self) -> int:
        """MuJoCo id of the deck's box geom."""
        return self.ids.deck_geom

    @property
    def deck_mass_kg(self) -> float:
        """The deck body's mass (kg), as the heave servo's feedforward uses it."""
        return self.ids.deck_mass_kg

    @property
    def camera_id(self) -> int:
        """MuJoCo id of camera ``down``."""
        return self.ids.cam

    @property
    def profile(self) -> Any:
        """The deck's motion (``mjland.sim.platform.HeaveProfile`` or a sea state's profile)."""
        return self.deck.profile

    @property
    def layout(self) -> SceneLayout:
        """What a recording draws of this model: rotor centres and radius, the deck box."""
        hx, hy, hz = self.model.geom_size[self.ids.deck_geom]
        return SceneLayout(
            rotor_xy_m=self.vehicle_params.rotor_xy_m,
            rotor_radius_m=self.geometry.rotor_radius_m,
            deck_half_extents_m=(float(hx), float(hy), float(hz)),
        )

    def add_substep_hook(self, hook: Callable[[mujoco.MjModel, mujoco.MjData], None]) -> None:
        """Run ``hook(model, data)`` at every physics substep, after the parts' own.

        It runs between ``mj_step1`` (positions, velocities, sensors current) and
        ``mj_step2`` (forces, integration): the place to write forces (``xfrc_applied``,
        ``qfrc_applied``), actuator gains or set-points for this substep. Hooks run in
        the order added. (A part with more hooks than this: ``Scene(..., parts=[...])``.)
        """
        if not callable(hook):
            raise TypeError(f"add_substep_hook: expected a callable (model, data) -> None, got {hook!r}")
        part = HookPart(hook)
        self.parts.append(part)
        self._substep_hooks.append(part.substep)
        self._substep = chain(self._substep_hooks)

    def on_substep(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        """The per-substep hooks (the parts', first contact), as MuJoCo's control callback runs them."""
        self._substep(m, d)

    # ---- lifecycle --------------------------------------------------------------
    def set_heave_profile(self, profile) -> None:
        """Fly over another deck motion (a ``mjland.sim.platform.HeaveProfile``) from the next ``reset``."""
        self.deck.profile = profile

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
        d.ctrl[self._rotor_ctrl] = self.inner_loop.hover_thrust_n
        for hook in self._reset_hooks:  # the deck on its profile, the parts reseeded
            hook(d, t0)
        _, zp, vp, _ = self.deck.ref
        q = self.ids.free_qpos
        d.qpos[q : q + 3] = (0.0, 0.0, zp + h0)
        d.qpos[q + 3 : q + 7] = (1.0, 0.0, 0.0, 0.0)
        d.qvel[self.ids.free_dof + 2] = vp + v0
        self.truth.commands = [self.inner_loop.hover_thrust_n] * 4
        self.inner_loop.reset()
        self.ending.reset()
        self.forward()
        self.imu.sample()

    def restart(self, h0_m: float, v0_mps: float) -> None:
        """The landing's start after the hover flown since ``reset(..., t0_s < 0)``: t = 0, the vehicle kept.

        The deck, the wind's series and the clock start as ``reset`` makes them, and
        the vehicle is put back at camera height h0 over the deck's centre with hdot = v0;
        what the vehicle settled on its own is kept: its attitude, lateral velocity and
        body rates, the rotors' states, the inner loop's trim, gains and motor model, and
        what each part's ``hold`` keeps (the IMU's errors and attitude estimate):
        ``mjland.sim.scene.handover``. (The simulated world is uniform in x and y: moving the
        vehicle back over the centre changes nothing it could sense.)
        """
        settled = Settled.take(self)
        self.reset(h0_m, v0_mps)
        settled.put_back(self)
        self.forward()

    def forward(self) -> None:
        """Recompute derived quantities (and the rotor rays) after the state was edited by hand."""
        self._check_open()
        m, d = self.model, self.data
        self.truth.moved()
        mujoco.mj_forward(m, d)  # poses for the rays
        self._substep(m, d)  # gains and servo set-points at this state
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
    def step(self, u_mps2: float, ventral_flow: tuple[float, float] | None = None,
             lateral: LateralCommand | None = None) -> None:
        """One control period: inner loop u -> thrusts, then n_substeps physics steps with the parts.

        ``lateral``: tilt set-points from guidance, flown instead of the ventral-flow hold.
        """
        if self._closed:
            self._check_open()
        if mujoco.get_mjcb_control() is not None:
            raise RuntimeError(
                "mujoco's global control callback (mujoco.set_mjcb_control) is set by other code; "
                "MuJoCo would call it inside this Scene's physics too. Clear it with "
                "mujoco.set_mjcb_control(None)."
            )
        if not math.isfinite(u_mps2):
            self.ending.fault(f"non-finite command u = {u_mps2!r}")
            return
        d = self.data
        imu = self.imu  # the attitude and gyro as the vehicle's IMU reports them (plain floats)
        thrusts = self.inner_loop.command(float(u_mps2), imu.quat, imu.gyro, ventral_flow, lateral, imu.accel)
        self.truth.commands = thrusts
        ctrl = self._ctrl  # one scalar write each: no list-to-array conversion
        r0, r1, r2, r3 = self._rotor_act
        ctrl[r0], ctrl[r1], ctrl[r2], ctrl[r3] = thrusts
        t = d.time
        deck = self.deck
        if deck.ref[0] != t:  # time changed outside step(): re-evaluate the profile
            deck.set_reference(t)
        m = self.model
        step1, step2, hook = mujoco.mj_step1, mujoco.mj_step2, self._substep
        for _ in range(self.n_substeps):
            step1(m, d)
            hook(m, d)
            step2(m, d)
        # mj_step2 leaves xpos/xquat/geom/site/camera poses at the start of the last substep;
        # bring them to the integrated qpos so getters and renders match d.time.
        mujoco.mj_kinematics(m, d)
        mujoco.mj_camlight(m, d)
        self.truth.moved()
        for hook in self._control_hooks:  # the deck's next reference, the IMU's sample
            hook(m, d)
        self.ending.check()

    # ---- the run, as the vehicle and the episode see it ---------------------------
    @property
    def attitude_estimate(self) -> np.ndarray | None:
        """The inner loop's attitude estimate (w, x, y, z) from the IMU; None when it flies on the truth."""
        return self.imu.attitude_estimate

    @property
    def vertical_specific_force_mps2(self) -> float:
        """The IMU's specific force along the world's vertical (m/s^2, +g at hover).

        The accelerometer's reading turned by the attitude the inner loop flies on: the
        IMU's estimate when ``[imu]`` is on, the exact attitude of the paper's exact IMU
        otherwise.
        """
        f = self.truth.accelerometer
        w, x, y, z = self.imu.quat
        return float(2.0 * (x * z - w * y) * f[0] + 2.0 * (y * z + w * x) * f[1]
                     + (1.0 - 2.0 * (x * x + y * y)) * f[2])  # fmt: skip

    @property
    def thrust_saturated(self) -> bool:
        """True when the last inner-loop command had to be clipped to [0, thrust_max]."""
        return self.inner_loop.saturated

    @property
    def deck_contact(self) -> dict | None:
        """The deck-relative touchdown figures at first foot-deck contact (None before it)."""
        c = self.ending.contact
        return None if c is None else dict(c)

    @property
    def outcome(self) -> str | None:
        """None while flying; "touchdown", "tipover" or "fault" once the run has ended."""
        return self.ending.outcome

    @property
    def fault_reason(self) -> str | None:
        """Why the run ended with "fault" (None otherwise)."""
        return self.ending.fault_reason

    @property
    def touchdown_speed_mps(self) -> float | None:
        """Vertical speed relative to the deck at first foot-deck contact (m/s, positive = closing)."""
        return self.ending.touchdown_speed_mps

    @property
    def touchdown_time_s(self) -> float | None:
        """Simulated time of the first foot-deck contact (s)."""
        return self.ending.touchdown_time_s

    # ---- the truth, read through ``Scene.truth`` (mjland.sim.truth.SceneTruth) ------
    time_s = _truth("time_s")
    deck_height_m = _truth("deck_height_m")
    deck_velocity_mps = _truth("deck_velocity_mps")
    deck_position = _truth("deck_position")
    deck_quat = _truth("deck_quat")
    camera_position = _truth("camera_position")
    vehicle_position = _truth("vehicle_position")
    vehicle_z_m = _truth("vehicle_z_m")
    vehicle_quat = _truth("vehicle_quat")
    vehicle_velocity_mps = _truth("vehicle_velocity_mps")
    true_flow = _truth("true_flow")
    attitude_rpy = _truth("attitude_rpy")
    tilt_deg = _truth("tilt_deg")
    deck_normal = _truth("deck_normal")
    deck_tilt_deg = _truth("deck_tilt_deg")
    height_m = _truth("height_m")
    height_rate_mps = _truth("height_rate_mps")
    true_ventral_flow = _truth("true_ventral_flow")
    body_rates = _truth("body_rates")
    accelerometer = _truth("accelerometer")
    camera_above_feet_m = _truth("camera_above_feet_m")
    camera_fovy_deg = _truth("camera_fovy_deg")
    deck_acceleration_mps2 = _truth("deck_acceleration_mps2")
    gear_clearance_m = _truth("gear_clearance_m")
    rotor_heights_m = _truth("rotor_heights_m")
    ground_effect_factors = _truth("ground_effect_factors")
    ground_effect_factor = _truth("ground_effect_factor")
    thrust_commands_n = _truth("thrust_commands_n")
    thrusts_n = _truth("thrusts_n")
    heave_tracking_error_m = _truth("heave_tracking_error_m")
    max_heave_tracking_error_m = _truth("max_heave_tracking_error_m")
    foot_deck_contacts = _truth("foot_deck_contacts")


__all__ = ["Scene"]
