"""The simulated truth in SI units as named getters: one set, for the Scene and the posed scene (DESIGN 1-2).

``KinematicTruth`` holds every getter that MjData alone answers (poses, velocities, the
height and the flows, the IMU): ``mjland.sim.scene.Scene`` and
``mjland.vision.posed_scene.PosedScene`` both bind it to their model with
``bind_truth``, so they cannot disagree. ``SceneTruth`` adds what only the stepping
Scene knows (ground effect, thrusts, the end of the run). Getters are plain-float
reads of views into MjData: the loop calls several of them every control step.

Conventions: ``height_m`` is the camera's height above the deck surface straight
below it (the deck is a horizontal box on a vertical slide, so this is camera z minus
deck surface z while the vehicle is over the deck); ``height_rate_mps`` is its rate,
+ up; ``true_flow = hdot / h``; the ventral flows are the camera's velocity relative
to the deck over h, in image axes.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np

from mjland.sim.vehicle import quat_to_rpy

QUAD_BODY, DECK_BODY, DECK_SURFACE_SITE, CAMERA_NAME = "quad", "deck", "deck_surface", "down"
QUAD_JOINT, HEAVE_JOINT, GYRO_SENSOR, ACCEL_SENSOR = "quad_free", "heave", "gyro", "accel"


class KinematicTruth:
    """The getters MjData alone answers; ``bind_truth(need)`` sets the views they read."""

    model: Any
    data: Any
    _quad: int
    _deck: int
    _cam: int
    _deck_site: int
    _free_qpos: int
    _free_dof: int
    _heave_qpos: int
    _heave_dof: int
    _vz_idx: int
    _gyro: slice
    _accel: slice
    _qvel: np.ndarray
    _quad_xpos: np.ndarray
    _quad_xmat: np.ndarray
    _deck_xpos: np.ndarray
    _deck_site_xmat: np.ndarray
    _tilt: Any = None  # a DeckTiltServos where a sea state rolls and pitches the deck (Scene)
    _imu: Any = None  # an at-sea ImuChain where [imu] is on (Scene): the readings it reports
    _plane_cache: tuple | None = None  # _tilted_height of the present state (tilting decks only)

    def bind_truth(self, need: Callable[[Any, str], int]) -> None:
        """Look up the named bodies, joints, site and sensors (``need(kind, name)`` raises if absent)."""
        m, d, ob = self.model, self.data, mujoco.mjtObj
        self._quad = need(ob.mjOBJ_BODY, QUAD_BODY)
        self._deck = need(ob.mjOBJ_BODY, DECK_BODY)
        self._deck_site = need(ob.mjOBJ_SITE, DECK_SURFACE_SITE)
        self._cam = need(ob.mjOBJ_CAMERA, CAMERA_NAME)
        free, heave = need(ob.mjOBJ_JOINT, QUAD_JOINT), need(ob.mjOBJ_JOINT, HEAVE_JOINT)
        self._free_qpos, self._free_dof = int(m.jnt_qposadr[free]), int(m.jnt_dofadr[free])
        self._heave_qpos, self._heave_dof = int(m.jnt_qposadr[heave]), int(m.jnt_dofadr[heave])
        self._vz_idx = self._free_dof + 2
        gyro, accel = need(ob.mjOBJ_SENSOR, GYRO_SENSOR), need(ob.mjOBJ_SENSOR, ACCEL_SENSOR)
        self._gyro = slice(m.sensor_adr[gyro], m.sensor_adr[gyro] + 3)
        self._accel = slice(m.sensor_adr[accel], m.sensor_adr[accel] + 3)
        # Row views into MjData (valid for the data's lifetime): plain float reads per step.
        self._qvel = d.qvel
        self._quad_xpos = d.xpos[self._quad]
        self._quad_xmat = d.xmat[self._quad]
        self._deck_xpos = d.site_xpos[self._deck_site]
        self._deck_site_xmat = d.site_xmat[self._deck_site]

    @property
    def vehicle_dof(self) -> int:
        """Index in ``data.qvel`` of the vehicle's free joint (3 linear, then 3 angular, body axes)."""
        return self._free_dof

    @property
    def camera_id(self) -> int:
        """MuJoCo id of camera ``down``."""
        return self._cam

    @property
    def time_s(self) -> float:
        """Simulated time since reset (s)."""
        return float(self.data.time)

    @property
    def deck_height_m(self) -> float:
        """World z of the deck surface (m)."""
        return float(self._deck_xpos[2])

    @property
    def deck_velocity_mps(self) -> float:
        """Vertical velocity of the deck (m/s, + up)."""
        return float(self._qvel[self._heave_dof])

    @property
    def deck_position(self) -> np.ndarray:
        """World position of the deck body (the box centre, 0.05 m below the surface) (3,)."""
        return self.data.xpos[self._deck].copy()

    @property
    def deck_quat(self) -> np.ndarray:
        """Deck orientation quaternion (w, x, y, z), deck to world (4,): its roll and pitch, if any."""
        return self.data.xquat[self._deck].copy()

    @property
    def camera_position(self) -> np.ndarray:
        """World position of camera ``down`` (3,) (the quad body origin)."""
        return self.data.cam_xpos[self._cam].copy()

    @property
    def vehicle_position(self) -> np.ndarray:
        """World position of the quad body origin (= the camera) (3,)."""
        return self._quad_xpos.copy()

    @property
    def vehicle_z_m(self) -> float:
        """World z of the quad body origin (= the camera) (m)."""
        return float(self._quad_xpos[2])

    @property
    def vehicle_quat(self) -> np.ndarray:
        """Vehicle orientation quaternion (w, x, y, z), body to world (4,)."""
        return self.data.xquat[self._quad].copy()

    @property
    def vehicle_velocity_mps(self) -> np.ndarray:
        """World linear velocity of the body origin (= the camera) (3,)."""
        f = self._free_dof
        return self._qvel[f : f + 3].copy()

    @property
    def true_flow(self) -> float:
        """x = hdot / h (1/s): the paper's optic-flow output, negative in descent."""
        return self.height_rate_mps / self.height_m

    @property
    def attitude_rpy(self) -> np.ndarray:
        """Roll, pitch, yaw (rad, ZYX) of the vehicle (3,)."""
        return np.array(quat_to_rpy(*self.data.xquat[self._quad]))

    @property
    def tilt_deg(self) -> float:
        """Angle between body z and world z (deg)."""
        _, x, y, _ = self.data.xquat[self._quad]
        return math.degrees(math.acos(min(1.0, max(-1.0, 1.0 - 2.0 * (x * x + y * y)))))

    # ---- the deck as a plane (rolling and pitching at sea; flat otherwise) --------
    @property
    def deck_normal(self) -> tuple[float, float, float]:
        """The deck surface's unit normal, world axes ((0, 0, 1) unless a sea state tilts it)."""
        r = self._deck_site_xmat
        return float(r[2]), float(r[5]), float(r[8])

    @property
    def deck_tilt_deg(self) -> float:
        """Angle of the deck's normal from world up (deg); 0 for the default heaving deck."""
        if self._tilt is None:
            return 0.0
        return math.degrees(math.acos(min(1.0, float(self._deck_site_xmat[8]))))

    def _deck_omega(self) -> tuple[float, float, float]:
        """The deck's angular velocity (world): pitch rate about y, roll rate about the pitched x axis."""
        q, v = self.data.qpos, self._qvel
        (pa, _), (pv, rv) = self._tilt.qpos_adr, self._tilt.dof_adr
        p, pd, rd = float(q[pa]), float(v[pv]), float(v[rv])
        return rd * math.cos(p), pd, -rd * math.sin(p)

    def _deck_point_velocity(self, point) -> tuple[float, float, float]:
        """World velocity of the deck's material point at ``point`` (the hinges pivot at the site)."""
        s = self._deck_xpos
        wx, wy, wz = self._deck_omega()
        rx, ry, rz = point[0] - s[0], point[1] - s[1], point[2] - s[2]
        vh = float(self._qvel[self._heave_dof])
        return wy * rz - wz * ry, wz * rx - wx * rz, vh + wx * ry - wy * rx

    def _tilted_height(self) -> tuple[float, float, tuple[float, float, float]]:
        """(h, hdot, camera velocity relative to the deck point below it) over a tilted deck.

        Kept until the state changes (the Scene empties ``_plane_cache`` after each step and
        on ``forward``): the loop reads several of these getters per control step.
        """
        cache = self._plane_cache
        if cache is not None:
            return cache
        c, s = self._quad_xpos.tolist(), self._deck_xpos.tolist()
        r = self._deck_site_xmat.tolist()
        nx, ny, nz = r[2], r[5], r[8]  # deck_normal
        dx, dy, dz = c[0] - s[0], c[1] - s[1], c[2] - s[2]
        h = (dx * nx + dy * ny + dz * nz) / nz  # vertical distance from the camera to the plane
        f = self._free_dof
        vx, vy, vz = self._qvel[f : f + 3].tolist()
        wx, wy, wz = self._deck_omega()
        vh = float(self._qvel[self._heave_dof])
        # _deck_point_velocity of the deck point below the camera, with the omega just read.
        qx, qy, qz = c[0] - s[0], c[1] - s[1], (c[2] - h) - s[2]
        px, py, pz = wy * qz - wz * qy, wz * qx - wx * qz, vh + wx * qy - wy * qx
        rel = (vx - px, vy - py, vz - pz)
        ndx, ndy, ndz = wy * nz - wz * ny, wz * nx - wx * nz, wx * ny - wy * nx  # n' = w x n
        num_dot = vx * nx + vy * ny + (vz - vh) * nz + dx * ndx + dy * ndy + dz * ndz
        hdot = (num_dot - h * ndz) / nz
        self._plane_cache = (h, hdot, rel)
        return self._plane_cache

    @property
    def height_m(self) -> float:
        """h: camera height above the deck surface straight below it (m)."""
        if self._tilt is None:
            return float(self._quad_xpos[2] - self._deck_xpos[2])
        return self._tilted_height()[0]

    @property
    def height_rate_mps(self) -> float:
        """hdot: rate of h (m/s, + up): camera vertical velocity relative to the deck."""
        if self._tilt is None:
            v = self._qvel
            return float(v[self._vz_idx] - v[self._heave_dof])
        return self._tilted_height()[1]

    @property
    def true_ventral_flow(self) -> tuple[float, float]:
        """Camera velocity relative to the deck point below it over h, image axes (1/s)."""
        if self._tilt is None:
            f = self._free_dof
            vx, vy, vz = self._qvel[f : f + 3].tolist()
            vz -= float(self._qvel[self._heave_dof])
            r = self._quad_xmat.tolist()  # body-to-world, row-major: v_body = R^T v
            h = self.height_m
            return (r[0] * vx + r[3] * vy + r[6] * vz) / h, -(r[1] * vx + r[4] * vy + r[7] * vz) / h
        h, _, (vx, vy, vz) = self._tilted_height()
        r = self._quad_xmat.tolist()
        return (r[0] * vx + r[3] * vy + r[6] * vz) / h, -(r[1] * vx + r[4] * vy + r[7] * vz) / h

    # ---- the IMU as the vehicle reads it -----------------------------------------
    @property
    def body_rates(self) -> np.ndarray:
        """The IMU's gyro (rad/s, body axes): MuJoCo's gyro, plus the [imu] errors when on (3,)."""
        if self._imu is None:
            return self.data.sensordata[self._gyro].copy()
        return np.array(self._imu.gyro)

    @property
    def accelerometer(self) -> np.ndarray:
        """The IMU's specific force (m/s^2, body axes): MuJoCo's, plus the [imu] errors when on (3,)."""
        if self._imu is None:
            return self.data.sensordata[self._accel].copy()
        return np.array(self._imu.accel)


