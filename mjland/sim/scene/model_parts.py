"""What the Scene reads from its MJCF model: the named parts it needs and the vehicle's numbers.

``SceneModelParts``, a base of ``mjland.sim.scene.Scene``, looks up every body,
joint, site, geom, actuator and sensor by name (one line naming what a model lacks), and
derives the rotor geometry, the nominal vehicle parameters, the deck servo's feedforward
and the layout a recording draws.
"""

from __future__ import annotations

import mujoco
import numpy as np

from mjland.interfaces import SceneLayout
from mjland.sim.deck_contact import TipGeometry
from mjland.sim.ground_effect import RotorGeometry
from mjland.sim.model_file import SceneModelError
from mjland.sim.truth import KinematicTruth
from mjland.sim.vehicle import VehicleParams

ROTOR_NAMES = ("fl", "fr", "rl", "rr")


class SceneModelParts(KinematicTruth):
    """The model's named parts and derived numbers (a base of ``Scene``; its ``model`` is set first)."""

    vehicle_params: VehicleParams
    geometry: RotorGeometry

    def _ids(self, m: mujoco.MjModel) -> None:
        def need(kind, name):
            i = mujoco.mj_name2id(m, kind, name)
            if i < 0:
                raise SceneModelError(
                    f"scene.model_path: the model has no {kind.name[6:].lower()} named {name!r} "
                    "(mjland needs models/scene.xml's quadrotor and deck)"
                )
            return i

        ob = mujoco.mjtObj
        self.bind_truth(need)  # the bodies, joints, site, camera and IMU the truth getters read
        self._deck_geom = need(ob.mjOBJ_GEOM, "deck")
        self._rotor_sites = [need(ob.mjOBJ_SITE, f"rotor_{r}") for r in ROTOR_NAMES]
        self._rotor_act = [need(ob.mjOBJ_ACTUATOR, f"thrust_{r}") for r in ROTOR_NAMES]
        self._rotor_disc = need(ob.mjOBJ_GEOM, "rotor_disc_fl")
        self._feet = [need(ob.mjOBJ_GEOM, f"foot_{r}") for r in ROTOR_NAMES]
        self._feet_set = frozenset(self._feet)
        self._servo = need(ob.mjOBJ_ACTUATOR, "heave_servo")
        self._ff = need(ob.mjOBJ_ACTUATOR, "heave_ff")
        if np.linalg.norm(m.cam_pos[self._cam]) > 1e-9 or m.cam_bodyid[self._cam] != self._quad:
            raise SceneModelError("scene.model_path: camera 'down' must sit at the quad body origin")
        # Rest deck surface height (qpos = 0) and the deck's mass for the servo feedforward.
        d0 = mujoco.MjData(m)
        mujoco.mj_kinematics(m, d0)
        self.deck_rest_surface_z_m = float(d0.site_xpos[self._deck_site, 2])
        self._deck_mass = float(m.body_subtreemass[self._deck])
        self._servo_kv = float(-m.actuator_biasprm[self._servo, 2])
        # Feedforward mass: with the implicit(fast) integrator MuJoCo solves
        # (M + dt kv) dv = dt f, so the force that gives the profile's acceleration is
        # (m + dt kv) a_ref, not m a_ref (docs/tuning.md, "Inner loop and scene").
        implicit = m.opt.integrator in (
            mujoco.mjtIntegrator.mjINT_IMPLICIT, mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        )
        self._ff_mass = self._deck_mass + (m.opt.timestep * self._servo_kv if implicit else 0.0)
        self._foot_radius = float(m.geom_size[self._feet[0], 0])
        self._foot_pos_body = m.geom_pos[self._feet].copy()
        # For the tip-over prediction at first contact (mjland.sim.deck_contact).
        self._tip = TipGeometry.from_feet(self._foot_pos_body, self._foot_radius, m.body_ipos[self._quad][2])
        self._dt = float(m.opt.timestep)
        w = mujoco.mjtWarning
        self._warn_bad = [int(w.mjWARN_BADQPOS), int(w.mjWARN_BADQVEL), int(w.mjWARN_BADQACC)]

    def _rotor_geometry(self, m: mujoco.MjModel) -> RotorGeometry:
        xy = m.site_pos[self._rotor_sites][:, :2]
        return RotorGeometry(
            rotor_radius_m=float(m.geom_size[self._rotor_disc, 0]),
            adjacent_distance_m=float(np.linalg.norm(xy[0] - xy[1])),
            centre_distance_m=float(np.linalg.norm(xy[0])),
        )

    def _vehicle_params(self, m: mujoco.MjModel) -> VehicleParams:
        ix, iy, iz = m.body_inertia[self._quad]
        return VehicleParams(
            mass_kg=float(m.body_subtreemass[self._quad]),
            gravity_mps2=float(-m.opt.gravity[2]),
            inertia_kgm2=(float(ix), float(iy), float(iz)),
            rotor_xy_m=tuple((float(p[0]), float(p[1])) for p in m.site_pos[self._rotor_sites]),
            yaw_torque_per_n=tuple(float(m.actuator_gear[a, 5]) for a in self._rotor_act),
            thrust_max_n=float(m.actuator_ctrlrange[self._rotor_act[0], 1]),
        )

    @property
    def rotor_sites(self) -> tuple[int, ...]:
        """MuJoCo ids of the rotor sites (fl, fr, rl, rr)."""
        return tuple(self._rotor_sites)

    @property
    def deck_geom(self) -> int:
        """MuJoCo id of the deck's box geom."""
        return self._deck_geom

    @property
    def layout(self) -> SceneLayout:
        """What a recording draws of this model: rotor centres and radius, the deck box."""
        hx, hy, hz = self.model.geom_size[self._deck_geom]
        return SceneLayout(
            rotor_xy_m=self.vehicle_params.rotor_xy_m,
            rotor_radius_m=self.geometry.rotor_radius_m,
            deck_half_extents_m=(float(hx), float(hy), float(hz)),
        )
