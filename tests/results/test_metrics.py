"""Table I metrics on a crafted trajectory whose answers are known by hand."""

import numpy as np
import pytest
from tolerances import FORMULA

from mjland.interfaces import ControllerReport
from mjland.results.metrics import (
    METRIC_KEYS,
    REBOUND_LIMIT_M,
    SOFT_TOUCHDOWN_MPS,
    WINDOW_KEYS,
    Metrics,
    compute_metrics,
    flow_snr_db,
    is_soft,
    terminal_index,
)
from mjland.results.trajectory import COLUMNS, Trajectory

K_TERM = 495  # first step with clearance <= 0.05 in _traj


def _traj(n=1000, dt=0.01):
    t = np.arange(n) * dt
    tr = Trajectory(n)
    for k in range(n):
        tr.append({name: 0.0 for name in COLUMNS} | dict(
            t_s=t[k],
            x_true=-0.3 + (0.01 if k % 2 else -0.01),  # rms error to -0.3 is exactly 0.01
            x_measured=-0.3 + (0.02 if k % 2 else -0.02),  # rms error to -0.3 is 0.02
            h_m=5.0 - 0.004 * k,
            hdot_rel_mps=-0.4,
            # 0.059 at k=494, 0.049 at k=495, then falls to 0 and stays (the deck)
            gear_clearance_m=max(5.0 - 0.01 * k - 0.001, 0.0),
            u_mps2=-2.0 if k < 300 else 1.0,
            measurement_valid=1.0,
            controller_time_s=1e-4 if k <= K_TERM else 3e-4,
        ))
    return tr.as_dict()


def _metrics(traj, report="default", **kw):
    """``compute_metrics`` of ``traj``; ``kw`` may replace the controller report's fields."""
    fields = dict(
        adaptation_steps=np.arange(0, 1000, 2),  # 500 events, 248 of them at k <= 495
        control_steps=np.arange(0, 1000, 1)[np.arange(1000) % 10 != 9],  # 900 events, 446 at k <= 495
        adapts=True,
    )
    for name in ("adaptation_steps", "control_steps", "adapts", "skipped_steps", "extra"):
        if name in kw:
            fields[name] = kw.pop(name)
    args = dict(
        scheme="etac", sensor="synthetic", seed=0, h0_m=5.0, v0_mps=1.0, x_ref=-0.3, snr_db=35.0,
        dt_s=0.01, outcome="touchdown", touchdown_speed_mps=0.04,
        report=ControllerReport(**fields) if report == "default" else report,
        terminal_clearance_m=0.05, crash_speed_mps=0.5, wall_time_s=1.0,
    )
    args.update(kw)
    return compute_metrics(traj, **args)


def test_every_contract_key_is_present_and_table_one_ends_at_the_terminal_instant():
    m = _metrics(_traj())
    assert set(METRIC_KEYS) <= set(m)
    assert set(WINDOW_KEYS) == set(m["to_touchdown"])
    assert m["table_window"] == "start_to_terminal"
    assert m["iterations"] == K_TERM + 1  # the paper's: iterations = terminal time / dt
    assert m["terminal_time_s"] == pytest.approx(K_TERM * 0.01)
    assert m["terminal_altitude_m"] <= 0.05
    assert m["terminal_velocity_mps"] == -0.4
    assert m["rmse_flow_last4s"] == pytest.approx(0.01, rel=FORMULA)
    assert m["rmse_flow_measured_last4s"] == pytest.approx(0.02, rel=FORMULA)
    assert m["control_effort"] == pytest.approx((300 * 2.0 + (K_TERM + 1 - 300) * 1.0) * 0.01)
    assert m["adaptation_events"] == 248
    assert m["control_events"] == 496 - 49  # steps 9, 19, ..., 489 did not fire
    assert m["events_avoided"] == 2 * 496 - 248 - 447
    assert m["compute_time_per_iteration_s"] == pytest.approx(1e-4)
    assert m["sim_time_s"] == pytest.approx(10.0)  # the run's own length, not the window's


def test_to_touchdown_block_holds_the_same_set_to_the_end_of_the_run():
    w = _metrics(_traj())["to_touchdown"]
    assert w["iterations"] == 1000
    assert w["control_effort"] == pytest.approx((300 * 2.0 + 700 * 1.0) * 0.01)
    assert w["adaptation_events"] == 500 and w["control_events"] == 900
    assert w["events_avoided"] == 2000 - 500 - 900
    assert w["compute_time_per_iteration_s"] == pytest.approx((496 * 1e-4 + 504 * 3e-4) / 1000)


def test_scheme_without_adaptation_counts_control_events_only():
    m = _metrics(_traj(), adapts=False, adaptation_steps=[])
    assert m["events_avoided"] == 496 - 447
    assert m["to_touchdown"]["events_avoided"] == 1000 - 900


def test_no_terminal_instant_measures_the_whole_run_and_says_so():
    tr = _traj()
    tr["gear_clearance_m"][:] = 1.0
    m = _metrics(tr, outcome="timeout", touchdown_speed_mps=None)
    assert m["table_window"] == "whole_run"
    assert m["terminal_time_s"] is None and m["terminal_velocity_mps"] is None
    assert m["iterations"] == 1000 == m["to_touchdown"]["iterations"]
    assert m["rmse_flow_last4s"] == pytest.approx(0.01)
    assert m["rebound_m"] is None and m["rebounded"] is None and m["soft"] is False


