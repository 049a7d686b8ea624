"""Table I metrics of a finished landing (paper section IV), from its trajectory.

Modules: ``record`` (the metrics.json contract and the typed ``Metrics``), ``soft`` (what a
soft landing is), ``compute`` (``compute_metrics`` and its figures).

``compute_metrics`` is the one builder: from the trajectory and what the episode and the
run folder know, it makes a ``Metrics`` (typed, frozen), whose ``to_dict()`` is metrics.json.

Definitions (docs/outputs.md, "metrics.json"):
- terminal instant: the first step where the gear clearance is <= ``terminal_clearance_m``
  (0.05 m, like the paper's terminal altitude); ``terminal_*`` are values there.
- One window for every Table I metric: from the start to the terminal instant, as in
  the paper (its iterations = terminal time / dt, so ``iterations`` = terminal index + 1).
  A run that never reaches the terminal instant is measured over the whole run
  (``table_window`` says which). The same set up to the end of the run (touchdown,
  or whatever ended it) is the ``to_touchdown`` block.
- ``rmse_flow_last4s``: true flow against ``x_ref`` over the last 4 s of the window;
  ``rmse_flow_measured_last4s``: the measured flow (valid measurements only) against ``x_ref``
  over the same steps.
- ``control_effort``: integral of |u| dt over the window.
- ``events_avoided``: potential events (one adaptation and one control event per iteration)
  minus the events that fired; a scheme without adaptation (ETC) counts control only.
- Outcomes: a touchdown faster than ``crash_speed_mps`` (relative to the deck) is ``crash``.
  After the terminal instant, ``max_clearance_after_terminal_m`` is the largest gear clearance
  and ``rebound_m`` how far it rose above the terminal clearance; ``rebounded`` flags a rebound
  above ``REBOUND_LIMIT_M``. ``soft``: a touchdown at <= ``SOFT_TOUCHDOWN_MPS`` with no rebound,
  within ``SOFT_OFFSET_M`` of the deck's centre, tilted at most ``SOFT_TILT_TO_DECK_DEG`` from
  the deck's normal and not tipping over on it. ``lowest_gear_clearance_m``: the gear's lowest
  point over the run from the deck's surface plane; more than ``BESIDE_DECK_M`` below it, the
  vehicle flew off the deck and down beside it (a sweep's failure reason "off the deck").
- Relative to the deck (``DECK_CONTACT_KEYS``, from the Scene at first foot-deck contact;
  docs/at_sea.md): ``touchdown_speed_mps`` is the closing speed along the deck's normal (the
  vertical one on the default flat deck, where every figure equals what it was before);
  the deck's tilt, the vehicle's tilt to the deck, the lateral offset from the deck's centre
  and a tip-over prediction beside it.
"""

from mjland.results.metrics.compute import compute_metrics, flow_snr_db, terminal_index
from mjland.results.metrics.record import (
    DECK_CONTACT_KEYS,
    METRIC_KEYS,
    OUTCOMES,
    TABLE_WINDOWS,
    TIMING_KEYS,
    WINDOW_KEYS,
    Metrics,
    Window,
)
from mjland.results.metrics.soft import (
    BESIDE_DECK_M,
    REBOUND_LIMIT_M,
    SOFT_OFFSET_M,
    SOFT_TILT_TO_DECK_DEG,
    SOFT_TOUCHDOWN_MPS,
    is_soft,
    landing_outcome,
)

__all__ = [
    "BESIDE_DECK_M",
    "DECK_CONTACT_KEYS",
    "METRIC_KEYS",
    "OUTCOMES",
    "REBOUND_LIMIT_M",
    "SOFT_OFFSET_M",
    "SOFT_TILT_TO_DECK_DEG",
    "SOFT_TOUCHDOWN_MPS",
    "TABLE_WINDOWS",
    "TIMING_KEYS",
    "WINDOW_KEYS",
    "Metrics",
    "Window",
    "compute_metrics",
    "flow_snr_db",
    "is_soft",
    "landing_outcome",
    "terminal_index",
]
