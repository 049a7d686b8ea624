"""The lateral position hold over the pad centre, wired: pad observations -> tilt set-points; pure numpy.

Each control step the vision sensor publishes a ``PadObservation`` (``mjland.types``): the
specific force and, on a frame with the pad, the pad's pose, in world axes by the
attitude estimate. ``LateralGuidance.observe`` runs a ``RelativeFilter`` on it (predict on
every specific force, update on every pose: its position in world axes, whose sigma grows
with the height, and its deck normal only from a marker large enough for the pose's
rotation to be good) and publishes a ``DeckRelative``: the
vehicle's position and velocity relative to the pad centre, their sigma, the deck's
heave, roll and pitch, and ``valid``: a pose has been fused and the horizontal position
sigma is within ``position_sigma_max_m``, and a pose was fused within ``coast_max_s``. Out of
view the filter coasts on the IMU and its sigma grows; past either limit the position is
unknown (the sigma alone lets it coast too long: its process noise does not cover the
attitude estimate's error, docs/guidance.md).

``command`` turns a known position into a ``LateralCommand`` through ``PositionHold``
(the inner loop flies its tilts instead of the ventral-flow hold, and takes its trim
into that hold's integral); None when the position is unknown: the inner loop's
velocity-only hold flies as on an unmarked deck; always None when built with
``hold_position=False`` (the estimate only, for the touchdown's timing,
``mjland.guidance.timing``). It never reads the simulator: only what ``observe`` was given.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mjland.guidance.position_hold import PositionHold, PositionHoldParams
from mjland.guidance.relative_filter import RelativeFilter, RelativeFilterParams
from mjland.types import LateralCommand, PadObservation


@dataclass(frozen=True)
class DeckRelative:
    """The vehicle relative to the pad centre (world axes, m, m/s, rad), from the relative filter.

    ``position_m``: the camera from the pad centre now; ``velocity_mps``: relative to the
    pad; ``sigma_m``: the larger horizontal position sigma; ``valid``: the position is
    known (a pose fused, ``sigma_m`` within the limit); ``heave_m``, ``roll_rad``,
    ``pitch_rad``: the deck's motion estimates; ``pad_seen``: this step fused a pose.
    """

    position_m: np.ndarray
    velocity_mps: np.ndarray
    sigma_m: float
    valid: bool
    heave_m: float
    roll_rad: float
    pitch_rad: float
    pad_seen: bool


@dataclass(frozen=True)
class LateralGuidanceParams:
    """The hold's and the filter's; the sigma past which the position is unknown (m); the poses' noise."""

    hold: PositionHoldParams = PositionHoldParams()
    filter: RelativeFilterParams = RelativeFilterParams()
    position_sigma_max_m: float = 0.5
    position_sigma_per_m: float = 0.03  # the attitude estimate's error moves a world position too
    position_sigma_min_m: float = 0.01
    normal_min_side_px: float = 18.0
    coast_max_s: float = 1.5  # the longest the position stays known with no pose fused (inf: the sigma alone)

    def __post_init__(self):
        names = ("position_sigma_max_m", "position_sigma_per_m", "position_sigma_min_m", "normal_min_side_px")
        for name in names:
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"LateralGuidanceParams.{name}: must be a number > 0, got {v!r}")
        c = self.coast_max_s
        if not (isinstance(c, (int, float)) and c > 0):  # (NaN > 0 is False)
            raise ValueError(f"LateralGuidanceParams.coast_max_s: must be > 0 (inf: no limit), got {c!r}")


class LateralGuidance:
    """``observe(PadObservation)`` each step -> ``DeckRelative``; ``command()`` -> ``LateralCommand``|None."""

    def __init__(self, params: LateralGuidanceParams | None = None, dt_s: float = 0.01, *,
                 hold_position: bool = True):
        """``hold_position`` False: the estimate alone (for the timing layer); ``command()`` then None."""
        self.params = params or LateralGuidanceParams()
        self.dt_s = float(dt_s)
        self.hold_position = bool(hold_position)
        self.filter = RelativeFilter(self.params.filter, self.dt_s)
        self.hold = PositionHold(self.params.hold)
        self.reset()

    def reset(self, trim_rad: tuple[float, float] = (0.0, 0.0)) -> None:
        """A new landing: the filter at its prior, the hold at the inner loop's trim ``(roll, pitch)``."""
        self.filter.reset()
        self.hold.reset(trim_rad)
        self._fused = False
        self._since_pose = 0  # steps since a pose was fused
        self.last: DeckRelative | None = None
        self.steps = 0  # steps observed
        self.known_steps = 0  # steps with the position known
        self.commanded_steps = 0  # steps the hold flew

    def observe(self, obs: PadObservation | None) -> DeckRelative:
        """One control step: predict on the specific force, fuse the pose if any; the estimate now."""
        f = self.filter
        if obs is not None and obs.specific_force_world is not None:
            f.predict(obs.specific_force_world)
        else:  # no IMU sample: coast on the state's own velocity, its uncertainty growing
            f.predict(np.array([0.0, 0.0, f.params.gravity_mps2]) + f.state[6:9])
        seen = False
        if obs is not None and obs.position_world is not None:
            p = self.params
            pw = np.asarray(obs.position_world, dtype=float)
            sigma_p = max(p.position_sigma_min_m, p.position_sigma_per_m * abs(float(pw[2])))
            big = obs.side_px is not None and obs.side_px >= p.normal_min_side_px
            normal = obs.normal_world if big else None
            seen = f.update(None, normal, sigma_p, position_world=pw)
            self._fused = self._fused or seen
        self._since_pose = 0 if seen else self._since_pose + 1
        sig = f.position_sigma_m
        sigma = float(max(sig[0], sig[1]))
        valid = self._fused and sigma <= self.params.position_sigma_max_m
        if valid and self._since_pose * self.dt_s > self.params.coast_max_s:
            valid = False
        heave, _, roll, _, pitch, _ = f.deck
        rel = DeckRelative(f.position_m, f.velocity_mps, sigma, valid, heave, roll, pitch, seen)
        self.last = rel
        self.steps += 1
        self.known_steps += int(valid)
        return rel

    def command(self) -> LateralCommand | None:
        """Tilts over the pad centre from the last ``observe``; None when the position is unknown."""
        rel = self.last
        if rel is None or not rel.valid or not self.hold_position:
            return None
        p, v = rel.position_m, rel.velocity_mps
        out = self.hold.command(p[:2], v[:2], float(p[2]), self.dt_s)
        if out is None:
            return None
        self.commanded_steps += 1
        roll, pitch = out
        trim_roll, trim_pitch = self.hold.trim_rad
        return LateralCommand(roll, pitch, trim_roll, trim_pitch)


__all__ = ["DeckRelative", "LateralGuidance", "LateralGuidanceParams"]
