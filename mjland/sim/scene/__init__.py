"""The simulated world: quadrotor over a heaving deck, with named getters for the truth.

Conventions and the world's model: docs/architecture.md, "Conventions" and "The world".

(Importing this module imports the ``mjland`` package first, which sets MUJOCO_GL.)

One ``Scene`` owns one MjModel/MjData. ``step(u)`` runs one control period:
the inner loop turns ``u`` into four rotor thrust commands (held over the
period), then MuJoCo runs the physics substeps; every substep is MuJoCo's own
split step, ``mj_step1`` (positions, velocities, sensors) -> the parts' substep
hooks -> ``mj_step2`` (actuation, acceleration, integration), which is exactly
where MuJoCo calls ``mjcb_control`` inside ``mj_step``, without a process-wide
callback. The ground-effect part casts ``mj_ray`` straight down (world -z) from each
rotor site, excluding the vehicle's own body, and sets that rotor's actuator gain to
zeta(height). So
``ctrl`` stays the out-of-ground-effect thrust command (limited to 0..13 N
like the motor) and the force MuJoCo applies is zeta x ctrl (the yaw reaction
torque scales alike). The deck's part moves the deck servo's set-point
along the heave profile (second-order hold within the period, with a
``m a + kv v`` force feedforward); the Scene's ``RunEnding`` records the first foot-deck
contact and the deck-relative figures at that substep.

Each piece of the world beside the bare vehicle and deck (the deck's motion, ground
effect, wind, rotor lag, a varied vehicle, the IMU, a user's own) is a world part
(``mjland.sim.world``): the Scene calls each at its hooks from per-hook lists built once.
The named getters of the truth (height, flow, deck, attitude, thrusts, ...) are the
reader object ``Scene.truth`` (``mjland.sim.truth``), offered as the Scene's own too;
loading the MJCF file in ``mjland.sim.model_file``.

Modules: ``physics`` (Scene: reset, the control step, the substep hooks), ``substeps`` (the
hooks of a substep chained into one callable), ``handover`` (what the vehicle keeps from its
settling hover into the landing), ``ending`` (how the run ends: the first foot-deck contact and
its figures, a tip-over, a physics fault), ``model_parts`` (what it reads from the model: named
parts, rotor geometry, vehicle numbers).
"""

from mjland.sim.model_file import SceneModelError, load_model, substeps_per_control
from mjland.sim.scene.model_parts import ROTOR_NAMES
from mjland.sim.scene.physics import Scene
from mjland.sim.truth import CAMERA_NAME

__all__ = ["CAMERA_NAME", "ROTOR_NAMES", "Scene", "SceneModelError", "load_model", "substeps_per_control"]
