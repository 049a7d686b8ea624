"""What "soft" means: the touchdown limits, used everywhere it is said (metrics, tables, sweeps, README).

The definitions: ``mjland.results.metrics``.
"""

from __future__ import annotations

from collections.abc import Mapping

from mjland.types import Outcome

#: The soft-landing limits, used everywhere "soft" is said (metrics, tables, sweeps, README).
SOFT_TOUCHDOWN_MPS = 0.1
REBOUND_LIMIT_M = 0.1
#: Deck-relative limits (docs/at_sea.md, both assumptions): on the deck, within the circle
#: inscribed in the 20 m x 20 m deck 2 m in from its edge (the vehicle has no position sensor:
#: a flow hold keeps velocity, not place); the vehicle may meet the deck tilted up to half the
#: static tip-over angle of its gear (45 deg: feet 0.1 m from the centre of mass, 0.1 m below it).
SOFT_OFFSET_M = 8.0
SOFT_TILT_TO_DECK_DEG = 22.5
#: A gear this far below the deck's surface plane is beside the deck, not on it (the run ends
#: at the first foot-deck contact, the feet in the surface by a millimetre or so): off the deck.
BESIDE_DECK_M = 0.02


def landing_outcome(outcome: str, touchdown_speed_mps: float | None, crash_speed_mps: float) -> Outcome:
    """The simulator's end reason, with a touchdown faster than ``crash_speed_mps`` named ``crash``."""
    outcome = Outcome(outcome)
    fast = touchdown_speed_mps is not None and touchdown_speed_mps > crash_speed_mps
    return Outcome.CRASH if outcome == Outcome.TOUCHDOWN and fast else outcome


def is_soft(metrics: Mapping) -> bool:
    """A soft landing: touchdown at <= ``SOFT_TOUCHDOWN_MPS``, no rebound, and within the deck limits.

    The deck-relative keys are checked where present (results written before they existed
    keep their verdict): offset <= ``SOFT_OFFSET_M``, tilt to the deck <=
    ``SOFT_TILT_TO_DECK_DEG``, no tip-over on the deck.
    """
    speed = metrics.get("touchdown_speed_mps")
    if not (
        metrics.get("outcome") == Outcome.TOUCHDOWN
        and speed is not None
        and speed <= SOFT_TOUCHDOWN_MPS
        and metrics.get("rebounded") is False
    ):
        return False
    offset = metrics.get("touchdown_offset_m")
    tilt = metrics.get("vehicle_tilt_to_deck_deg")
    return (
        (offset is None or offset <= SOFT_OFFSET_M)
        and (tilt is None or tilt <= SOFT_TILT_TO_DECK_DEG)
        and metrics.get("tipped_on_deck") is not True
    )


__all__ = ["BESIDE_DECK_M", "REBOUND_LIMIT_M", "SOFT_OFFSET_M", "SOFT_TILT_TO_DECK_DEG", "SOFT_TOUCHDOWN_MPS",
           "is_soft", "landing_outcome"]
