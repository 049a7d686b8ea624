"""Table I metrics on a crafted trajectory whose answers are known by hand."""

import numpy as np
import pytest

from mjland.metrics import METRIC_KEYS, compute_metrics, flow_snr_db, terminal_index
from mjland.trajectory import COLUMNS, Trajectory


def _traj(n=1000, dt=0.01):
    t = np.arange(n) * dt
    tr = Trajectory(n)
    for k in range(n):
        tr.append({name: 0.0 for name in COLUMNS} | dict(
            t_s=t[k],
            x_true=-0.3 + (0.01 if k % 2 else -0.01),  # rms error to -0.3 is exactly 0.01
            x_measured=-0.3,
            h_m=5.0 - 0.004 * k,
            hdot_rel_mps=-0.4,
            gear_clearance_m=5.0 - 0.01 * k - 0.001,  # 0.059 at k=494, 0.049 at k=495
            u_mps2=-2.0 if k < n // 2 else 1.0,
            measurement_valid=1.0,
            controller_time_s=1e-4,
        ))
    return tr.as_dict()


def _metrics(traj, **kw):
    args = dict(
        scheme="etac", sensor="synthetic", seed=0, h0_m=5.0, v0_mps=1.0, x_ref=-0.3, snr_db=35.0,
        dt_s=0.01, outcome="touchdown", touchdown_speed_mps=0.04, adaptation_events=400,
        control_events=700, adapts=True, terminal_clearance_m=0.05, wall_time_s=1.0,
    )
    args.update(kw)
    return compute_metrics(traj, **args)


def test_every_contract_key_is_present_and_values_match_hand_computation():
    m = _metrics(_traj())
    assert set(METRIC_KEYS) <= set(m)
    k_term = 495  # first step with clearance <= 0.05
    assert m["terminal_time_s"] == pytest.approx(k_term * 0.01)
    assert m["terminal_altitude_m"] <= 0.05
    assert m["terminal_velocity_mps"] == -0.4
    assert m["rmse_flow_last4s"] == pytest.approx(0.01, rel=1e-9)
    assert m["control_effort"] == pytest.approx((500 * 2.0 + 500 * 1.0) * 0.01)
    assert m["events_avoided"] == 2 * 1000 - 400 - 700
    assert m["compute_time_per_iteration_s"] == pytest.approx(1e-4)
    assert m["flow_estimate_rmse"] == pytest.approx(0.01)


def test_scheme_without_adaptation_counts_control_events_only():
    m = _metrics(_traj(), adapts=False, adaptation_events=0)
    assert m["events_avoided"] == 1000 - 700


def test_no_terminal_instant_gives_nulls():
    tr = _traj()
    tr["gear_clearance_m"][:] = 1.0
    m = _metrics(tr, outcome="timeout", touchdown_speed_mps=None)
    assert m["terminal_time_s"] is None and m["terminal_velocity_mps"] is None
    assert m["rmse_flow_last4s"] == pytest.approx(0.01)


def test_bad_outcome_is_refused():
    with pytest.raises(ValueError, match="outcome"):
        _metrics(_traj(10), outcome="crashed")


def test_snr_definition():
    x = np.full(100, -0.3)
    err = np.where(np.arange(100) % 2, 0.003, -0.003)
    assert flow_snr_db(x, x + err) == pytest.approx(20 * np.log10(0.3 / 0.003))
    assert terminal_index(np.array([1.0, 0.5, 0.04, 0.01]), 0.05) == 2