class SceneTruth(KinematicTruth):
    """The truth only the stepping Scene knows, beside the kinematic getters (mixed into ``Scene``)."""

    _foot_pos_body: np.ndarray
    _foot_radius: float
    _foot_xpos: list
    _deck_v_substep: float
    _dt: float
    _heights: list
    _factors: list
    _thrust_cmd: np.ndarray
    _rotor_act: list
    inner_loop: Any
    _ref: tuple
    profile: Any
    _max_track_err: float
    _feet_set: frozenset
    _deck_geom: int
    _outcome: str | None
    _fault_reason: str | None
    _touchdown_speed: float | None
    _touchdown_time_s: float | None

    @property
    def camera_above_feet_m(self) -> float:
        """Camera height above the lowest foot point with the vehicle level (m)."""
        return float(-(self._foot_pos_body[:, 2].min() - self._foot_radius))

    @property
    def camera_fovy_deg(self) -> float:
        """Vertical field of view of camera ``down`` (deg)."""
        return float(self.model.cam_fovy[self._cam])

    @property
    def deck_acceleration_mps2(self) -> float:
        """Vertical acceleration of the sim deck body over the last physics substep (m/s^2).

        The velocity change the integrator applied, not ``qacc``: with the implicit
        integrator ``qacc`` omits the servo damping's implicit correction (docs/tuning.md).
        """
        return float((self._qvel[self._heave_dof] - self._deck_v_substep) / self._dt)

    @property
    def gear_clearance_m(self) -> float:
        """Lowest foot point above the deck surface (m), along the deck's normal; 0 or less in contact."""
        if self._tilt is None:
            lowest = min(p[2] for p in self._foot_xpos)
            return float(lowest - self._foot_radius - self._deck_xpos[2])
        s = self._deck_xpos.tolist()
        nx, ny, nz = self.deck_normal
        lowest = min((p[0] - s[0]) * nx + (p[1] - s[1]) * ny + (p[2] - s[2]) * nz for p in self._foot_xpos)
        return float(lowest - self._foot_radius)

    @property
    def rotor_heights_m(self) -> np.ndarray:
        """Per-rotor height above the surface straight below (mj_ray; inf if none) (4,)."""
        return np.array([z if z >= 0.0 else math.inf for z in self._heights])

    @property
    def ground_effect_factors(self) -> np.ndarray:
        """Per-rotor zeta applied in the physics (all 1 with ground effect off) (4,)."""
        return np.array(self._factors)

    @property
    def ground_effect_factor(self) -> float:
        """Mean zeta of the four rotors."""
        f = self._factors
        return (f[0] + f[1] + f[2] + f[3]) / 4.0

    @property
    def thrust_commands_n(self) -> np.ndarray:
        """Rotor thrust commands of the inner loop, out-of-ground-effect thrust (N) (4,)."""
        return self._thrust_cmd.copy()

    @property
    def thrusts_n(self) -> np.ndarray:
        """Rotor thrusts acting in the physics, command x zeta (N) (4,)."""
        return self.data.actuator_force[self._rotor_act].copy()

    @property
    def thrust_saturated(self) -> bool:
        """True when the last inner-loop command had to be clipped to [0, thrust_max]."""
        return self.inner_loop.saturated

    @property
    def heave_tracking_error_m(self) -> float:
        """Deck surface height minus the profile's, now (m)."""
        t = self.data.time
        ref_z = self._ref[1] if self._ref[0] == t else self.profile.position(t)
        return self.deck_height_m - ref_z

    @property
    def max_heave_tracking_error_m(self) -> float:
        """Largest |heave tracking error| at control instants since reset (m)."""
        return self._max_track_err

    @property
    def foot_deck_contacts(self) -> int:
        """Number of active foot-deck contacts."""
        d = self.data
        feet = self._feet_set
        deck = self._deck_geom
        return sum(
            1
            for g1, g2 in d.contact.geom[: d.ncon]
            if (g1 == deck and g2 in feet) or (g2 == deck and g1 in feet)
        )

    @property
    def outcome(self) -> str | None:
        """None while flying; "touchdown", "tipover" or "fault" once the run has ended."""
        return self._outcome

    @property
    def fault_reason(self) -> str | None:
        """Why the run ended with "fault" (None otherwise)."""
        return self._fault_reason

    @property
    def touchdown_speed_mps(self) -> float | None:
        """Vertical speed relative to the deck at first foot-deck contact (m/s, positive = closing)."""
        return self._touchdown_speed

    @property
    def touchdown_time_s(self) -> float | None:
        """Simulated time of the first foot-deck contact (s)."""
        return self._touchdown_time_s


class OracleView:
    """The truth an oracle controller may read, and nothing else (``mjland.control.baselines.oracle_mpc``).

    The landing builds one around its Scene for a baseline scheme, and
    ``mjland.control.baselines.make_baseline`` hands it to the oracle alone: no other
    controller is given one.
    """

    __slots__ = ("_scene", "_g")

    def __init__(self, scene: Any):
        self._scene = scene
        self._g = float(-scene.model.opt.gravity[2])

    @property
    def height_m(self) -> float:
        """h (m): ``Scene.height_m``."""
        return self._scene.height_m

    @property
    def ground_effect_factor(self) -> float:
        """zeta: ``Scene.ground_effect_factor`` (the rotors' mean)."""
        return self._scene.ground_effect_factor

    @property
    def deck_acceleration_mps2(self) -> float:
        """a_p (m/s^2): ``Scene.deck_acceleration_mps2``."""
        return self._scene.deck_acceleration_mps2

    @property
    def gravity_mps2(self) -> float:
        """g (m/s^2) of the model."""
        return self._g
