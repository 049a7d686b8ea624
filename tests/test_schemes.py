"""ETAC, TTAC, ETC on the pure-numpy 1-D plant of paper eq. (1), and the scheme mechanics."""

import json
import math

import numpy as np
import pytest
from plant1d import Plant1D, fitted_model, fly

import mjland  # noqa: F401  (sets MUJOCO_GL before anything imports mujoco)
from mjland.config import Config
from mjland.control.schemes import Scheme, StepInfo, make_controller

X_REF = -0.3
MAX_TIME_S = 30.0  # the paper's landings take 17 s from 5 m; ETC that hovers runs out


def config_for(scheme, **sections):
    return Config().with_overrides({"run": {"scheme": scheme, "x_ref": X_REF}, **sections})


@pytest.fixture(scope="module")
def model():
    """EDMD model {x, x^2, 1} from 1-D plant data: still deck, no ground effect (paper sec. IV)."""
    return fitted_model("affine")


@pytest.fixture(scope="module")
def landings(model):
    """One landing per scheme from the paper's start (5 m, +1 m/s, 35 dB, heaving deck)."""
    out = {}
    for scheme in ("etac", "ttac", "etc"):
        controller = make_controller(config_for(scheme), model)
        out[scheme] = (controller, fly(controller, Plant1D(seed=0), max_time_s=MAX_TIME_S))
    return out


def test_etac_lands_tracking_the_reference_down_to_5_cm(landings):
    _, etac = landings["etac"]
    assert etac.reached and etac.h_m[-1] <= 0.06  # terminal clearance 0.05 m, one step of slack
    # Paper Table I: RMSE 0.011 over the last 4 s; 0.05 1/s is 1/6 of |x_ref| and 10x the
    # 35 dB noise (0.0053): a hovering vehicle (x ~ 0) scores 0.3.
    assert etac.rmse_last_s(X_REF) < 0.05
    # Soft: |h dot| at the 5 cm mark is |x| h ~ 0.3 * 0.05 (paper: -0.01 m/s).
    assert abs(etac.x_true[-1] * etac.h_m[-1]) < 0.05


def test_etc_without_adaptation_degrades_near_the_ground(landings):
    _, etac = landings["etac"]
    _, etc = landings["etc"]
    # Without adaptation the ground-effect thrust has no model: ETC stalls above the deck.
    assert not etc.reached
    assert etc.h_m[-400:].min() > 0.08
    assert etc.rmse_last_s(X_REF) > 4 * etac.rmse_last_s(X_REF)


def test_etac_uses_fewer_events_than_ttac(landings):
    etac, _ = landings["etac"]
    ttac, ttac_run = landings["ttac"]
    assert ttac_run.reached
    # TTAC adapts at every step that has a previous one, and solves at every step.
    assert ttac.stats.adaptation_events == ttac.stats.iterations - 1
    assert ttac.stats.control_events == ttac.stats.iterations
    assert etac.stats.adaptation_events < 0.8 * ttac.stats.adaptation_events
    assert etac.stats.control_events < 0.9 * ttac.stats.control_events
    assert etac.stats.events_avoided > 0.3 * etac.stats.iterations


def test_stats_and_step_info_are_consistent(landings):
    for name, (controller, run) in landings.items():
        stats = controller.stats
        assert stats.iterations == len(run.t_s) == len(stats.step_time_ns)
        assert min(stats.step_time_ns) > 0
        assert stats.compute_time_s_total == pytest.approx(sum(stats.step_time_ns) * 1e-9)
        assert len(stats.control_steps) == stats.control_events
        assert len(stats.adaptation_steps) == stats.adaptation_events
        assert stats.adaptations_applied <= stats.adaptation_events
        info = controller.last
        assert isinstance(info, StepInfo)
        with pytest.raises(AttributeError):
            info.adapted = True  # frozen
        if name == "etc":
            assert stats.adaptation_events == 0
            assert controller.adaptation is None


