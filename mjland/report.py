"""Short human-readable tables of landing results."""

from __future__ import annotations

_ROWS = (
    ("outcome", "outcome", "{}"),
    ("touchdown speed (m/s)", "touchdown_speed_mps", "{:.3f}"),
    ("iterations", "iterations", "{}"),
    ("terminal time (s)", "terminal_time_s", "{:.2f}"),
    ("terminal velocity (m/s)", "terminal_velocity_mps", "{:.4f}"),
    ("RMSE flow, last 4 s (1/s)", "rmse_flow_last4s", "{:.4f}"),
    ("control effort (m/s)", "control_effort", "{:.2f}"),
    ("adaptation events", "adaptation_events", "{}"),
    ("control events", "control_events", "{}"),
    ("events avoided", "events_avoided", "{}"),
    ("controller time / iter (ms)", "compute_time_per_iteration_s", "ms"),
    ("flow estimate RMSE (1/s)", "flow_estimate_rmse", "{:.4f}"),
    ("wall time (s)", "wall_time_s", "{:.2f}"),
)


def _fmt(value, spec: str) -> str:
    if value is None:
        return "-"
    if spec == "ms":
        return f"{value * 1e3:.3f}"
    return spec.format(value)


def landing_table(metrics: dict) -> str:
    """A two-column text table of the headline metrics of one landing."""
    m = metrics
    head = f"{m['scheme'].upper()} / {m['sensor']}: h0 {m['h0_m']} m, v0 {m['v0_mps']} m/s"
    width = max(len(label) for label, _, _ in _ROWS)
    lines = [head, "-" * len(head)]
    lines += [f"{label:<{width}}  {_fmt(metrics.get(key), spec)}" for label, key, spec in _ROWS]
    return "\n".join(lines)


def print_landing_table(metrics: dict) -> None:
    """Print ``landing_table`` to stdout."""
    print(landing_table(metrics))
