"""``SceneTruth``: the truth only the stepping Scene knows (ground effect, thrusts, the end of the run)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mjland.sim.truth.kinematic import KinematicTruth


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
