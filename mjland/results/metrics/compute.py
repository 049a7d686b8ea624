"""``compute_metrics``, the one builder of a landing's ``Metrics``, and the figures it is built from.

The definitions: ``mjland.results.metrics``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from mjland.control.theory import bound_against_noise
from mjland.interfaces import ControllerReport
from mjland.results.metrics.record import DECK_CONTACT_KEYS, OUTCOMES, TABLE_WINDOWS, Metrics, Window
from mjland.results.metrics.soft import REBOUND_LIMIT_M, is_soft, landing_outcome

if TYPE_CHECKING:
    from mjland.control.failsafe import FailsafeStats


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
        lowest_gear_clearance_m=float(np.min(clearance)) if n else None,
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


__all__ = ["compute_metrics", "flow_snr_db", "terminal_index"]