def test_theory_report_is_flat_json_and_states_the_bounds(landings):
    controller, _ = landings["etac"]
    rep = controller.theory_report()
    json.dumps(rep, allow_nan=False)
    assert all(not isinstance(v, (dict, list)) for v in rep.values())
    sigma, beta, gamma, alpha, q = 5e-8, 0.09, 1e-4, 0.09, 100.0
    assert rep["theory_prediction_error_bound"] == pytest.approx(math.sqrt(sigma / beta))
    assert rep["theory_tracking_error_bound"] == pytest.approx(
        math.sqrt(sigma / beta) + math.sqrt(gamma / (alpha * q))
    )
    assert rep["theory_min_control_inter_event_steps"] >= 1  # Zeno-free
    assert rep["theory_min_adaptation_inter_event_steps"] >= 1
    assert rep["theory_prediction_error_rms"] > 0
    assert 0.0 <= rep["theory_tracking_error_within_bound_fraction"] <= 1.0


def test_step_order_adaptation_reaches_the_mpc_before_the_control_trigger(model):
    controller = make_controller(config_for("ttac"), model)
    controller.reset()
    xs = [0.2, 0.1, 0.05, -0.02, -0.1, -0.15]
    for x in xs:
        controller.step(x)
    assert controller.last.adapted and controller.last.solved
    np.testing.assert_array_equal(controller.mpc.A, controller.A)
    np.testing.assert_array_equal(controller.A, controller.adaptation.A)
    np.testing.assert_array_equal(controller.control_trigger._A, controller.A)
    assert not np.array_equal(controller.A, model.A)  # it did adapt
    # e_k is the current model's error on the previous step: x_k - xhat_k.
    info = controller.last
    assert info.prediction_error == pytest.approx(xs[-1] - info.x_predicted)
    assert info.tracking_error == pytest.approx(xs[-1] - X_REF)


def test_first_step_has_no_prediction_and_runs_are_deterministic(model):
    rng = np.random.default_rng(7)
    xs = 0.2 + 0.02 * rng.standard_normal(60) - np.linspace(0.0, 0.5, 60)

    def run(controller):
        us = [controller.step(x) for x in xs]
        return us, controller.stats.adaptation_events, controller.stats.control_events

    first, second = make_controller(config_for("etac"), model), make_controller(config_for("etac"), model)
    fresh_a, fresh_b = run(first), run(second)
    assert fresh_a == fresh_b  # a new controller per landing: exactly repeatable
    first.reset()
    again = run(first)
    # A reset sets OSQP up afresh: the same bits as a new controller (re-sending the
    # data into the old solver left its rescaled copies 1e-14 off).
    assert again == fresh_a
    first.reset()
    first.step(xs[0])
    assert math.isnan(first.last.x_predicted) and math.isnan(first.last.prediction_error)
    assert first.last.solved and first.stats.iterations == 1


def test_solver_fault_falls_back_to_the_stored_sequence_then_hover(model, monkeypatch):
    controller = make_controller(config_for("etc", mpc={"horizon": 4}), model)
    controller.reset()
    u0 = controller.step(-0.1)
    stored = controller.control_trigger._stored.copy()
    assert u0 == stored[0]

    def failing_solve():
        return 7, "maximum iterations reached", 400, None, None

    monkeypatch.setattr(controller.mpc._osqp, "solve", failing_solve)
    got = []
    for _ in range(5):
        got.append(controller.step(0.4))  # far from x_ref: the trigger fires every step
        assert controller.last.fault and not controller.last.solved
    assert got[:3] == stored[1:].tolist()  # the rest of U*(. | k_ev), in order
    assert got[3:] == [0.0, 0.0]  # then hover
    assert controller.stats.solver_faults == 5
    assert controller.stats.hover_fallbacks == 2
    assert controller.stats.fault_statuses == {"maximum iterations reached": 5}


def test_starved_solver_is_counted_not_raised(model):
    controller = make_controller(config_for("etac", mpc={"osqp_max_iter": 1}), model)
    controller.reset()
    us = [controller.step(x) for x in (0.3, 0.25, 0.2)]
    assert us == [0.0, 0.0, 0.0]
    assert controller.stats.solver_faults == controller.stats.control_events == 3


