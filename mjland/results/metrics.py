"""Table I metrics of a finished landing (paper section IV), from its trajectory.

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
  the deck's normal and not tipping over on it.
- Relative to the deck (``DECK_CONTACT_KEYS``, from the Scene at first foot-deck contact;
  docs/at_sea.md): ``touchdown_speed_mps`` is the closing speed along the deck's normal (the
  vertical one on the default flat deck, where every figure equals what it was before);
  the deck's tilt, the vehicle's tilt to the deck, the lateral offset from the deck's centre
  and a tip-over prediction beside it.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, fields
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np

from mjland.control.theory import bound_against_noise
from mjland.interfaces import ControllerReport
from mjland.types import Outcome

if TYPE_CHECKING:
    from mjland.control.failsafe import FailsafeStats

#: The soft-landing limits, used everywhere "soft" is said (metrics, tables, sweeps, README).
SOFT_TOUCHDOWN_MPS = 0.1
REBOUND_LIMIT_M = 0.1
#: Deck-relative limits (docs/at_sea.md, both assumptions): on the deck, within the circle
#: inscribed in the 20 m x 20 m deck 2 m in from its edge (the vehicle has no position sensor:
#: a flow hold keeps velocity, not place); the vehicle may meet the deck tilted up to half the
#: static tip-over angle of its gear (45 deg: feet 0.1 m from the centre of mass, 0.1 m below it).
SOFT_OFFSET_M = 8.0
SOFT_TILT_TO_DECK_DEG = 22.5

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


def flow_snr_db(x_true: np.ndarray, x_est: np.ndarray) -> float | None:
    """Estimate quality as SNR: 20 log10(rms(x_true) / rms(x_est - x_true)).

    The definition the flow-estimate targets use (docs/architecture.md, "Performance targets").
    """
    if len(x_true) == 0:
        return None
    err = float(np.sqrt(np.mean((x_est - x_true) ** 2)))
    sig = float(np.sqrt(np.mean(x_true**2)))
    if err == 0.0:
        return math.inf
    return 20.0 * math.log10(sig / err) if sig > 0 else None


def terminal_index(gear_clearance_m: np.ndarray, clearance_m: float) -> int | None:
    """Index of the first step with gear clearance <= ``clearance_m``, else None."""
    hits = np.flatnonzero(gear_clearance_m <= clearance_m)
    return int(hits[0]) if hits.size else None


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


def _window(
    traj: Mapping[str, np.ndarray],
    k_end: int,
    *,
    x_ref: float,
    dt_s: float,
    events: dict | None,
) -> Window:
    """The ``WINDOW_KEYS`` over steps 0..k_end; the event keys None when ``events`` is None."""
    n = k_end + 1
    t = traj["t_s"][:n]
    last4 = t >= t[-1] - 4.0
    x_true = traj["x_true"][:n]
    x_meas = traj["x_measured"][:n]
    valid = traj["measurement_valid"][:n] > 0.5
    meas4 = x_meas[last4 & valid]
    ctrl_t = traj["controller_time_s"][:n]
    counts: dict[str, int | None] = {"adaptation_events": None, "control_events": None,
                                     "events_avoided": None, "invalid_steps_skipped": None}  # fmt: skip
    if events is not None:
        adapts = events["adapts"]
        adaptation_events = int(np.count_nonzero(events["adaptation_steps"] <= k_end))
        control_events = int(np.count_nonzero(events["control_steps"] <= k_end))
        potential = n * (2 if adapts else 1)
        fired = control_events + (adaptation_events if adapts else 0)
        counts = {
            "adaptation_events": adaptation_events,
            "control_events": control_events,
            "events_avoided": potential - fired,
            "invalid_steps_skipped": int(np.count_nonzero(events["skipped_steps"] <= k_end)),
        }
    return Window(
        iterations=n,
        control_effort=float(np.sum(np.abs(traj["u_mps2"][:n])) * dt_s),
        rmse_flow_last4s=float(np.sqrt(np.mean((x_true[last4] - x_ref) ** 2))),
        rmse_flow_measured_last4s=float(np.sqrt(np.mean((meas4 - x_ref) ** 2))) if meas4.size else None,
        compute_time_per_iteration_s=float(np.mean(ctrl_t)),
        controller_time_median_s=float(np.median(ctrl_t)),
        flow_estimate_rmse=float(np.sqrt(np.mean((x_meas - x_true) ** 2))),
        flow_estimate_snr_db=flow_snr_db(x_true, x_meas),
        invalid_measurements=int(n - np.count_nonzero(valid)),
        **counts,
    )


def compute_metrics(
    traj: Mapping[str, np.ndarray],
    *,
    scheme: str,
    sensor: str,
    seed: int,
    h0_m: float,
    v0_mps: float,
    x_ref: float,
    snr_db: float | None,
    dt_s: float,
    outcome: str,
    touchdown_speed_mps: float | None,
    report: ControllerReport | None,
    terminal_clearance_m: float,
    crash_speed_mps: float,
    wall_time_s: float,
    fault_reason: str | None = None,
    deck_contact: Mapping | None = None,
    invalid_frames: int | None = None,
    dropped_frames: int | None = None,
    failsafe: FailsafeStats | None = None,
    blind_at_end: tuple[bool, float] | None = None,
    recording_error: str | None = None,
    timing: tuple[str, float, str | None] | None = None,
) -> Metrics:
    """The landing's ``Metrics``: every key present, None where a value does not apply or is not known.

    ``report`` is the controller's own (``mjland.interfaces.ControllerReport``; None for a
    controller without one: the event keys and ``solver_faults`` are then None). Its step
    indices of the adaptation events, the control events and the steps skipped for an
    invalid measurement are counted per window; its ``extra`` keys (the schemes'
    ``theory_*`` report) are added, with Theorem 1's prediction bound set beside the
    measurement noise (RMS of measured minus true flow over the valid steps).
    ``deck_contact``: the Scene's deck-relative touchdown figures (``DECK_CONTACT_KEYS``),
    None without a touchdown. The sensor's ``invalid_frames`` and ``dropped_frames`` (None:
    no camera, no camera effects), the failsafe's counters (``failsafe``: its stats, counted
    in control steps of ``dt_s``), ``blind_at_end`` (the failsafe engaged and the sensor
    gap in s when the run ended; reported only for a touchdown) and ``recording_error``
    (why the recording was not written) are the episode's and the run folder's. ``timing``:
    the touchdown's timing as (its name, seconds held, the commit's reason or None); None: off.
    """
    if outcome not in OUTCOMES:
        raise ValueError(f"outcome: got {outcome!r}; allowed: {', '.join(OUTCOMES)}")
    outcome = landing_outcome(outcome, touchdown_speed_mps, crash_speed_mps)
    t = traj["t_s"]
    n = len(t)
    clearance = traj["gear_clearance_m"]
    k_term = terminal_index(clearance, terminal_clearance_m) if n else None
    events = None
    theory: Mapping = {}
    if report is not None:
        events = {
            "adapts": bool(report.adapts),
            "adaptation_steps": np.asarray(report.adaptation_steps, dtype=int),
            "control_steps": np.asarray(report.control_steps, dtype=int),
            "skipped_steps": np.asarray(report.skipped_steps, dtype=int),
        }
        theory = report.extra
    k_table = k_term if k_term is not None else n - 1
    table = _window(traj, k_table, x_ref=x_ref, dt_s=dt_s, events=events) if n else Window(iterations=0)
    whole = _window(traj, n - 1, x_ref=x_ref, dt_s=dt_s, events=events) if n else Window(iterations=0)
    after = None
    rebound = None
    if k_term is not None:
        after = float(np.max(clearance[k_term:]))
        rebound = max(after - float(clearance[k_term]), 0.0)
    rebounded = None if rebound is None else rebound > REBOUND_LIMIT_M
    deck = {k: (deck_contact or {}).get(k) for k in DECK_CONTACT_KEYS}  # (Metrics makes them JSON-safe)
    soft = is_soft({"outcome": outcome, "touchdown_speed_mps": touchdown_speed_mps, "rebounded": rebounded,
                    **deck})  # fmt: skip
    extra = dict(theory)
    if "theory_sigma" in theory:
        valid = traj["measurement_valid"] > 0.5
        err = traj["x_measured"][valid] - traj["x_true"][valid]
        noise = float(np.sqrt(np.mean(err**2))) if err.size else None
        extra.update(bound_against_noise(theory["theory_sigma"], theory["theory_beta"], noise))
    blind = blind_at_end if touchdown_speed_mps is not None else None
    return Metrics(
        scheme=scheme,
        sensor=sensor,
        seed=seed,
        h0_m=h0_m,
        v0_mps=v0_mps,
        x_ref=x_ref,
        snr_db=snr_db,
        sim_time_s=n * dt_s,
        outcome=outcome,
        touchdown_speed_mps=touchdown_speed_mps,
        terminal_time_s=float(t[k_term]) if k_term is not None else None,
        terminal_altitude_m=float(clearance[k_term]) if k_term is not None else None,
        terminal_velocity_mps=float(traj["hdot_rel_mps"][k_term]) if k_term is not None else None,
        wall_time_s=wall_time_s,
        table_window=TABLE_WINDOWS[0] if k_term is not None else TABLE_WINDOWS[1],
        table=table,
        max_clearance_after_terminal_m=after,
        rebound_m=rebound,
        rebounded=rebounded,
        fault_reason=fault_reason,
        to_touchdown=whole,
        terminal_height_m=float(traj["h_m"][k_term]) if k_term is not None else None,
        heave_tracking_error_max_m=float(np.max(np.abs(traj["heave_tracking_error_m"]))) if n else None,
        **deck,
        soft=soft,
        extra=extra,
        solver_faults=report.solver_faults if report is not None else None,
        invalid_frames=invalid_frames,
        dropped_frames=dropped_frames,
        failsafe_engagements=failsafe.engagements if failsafe is not None else None,
        failsafe_time_s=failsafe.engaged_steps * dt_s if failsafe is not None else None,
        longest_sensor_gap_s=failsafe.longest_gap_steps * dt_s if failsafe is not None else None,
        failsafe_engaged_at_touchdown=blind[0] if blind is not None else None,
        sensor_gap_at_touchdown_s=blind[1] if blind is not None else None,
        recording_error=recording_error,
        timing=timing[0] if timing is not None else None,
        timing_hold_s=timing[1] if timing is not None else None,
        timing_commit=timing[2] if timing is not None else None,
    )