def test_a_climb_after_the_terminal_instant_is_a_rebound_and_not_soft():
    tr = _traj()
    clearance = tr["gear_clearance_m"]
    climb = REBOUND_LIMIT_M + 0.05
    clearance[600:700] = clearance[K_TERM] + climb * np.sin(np.linspace(0, np.pi, 100))
    m = _metrics(tr)
    assert m["outcome"] == "touchdown" and m["touchdown_speed_mps"] <= SOFT_TOUCHDOWN_MPS
    assert m["max_clearance_after_terminal_m"] == pytest.approx(clearance[K_TERM] + climb, abs=1e-4)
    assert m["rebound_m"] == pytest.approx(climb, abs=1e-4)
    assert m["rebounded"] is True
    assert m["soft"] is False and not is_soft(m)
    # A smaller climb is not a rebound: the same landing is soft.
    clearance[600:700] = clearance[K_TERM] + 0.5 * REBOUND_LIMIT_M * np.sin(np.linspace(0, np.pi, 100))
    again = _metrics(tr)
    assert again["rebounded"] is False and again["soft"] is True


@pytest.mark.parametrize(("speed", "outcome", "soft"), [
    (0.04, "touchdown", True),
    (SOFT_TOUCHDOWN_MPS + 0.01, "touchdown", False),  # hard, not a crash
    (0.5, "touchdown", False),  # the crash limit itself is still a touchdown
    (0.51, "crash", False),
])
def test_touchdown_speed_names_crashes_and_soft_landings(speed, outcome, soft):
    m = _metrics(_traj(), touchdown_speed_mps=speed)
    assert m["outcome"] == outcome
    assert m["soft"] is soft


def test_fault_reason_reaches_the_metrics():
    m = _metrics(_traj(), outcome="fault", fault_reason="non-finite or unstable physics state")
    assert m["fault_reason"] == "non-finite or unstable physics state"
    assert m["soft"] is False


def test_invalid_measurements_leave_the_measured_rmse_and_are_counted():
    tr = _traj()
    tr["measurement_valid"][K_TERM - 50 : K_TERM + 1] = 0.0
    tr["x_measured"][K_TERM - 50 : K_TERM + 1] = 0.0  # a held value far from x_ref
    m = _metrics(tr, skipped_steps=np.arange(K_TERM - 50, K_TERM + 1))
    assert m["rmse_flow_measured_last4s"] == pytest.approx(0.02, rel=FORMULA)
    assert m["invalid_measurements"] == 51 == m["invalid_steps_skipped"]


def test_theory_report_is_set_beside_the_measured_noise():
    bound = (5e-8 / 0.09) ** 0.5
    theory = {"theory_sigma": 5e-8, "theory_beta": 0.09, "theory_prediction_error_bound": bound}
    m = _metrics(_traj(), extra=theory)
    assert m["theory_noise_rms"] == pytest.approx(0.01, rel=FORMULA)  # measured - true is +-0.01 in _traj
    assert m["theory_sigma_for_bound_at_noise"] == pytest.approx(0.09 * 0.01**2)
    assert m["theory_bound_over_noise"] == pytest.approx(theory["theory_prediction_error_bound"] / 0.01)


def test_bad_outcome_is_refused():
    with pytest.raises(ValueError, match="outcome"):
        _metrics(_traj(10), outcome="crashed")


def test_snr_definition():
    x = np.full(100, -0.3)
    err = np.where(np.arange(100) % 2, 0.003, -0.003)
    assert flow_snr_db(x, x + err) == pytest.approx(20 * np.log10(0.3 / 0.003))
    assert terminal_index(np.array([1.0, 0.5, 0.04, 0.01]), 0.05) == 2


def test_a_controller_without_a_report_gets_null_events_and_every_other_metric():
    m = _metrics(_traj(), report=None)
    for key in ("adaptation_events", "control_events", "events_avoided", "invalid_steps_skipped"):
        assert m[key] is None and m["to_touchdown"][key] is None
    assert m["iterations"] == K_TERM + 1 and m["rmse_flow_last4s"] == pytest.approx(0.01)
    assert not any(k.startswith("theory_") for k in m)


def test_the_timing_figures_are_written_only_with_the_timing_on_and_read_back():
    off = _metrics(_traj()).to_dict()
    assert not {"timing", "timing_hold_s", "timing_commit"} & set(off)
    on = _metrics(_traj(), timing=("quiescent", 12.5, "timeout"))
    d = on.to_dict()
    assert (d["timing"], d["timing_hold_s"], d["timing_commit"]) == ("quiescent", 12.5, "timeout")
    assert list(d)[: len(METRIC_KEYS)] == list(METRIC_KEYS)  # the contract's keys first, unchanged
    never = _metrics(_traj(), timing=("quiescent", 0.0, None)).to_dict()
    assert never["timing_commit"] is None and "timing_commit" in never  # on, but it never held
    assert Metrics.from_dict(d) == d and "timing" not in Metrics.from_dict(d).extra