def test_invalid_measurement_skips_adaptation_without_poisoning_the_window(model):
    controller = make_controller(config_for("ttac"), model)
    controller.reset()
    for x in (0.2, 0.15, 0.1):
        controller.step(x)
    applied_before = controller.stats.adaptations_applied
    controller.step(math.nan)
    info = controller.last
    assert info.fault and not info.adapted and math.isnan(info.prediction_error)
    controller.step(0.05)  # no previous valid sample: no prediction error yet
    assert math.isnan(controller.last.prediction_error)
    controller.step(0.0)
    assert controller.last.adapted and controller.last.solved
    assert controller.stats.adaptations_applied == applied_before + 1


def test_resolve_on_adaptation_option(model):
    controller = make_controller(config_for("etac", triggers={"resolve_on_adaptation": True}), model)
    controller.reset()
    rng = np.random.default_rng(1)
    for x in -0.3 + 0.01 * rng.standard_normal(200):
        controller.step(x)
        if controller.last.adapted:
            assert controller.last.solved


def test_make_controller_builds_each_scheme(model):
    for scheme in ("etac", "ttac", "etc"):
        controller = make_controller(config_for(scheme), model)
        assert isinstance(controller, Scheme) and controller.name == scheme
        assert (controller.adaptation is None) == (scheme == "etc")
        assert (controller.adaptation_trigger is None) == (scheme != "etac")
        assert controller.mpc.horizon == Config().mpc.horizon
        assert controller.mpc.constant_index == 2  # the affine dictionary's 1


def test_flow_integral_schedule_scales_b_by_the_height_ratio(model):
    """B_k = B_offline exp(-sum x dt): after n steps at constant x, h_k/h_0 = exp(n x dt)."""
    cfg = config_for("etac", koopman={"b_schedule": "flow_integral", "structure": "constant"})
    ctl = make_controller(cfg, model)
    dt = cfg.scene.control_dt_s
    for _ in range(200):
        ctl.step(-0.3)
    expected = np.asarray(model.B) * math.exp(0.3 * 200 * dt)
    np.testing.assert_allclose(ctl.B, expected, rtol=1e-12)
    np.testing.assert_allclose(ctl.mpc.B, expected, rtol=1e-12)
    ctl.step(float("nan"))  # an invalid measurement leaves the integral alone
    np.testing.assert_allclose(ctl.B, expected, rtol=1e-12)
    ctl.reset()
    np.testing.assert_array_equal(ctl.B, np.asarray(model.B))


def test_flow_integral_schedule_needs_the_constant_structure():
    from mjland.config import ConfigError

    with pytest.raises(ConfigError, match="b_schedule"):
        Config().with_overrides({"koopman": {"b_schedule": "flow_integral"}})


@pytest.mark.parametrize("structure", ["constant_scaled", "constant_trend"])
def test_scaled_constant_follows_the_flow_integral(model, structure):
    """With koopman.structure 'constant_scaled'/'constant_trend' the constant column is d h_0/h."""
    cfg = config_for("etac", koopman={"b_schedule": "flow_integral", "structure": structure})
    ctl = make_controller(cfg, model)
    dt = cfg.scene.control_dt_s
    for _ in range(150):
        ctl.step(-0.3)
    ratio = math.exp(0.3 * 150 * dt)
    d = ctl.adaptation.constant_per_scale
    np.testing.assert_allclose(ctl.A[:2, 2], d[:2] * ratio, rtol=1e-12)
    np.testing.assert_allclose(ctl.mpc.A, ctl.A, rtol=0)
    np.testing.assert_allclose(ctl.B, np.asarray(model.B) * ratio, rtol=1e-12)
    ctl.reset()
    np.testing.assert_array_equal(ctl.A, np.asarray(model.A))


def test_scaled_constant_needs_the_flow_integral():
    from mjland.config import ConfigError

    for structure in ("constant_scaled", "constant_trend"):
        with pytest.raises(ConfigError, match="flow_integral"):
            Config().with_overrides({"koopman": {"structure": structure}})
