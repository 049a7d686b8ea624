"""The metrics.json contract: its keys in order, the Table I window, the typed ``Metrics``.

The definitions: ``mjland.results.metrics``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, fields
from functools import cached_property
from typing import Any

import numpy as np

from mjland.types import Outcome

#: The deck-relative touchdown keys (extra keys of metrics.json; None without a touchdown).
DECK_CONTACT_KEYS = (
    "touchdown_normal_speed_mps",
    "touchdown_vertical_speed_mps",
    "touchdown_lateral_speed_mps",
    "deck_tilt_at_contact_deg",
    "vehicle_tilt_to_deck_deg",
    "touchdown_offset_m",
    "tipped_on_deck",
)

#: Every key of the metrics.json contract, in order.
METRIC_KEYS = (
    "scheme",
    "sensor",
    "seed",
    "h0_m",
    "v0_mps",
    "x_ref",
    "snr_db",
    "iterations",
    "sim_time_s",
    "outcome",
    "touchdown_speed_mps",
    "terminal_time_s",
    "terminal_altitude_m",
    "terminal_velocity_mps",
    "rmse_flow_last4s",
    "control_effort",
    "adaptation_events",
    "control_events",
    "events_avoided",
    "compute_time_per_iteration_s",
    "flow_estimate_rmse",
    "wall_time_s",
    "table_window",
    "rmse_flow_measured_last4s",
    "invalid_steps_skipped",
    "max_clearance_after_terminal_m",
    "rebound_m",
    "rebounded",
    "soft",
    "fault_reason",
    "to_touchdown",
)

#: Keys that measure wall-clock time (at any depth of metrics.json): they differ between two
#: runs of the same config, every other value is bit-identical (tests/test_determinism.py).
TIMING_KEYS = ("wall_time_s", "compute_time_per_iteration_s", "controller_time_median_s")

#: Every outcome a landing can end with (``mjland.types.Outcome``).
OUTCOMES = tuple(Outcome)
TABLE_WINDOWS = ("start_to_terminal", "whole_run")


def _clean(v: Any) -> Any:
    """JSON-safe value: numpy -> python, non-finite -> None, dicts cleaned through."""
    if v is None:
        return None
    if isinstance(v, dict):
        return {k: _clean(x) for k, x in v.items()}
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    return v


@dataclass(frozen=True, kw_only=True)
class Window:
    """The metrics over steps 0..k of one window (``to_touchdown``; the top level holds Table I's).

    The event counts are None for a controller without a ``report()``; every other value
    but ``iterations`` is None for an empty window.
    """

    iterations: int
    control_effort: float | None = None
    rmse_flow_last4s: float | None = None
    rmse_flow_measured_last4s: float | None = None
    adaptation_events: int | None = None
    control_events: int | None = None
    events_avoided: int | None = None
    compute_time_per_iteration_s: float | None = None
    controller_time_median_s: float | None = None
    flow_estimate_rmse: float | None = None
    flow_estimate_snr_db: float | None = None
    invalid_measurements: int | None = None
    invalid_steps_skipped: int | None = None

    def __post_init__(self) -> None:
        for f in fields(self):  # JSON-safe values, however it was built
            object.__setattr__(self, f.name, _clean(getattr(self, f.name)))

    def to_dict(self) -> dict[str, Any]:
        """The metrics.json block, in ``WINDOW_KEYS`` order."""
        return {k: getattr(self, k) for k in WINDOW_KEYS}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Window:
        """The window of a metrics.json block (a key it lacks, from an older run, is None)."""
        values = {k: d.get(k) for k in WINDOW_KEYS if k != "iterations"}
        return cls(iterations=d.get("iterations") or 0, **values)


#: The keys computed per window: at the top level over the Table I window, again in ``to_touchdown``.
WINDOW_KEYS: tuple[str, ...] = tuple(f.name for f in fields(Window))


def _json(how: str, *, of: str | None = None, **kwargs: Any) -> Any:
    """A ``Metrics`` field that metrics.json writes its own way (``to_dict``).

    "flatten", "omit_none", or "omit_unless": written only when the field ``of`` is not None.
    """
    meta = {"json": how} if of is None else {"json": how, "of": of}
    return field(metadata=meta, **kwargs)


@dataclass(frozen=True, kw_only=True, eq=False)
class Metrics(Mapping[str, Any]):
    """A landing's metrics (module docstring), typed; as a read-only mapping, metrics.json's dict.

    Equal to a mapping with the same items (its ``to_dict()``, metrics.json read back);
    unhashable, like a dict.

    ``to_dict()`` is the one serialisation (metrics.json, the sweep's rows, the recording's
    summary): the contract's ``METRIC_KEYS`` first, in order, then the extra keys.
    ``table`` is the Table I window, written flat at the top level; ``extra`` holds the
    controller report's own keys (the schemes' ``theory_*``), and ``from_dict`` puts there
    any key it does not know. ``dropped_frames`` is written only when the camera's
    effects are on; ``timing`` (the touchdown's timing, ``guidance.timing``), ``timing_hold_s``
    and ``timing_commit`` only when the timing is on. Every value is JSON-safe (numpy to Python,
    non-finite to None).
    """

    scheme: str
    sensor: str
    seed: int
    h0_m: float
    v0_mps: float
    x_ref: float
    snr_db: float | None
    sim_time_s: float
    outcome: Outcome
    touchdown_speed_mps: float | None
    terminal_time_s: float | None
    terminal_altitude_m: float | None
    terminal_velocity_mps: float | None
    wall_time_s: float
    table_window: str
    table: Window = _json("flatten")
    max_clearance_after_terminal_m: float | None
    rebound_m: float | None
    rebounded: bool | None
    fault_reason: str | None
    to_touchdown: Window
    terminal_height_m: float | None
    heave_tracking_error_max_m: float | None
    # The gear's lowest point over the run below (negative) or above the deck's surface plane:
    # more than BESIDE_DECK_M below it, the vehicle flew off the deck and down beside it.
    lowest_gear_clearance_m: float | None = _json("omit_none", default=None)  # (absent from older files)
    touchdown_normal_speed_mps: float | None = None
    touchdown_vertical_speed_mps: float | None = None
    touchdown_lateral_speed_mps: float | None = None
    deck_tilt_at_contact_deg: float | None = None
    vehicle_tilt_to_deck_deg: float | None = None
    touchdown_offset_m: float | None = None
    tipped_on_deck: bool | None = None
    soft: bool
    extra: Mapping[str, Any] = _json("flatten", default_factory=dict)
    solver_faults: int | None = None
    invalid_frames: int | None = None
    dropped_frames: int | None = _json("omit_none", default=None)
    failsafe_engagements: int | None = None
    failsafe_time_s: float | None = None
    longest_sensor_gap_s: float | None = None
    failsafe_engaged_at_touchdown: bool | None = None
    sensor_gap_at_touchdown_s: float | None = None
    recording_error: str | None = None
    # The touchdown's timing (mjland.guidance.timing): its name when on, the time it held, why it
    # committed ("quiescent", "timeout", "lost"; None: it never held, or never committed).
    timing: str | None = _json("omit_none", default=None)
    timing_hold_s: float | None = _json("omit_unless", of="timing", default=None)
    timing_commit: str | None = _json("omit_unless", of="timing", default=None)

    def __post_init__(self) -> None:
        set_ = object.__setattr__  # (frozen: the values are made JSON-safe once, here)
        for f in fields(self):
            if f.name not in ("table", "to_touchdown", "extra"):
                set_(self, f.name, _clean(getattr(self, f.name)))
        set_(self, "outcome", Outcome(self.outcome))
        extra = _clean(dict(self.extra))
        clash = sorted(set(extra) & _KNOWN_KEYS)
        if clash:
            raise ValueError(f"Metrics.extra: {clash} are metrics of their own, not extra keys")
        set_(self, "extra", extra)

    def to_dict(self) -> dict[str, Any]:
        """The metrics.json dict (a new one: the caller may change it)."""
        flat: dict[str, Any] = {}
        for f in fields(self):
            v: Any = getattr(self, f.name)
            v = v.to_dict() if isinstance(v, Window) else v.value if isinstance(v, Outcome) else v
            how = f.metadata.get("json")
            if how == "flatten":
                flat.update(v)
            elif how == "omit_unless":
                if getattr(self, f.metadata["of"]) is not None:
                    flat[f.name] = v
            elif not (v is None and how == "omit_none"):
                flat[f.name] = v
        return {k: flat[k] for k in (*METRIC_KEYS, *(k for k in flat if k not in _CONTRACT))}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Metrics:
        """The metrics of a metrics.json dict (or a sweep row's metrics keys).

        The contract's keys must be there; a later key an older run lacks is None, a key
        this version does not know goes to ``extra``.
        """
        missing = [k for k in METRIC_KEYS if k not in d]
        if missing:
            raise KeyError(f"metrics: {missing} missing (not a metrics.json dict?)")
        kw: dict[str, Any] = {}
        for f in fields(cls):
            if f.name == "table":
                kw["table"] = Window.from_dict(d)
            elif f.name == "to_touchdown":
                kw["to_touchdown"] = Window.from_dict(d["to_touchdown"] or {})
            elif f.name == "extra":
                kw["extra"] = {k: v for k, v in d.items() if k not in _KNOWN_KEYS}
            else:
                kw[f.name] = d.get(f.name)
        return cls(**kw)

    @cached_property
    def _view(self) -> dict[str, Any]:
        return self.to_dict()

    def __getitem__(self, key: str) -> Any:
        v = self._view[key]
        return dict(v) if isinstance(v, dict) else v  # (a copy: the view stays as built)

    def __iter__(self) -> Iterator[str]:
        return iter(self._view)

    def __len__(self) -> int:
        return len(self._view)


_CONTRACT = frozenset(METRIC_KEYS)
#: Every key a ``Metrics`` writes but ``extra``'s: what ``from_dict`` does not put in ``extra``.
_KNOWN_KEYS = frozenset(
    {f.name for f in fields(Metrics) if f.metadata.get("json") != "flatten"} | set(WINDOW_KEYS)
)


__all__ = ["DECK_CONTACT_KEYS", "METRIC_KEYS", "OUTCOMES", "TABLE_WINDOWS", "TIMING_KEYS", "WINDOW_KEYS",
           "Metrics", "Window"]
