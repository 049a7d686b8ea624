"""The deck-relative guidance's section, ``[guidance]``: the position hold and the touchdown's timing.

How a section declares and checks its keys: ``mjland.config.sections``.
"""

from __future__ import annotations

from dataclasses import dataclass

from mjland.config.checks import ConfigError
from mjland.config.choices import TIMINGS
from mjland.config.keys import Choice, Flag, Int, Real, check_keys, key


@dataclass(frozen=True)
class GuidanceConfig:
    """The lateral position hold over the pad centre (mjland/guidance/lateral.py) and the touchdown's timing.

    The hold acts only on a marked deck (``platform.marking``) with the vision sensor: the pad's
    pose in the frames keeps the vehicle's position relative to the pad centre; without a
    known position, the inner loop's velocity-only hold flies as on an unmarked deck. The
    timing (mjland/guidance/timing.py) holds a height above the deck until the deck is predicted
    quiet over the descent; it needs the same pad (a rule between sections says so).
    """

    # Off by default: on the at-sea target's marked-deck draws the hold, losing the pad from view in
    # the wind's trim, landed fewer soft than the velocity hold alone (docs/guidance.md).
    position_hold: bool = key(False, Flag(), "hold the vehicle over the pad centre when the pad is seen")
    # The body-fixed camera looks downwind of a vehicle trimmed into the wind: aimed, the pad stays in view
    # (off until a campaign says it pays: docs/guidance.md).
    aim_camera: bool = key(
        False, Flag(), "hold upwind of the pad by h tan(trim), where the trimmed camera looks at it"
    )
    # Stiffer than the point-mass default: gusts near the deck must be caught within the slow final descent.
    omega_rad_s: float = key(1.5, Real(0.1, 5.0), "the position loop's natural frequency (rad/s)")
    damping_ratio: float = key(0.8, Real(0.2, 3.0), "the position loop's damping ratio")
    trim_time_s: float = key(2.0, Real(0.5, 60.0), "the wind trim integral's time constant (s)")
    tilt_far_deg: float = key(20.0, Real(0.5, 30.0), "the correction's tilt limit at 3 m and above (deg)")
    # Turbulence near the deck needs authority: a tighter limit lets a gust carry the vehicle off the pad.
    tilt_near_deg: float = key(15.0, Real(0.5, 30.0), "the correction's tilt limit at 0.5 m and below (deg)")
    # A pose costs about as much as the flow's own frame; the filter coasts between poses on the IMU.
    pad_frame_divisor: int = key(5, Int(1, 100), "the pad's pose is measured in every this many frames")
    # The translation of a small marker is good, its rotation not: it gives the position only.
    pad_min_side_px: float = key(
        10.0, Real(4.0, 100.0), "a marker of fewer pixels per side is not used for the pad's pose (px)"
    )
    # A pose's deck normal is used only from a marker this large.
    normal_min_side_px: float = key(
        18.0, Real(4.0, 200.0), "a pose's deck normal is fused only from a marker this large (px)"
    )
    position_sigma_per_m: float = key(
        0.03, Real(0.001, 1.0), "a pad position's sigma per metre of height (m/m; attitude error included)"
    )
    # The relative filter coasting on the IMU grows overconfident (its process noise does not cover the
    # attitude estimate's error): with the pad out of view longer, the position is unknown.
    pad_coast_max_s: float = key(
        1.5, Real(0.01, 600.0), "the longest the pad's position stays known with no pose fused (s)"
    )
    # Past this the position is unknown: the velocity-only hold takes over.
    position_sigma_max_m: float = key(
        0.5, Real(0.01, 10.0), "the horizontal position sigma past which the pad position is unknown (m)"
    )
    # Off by default: every result is reported with and without it (docs/guidance.md, "The timing layer").
    timing: str = key(
        "none",
        Choice(TIMINGS), "the touchdown's timing: none, or hold above the deck until it is predicted quiet"
    )
    # A few vehicle sizes above the deck: clear of its heave, the pad's medium marker in view.
    timing_hold_height_m: float = key(
        1.5, Real(0.3, 10.0), "the height above the deck the timing holds at until it commits (m)"
    )
    # The predictor needs 30 s of history; the hold's time comes on top of run.max_time_s (Episode.max_steps),
    # and a deck never quiet is landed on anyway after this.
    timing_max_wait_s: float = key(
        30.0, Real(1.0, 600.0), "the longest hold: the descent is committed after it (s; reason 'timeout')"
    )
    timing_margin_sigmas: float = key(
        2.0, Real(0.0, 5.0), "the forecast's sigmas kept from each deck limit by the quiescence rule"
    )

    def holds_position(self, lateral_hold: bool) -> bool:
        """The position hold flies (it needs the vehicle's lateral hold, ``vehicle.lateral_hold``)."""
        return self.position_hold and lateral_hold

    def reads_pad(self, lateral_hold: bool) -> bool:
        """Something reads the pad's pose: the position hold, or the touchdown's timing."""
        return self.holds_position(lateral_hold) or self.timing != "none"

    def __post_init__(self):
        check_keys(self, "guidance")
        if self.tilt_near_deg > self.tilt_far_deg:
            raise ConfigError(
                f"guidance.tilt_near_deg: must be <= guidance.tilt_far_deg ({self.tilt_far_deg}), "
                f"got {self.tilt_near_deg!r}"
            )


__all__ = ["GuidanceConfig"]
