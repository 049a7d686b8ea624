"""``GroundEffect``: the rotors' rays to the surface below and, when on, each rotor's gain zeta(height).

Every substep casts a ray straight down (world -z) from each rotor site, excluding the
vehicle's own body, with ``mj_ray``'s answer; with ``[ground_effect]`` on it sets that
rotor's actuator gain to zeta(height) (times the rotor's thrust gain, for a varied
vehicle), so ``ctrl`` stays the out-of-ground-effect command and MuJoCo applies zeta x
ctrl. The rays run with it off too: the per-rotor heights are part of the truth.

Where the only things a ray can meet are a level plane and a box that cannot rotate (the
heaving deck of the paper's world), the ray over the box's top face is its height above
that face, written out (``LevelSurfaces``): the same arithmetic as MuJoCo's ray-box test,
so the same float, for a fraction of a call's cost; anywhere else (beyond the deck's edge,
under its top, any other model) the ray is ``mj_ray``'s.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from mjland.sim.ground_effect import make_factor_function
from mjland.sim.world.part import Part

_DOWN = np.array([0.0, 0.0, -1.0])


@dataclass(frozen=True)
class LevelSurfaces:
    """The one box that cannot rotate (its geom id, half sizes) and the one level plane (its geom id)."""

    box: int
    half_x: float
    half_y: float
    half_z: float
    plane: int

    @classmethod
    def of(cls, model: Any, data: Any, exclude_body: int) -> LevelSurfaces | None:
        """The model's surfaces below the rotors when they are exactly those two; None otherwise.

        Every geom outside ``exclude_body`` must be either the plane (static, world-aligned)
        or the box (world-aligned, on a body that only slides, so it stays so), both visible
        to ``mj_ray``; ``data`` must hold a forward pass (the geoms' orientations are read).
        """
        g = mujoco.mjtGeom
        planes, boxes = [], []
        for i in range(model.ngeom):
            body = int(model.geom_bodyid[i])
            if body == exclude_body:
                continue
            if not _visible_to_rays(model, i):
                return None
            if model.geom_type[i] == g.mjGEOM_PLANE and body == 0:
                planes.append(i)
            elif model.geom_type[i] == g.mjGEOM_BOX and _only_slides(model, body):
                boxes.append(i)
            else:
                return None
        if len(planes) != 1 or len(boxes) != 1:
            return None
        eye = np.eye(3).reshape(-1)
        if not all(np.array_equal(data.geom_xmat[i], eye) for i in (planes[0], boxes[0])):
            return None
        sx, sy, sz = (float(v) for v in model.geom_size[boxes[0]])
        return cls(boxes[0], sx, sy, sz, planes[0])


def _visible_to_rays(model: Any, i: int) -> bool:
    """``mj_ray`` skips a geom whose colour (its material's, if it has one) has alpha 0."""
    mat = int(model.geom_matid[i])
    alpha = model.mat_rgba[mat][3] if mat >= 0 else model.geom_rgba[i][3]
    return bool(alpha != 0)


def _only_slides(model: Any, body: int) -> bool:
    """The body and every ancestor move by slide joints only: its orientation never changes."""
    slide = mujoco.mjtJoint.mjJNT_SLIDE
    while body != 0:
        start, n = int(model.body_jntadr[body]), int(model.body_jntnum[body])
        if any(model.jnt_type[j] != slide for j in range(start, start + n)):
            return False
        body = int(model.body_parentid[body])
    return True


def rotor_rays(scene: Any) -> Callable[[Any, Any], list[float]]:
    """``rays(m, d) -> [4 distances]`` straight down from the rotor sites (-1: nothing below), as mj_ray's."""
    ray = mujoco.mj_ray
    quad = scene.vehicle_body
    down = _DOWN
    m, d = scene.model, scene.data
    p0, p1, p2, p3 = [d.site_xpos[sid] for sid in scene.rotor_sites]
    scratch = mujoco.MjData(m)  # the geoms' orientations, without touching the Scene's data
    mujoco.mj_kinematics(m, scratch)
    level = LevelSurfaces.of(m, scratch, quad)
    if level is None:
        def cast(m, d):
            return [
                ray(m, d, p0, down, None, 1, quad, None), ray(m, d, p1, down, None, 1, quad, None),
                ray(m, d, p2, down, None, 1, quad, None), ray(m, d, p3, down, None, 1, quad, None),
            ]

        return cast
    site_xpos, box_pos = d.site_xpos, d.geom_xpos[level.box]
    gz = float(scratch.geom_xpos[level.plane][2])  # static
    i0, i1, i2, i3 = scene.rotor_sites
    hx, hy, hz = level.half_x, level.half_y, level.half_z

    def cast_level(m, d):
        # Over the box: MuJoCo's top-face solution for a world-aligned box and a ray along -z,
        # (size_z - (z - box_z)) / -1, accepted within the face and nearer than the plane;
        # anything else is mj_ray's to answer. Written out per rotor: this runs every substep.
        s = site_xpos.tolist()
        bx, by, bz = box_pos.tolist()
        x, y, z = s[i0]
        h = (z - bz) - hz
        hit = abs(x - bx) <= hx and abs(y - by) <= hy and 0.0 <= h <= z - gz
        r0 = h if hit else ray(m, d, p0, down, None, 1, quad, None)
        x, y, z = s[i1]
        h = (z - bz) - hz
        hit = abs(x - bx) <= hx and abs(y - by) <= hy and 0.0 <= h <= z - gz
        r1 = h if hit else ray(m, d, p1, down, None, 1, quad, None)
        x, y, z = s[i2]
        h = (z - bz) - hz
        hit = abs(x - bx) <= hx and abs(y - by) <= hy and 0.0 <= h <= z - gz
        r2 = h if hit else ray(m, d, p2, down, None, 1, quad, None)
        x, y, z = s[i3]
        h = (z - bz) - hz
        hit = abs(x - bx) <= hx and abs(y - by) <= hy and 0.0 <= h <= z - gz
        r3 = h if hit else ray(m, d, p3, down, None, 1, quad, None)
        return [r0, r1, r2, r3]

    return cast_level


class GroundEffect(Part):
    """Rotor heights by ray each substep; zeta per rotor into the actuator gains when ``enabled``."""

    def __init__(self, config: Any, thrust_gains: tuple[float, ...] | None = None):
        """``config``: a ``[ground_effect]`` section; ``thrust_gains``: a varied vehicle's rotor gains."""
        self.enabled = bool(config.enabled)
        self.k_b = config.k_b
        self.max_factor = config.max_factor
        self.thrust_gains = None if thrust_gains is None else list(thrust_gains)
        self.heights = [-1.0] * 4  # the rays' distances (-1: nothing below); plain lists, cheap
        self.factors = [1.0] * 4

    def bind(self, scene: Any) -> None:
        """The rotors' gains and sites; the substep variant this configuration needs."""
        self._gain = scene.model.actuator_gainprm[:, 0]
        self._rotor_act = scene.rotor_actuators
        self.geometry = scene.geometry
        self.factor = make_factor_function(self.geometry, self.k_b, self.max_factor)
        self.substep = self._substep_for(scene)  # type: ignore[method-assign]  # one variant, picked once

    def reset(self, data: Any, t0_s: float) -> None:
        """The rotors' gains back to their thrust gains (1 nominal), zeta 1."""
        self._gain[self._rotor_act] = 1.0 if self.thrust_gains is None else self.thrust_gains
        self.factors = [1.0] * 4

    def _substep_for(self, scene: Any):
        cast = rotor_rays(scene)
        if not self.enabled:
            def rays(m, d):
                self.heights = cast(m, d)

            return rays
        factor = self.factor
        gain = scene.model.actuator_gainprm[:, 0]
        g0, g1, g2, g3 = scene.rotor_actuators  # one scalar write each: no list-to-array conversion
        k = self.thrust_gains
        if k is None:
            def zeta(m, d):
                self.heights = heights = cast(m, d)
                z0, z1, z2, z3 = heights  # -1: no surface below
                f0 = factor(z0) if z0 >= 0.0 else 1.0
                f1 = factor(z1) if z1 >= 0.0 else 1.0
                f2 = factor(z2) if z2 >= 0.0 else 1.0
                f3 = factor(z3) if z3 >= 0.0 else 1.0
                self.factors = [f0, f1, f2, f3]
                gain[g0] = f0
                gain[g1] = f1
                gain[g2] = f2
                gain[g3] = f3

            return zeta
        k0, k1, k2, k3 = k

        def zeta_scaled(m, d):
            self.heights = heights = cast(m, d)
            z0, z1, z2, z3 = heights
            f0 = factor(z0) if z0 >= 0.0 else 1.0
            f1 = factor(z1) if z1 >= 0.0 else 1.0
            f2 = factor(z2) if z2 >= 0.0 else 1.0
            f3 = factor(z3) if z3 >= 0.0 else 1.0
            self.factors = [f0, f1, f2, f3]
            gain[g0] = f0 * k0  # the varied rotors' gains
            gain[g1] = f1 * k1
            gain[g2] = f2 * k2
            gain[g3] = f3 * k3

        return zeta_scaled


__all__ = ["GroundEffect", "LevelSurfaces", "rotor_rays"]
