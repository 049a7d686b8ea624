"""The lateral hold's gain held below a height (``vehicle.lateral_hold_min_height_m``): rule, wiring."""

import math

import pytest

from mjland.compose import build
from mjland.config import Config, ConfigError
from mjland.sensing.sensors import VisionSensor
from mjland.sim.vehicle import flow_for_hold


def test_off_or_unknown_or_above_leaves_the_flow_as_measured():
    f = (0.7, -1.3)
    assert flow_for_hold(f, 0.2, 0.0) is f  # off
    assert flow_for_hold(f, None, 0.5) is f  # no estimate
    assert flow_for_hold(f, math.nan, 0.5) is f
    assert flow_for_hold(f, 0.5, 0.5) is f  # at the height: v / h is v / min already
    assert flow_for_hold(f, 3.0, 0.5) is f


def test_below_it_the_hold_sees_the_drift_over_the_held_height():
    v, h, h_min = (0.3, -0.2), 0.15, 0.5  # a drift of (0.3, -0.2) m/s, 0.15 m above the deck
    fu, fv = flow_for_hold((v[0] / h, v[1] / h), h, h_min)
    assert fu == pytest.approx(v[0] / h_min, rel=1e-12)
    assert fv == pytest.approx(v[1] / h_min, rel=1e-12)
    assert flow_for_hold((1.0, 1.0), -0.1, 0.5) == (0.0, 0.0)  # an estimate below the deck: no drift seen


def test_it_needs_a_sensor_that_estimates_the_height():
    with pytest.raises(ConfigError, match="vehicle.lateral_hold_min_height_m"):
        # The synthetic sensor: no height estimate.
        build(Config().with_overrides({"vehicle": {"lateral_hold_min_height_m": 0.5}}))


def _ventral_flown(monkeypatch, height_m, min_height_m, steps=25):
    """(measured, flown) ventral flows over ``steps`` of a vision landing whose height reads ``height_m``."""
    monkeypatch.setattr(VisionSensor, "height_estimate_m", property(lambda self: height_m))
    cfg = Config().with_overrides({"sensor": {"kind": "vision"}, "run": {"seed": 5, "max_time_s": 2.0},
                                   "vehicle": {"lateral_hold_min_height_m": min_height_m}})  # fmt: skip
    parts = build(cfg)
    try:
        ep = parts.episode()
        ep.reset()
        flown = []
        step = parts.scene.step

        def spy(u, ventral=None, lateral=None):
            flown.append(ventral)
            return step(u, ventral, lateral)

        parts.scene.step = spy
        measured = []
        for _ in range(steps):
            if not ep.step():
                break
            m = ep.measurement
            measured.append((m.ventral_x, m.ventral_y))
        return measured, flown
    finally:
        parts.close()


def test_the_episode_flies_the_scaled_flow_below_the_height_and_the_measured_one_above(monkeypatch):
    measured, flown = _ventral_flown(monkeypatch, 0.2, 0.5)
    assert any(abs(m[0]) + abs(m[1]) > 0 for m in measured)  # a flow to scale
    for m, f in zip(measured, flown, strict=True):
        assert f == pytest.approx((m[0] * 0.4, m[1] * 0.4), rel=1e-12, abs=0.0)
    measured, flown = _ventral_flown(monkeypatch, 2.0, 0.5)
    assert flown == measured


@pytest.mark.slow
def test_at_sea_the_held_gain_meets_the_deck_inside_the_tilt_limit_where_the_flow_gain_did_not():
    """Sea state 4, 5 m/s with moderate turbulence, IMU noise, 30 ms rotor lag, camera noise: a tuning
    draw (sweep seed 77's draw 6 of docs/sweeps/at_sea_target.toml) the rule was chosen on, with the
    drag feed-forward (the default).

    With the flow gain the vehicle met the deck at 24.0 deg (past the soft criterion's 22.5); with the
    gain held below 0.5 m, at 21.9 deg, soft. (Without the feed-forward the rule was chosen on draw 15:
    23.2 deg against 21.5.)
    """
    from mjland.landing import land
    from mjland.results.metrics.soft import SOFT_TILT_TO_DECK_DEG

    world = {
        "run": {"scheme": "etac", "seed": 949625}, "sensor": {"kind": "vision"}, "sea": {"state": 4},
        "wind": {"mean_speed_mps": 5.0, "turbulence": "moderate", "direction_deg": 148.80115181304456},
        "motors": {"time_constant_s": 0.03}, "imu": {"enabled": True},
        "camera": {"read_noise_dn": 2.0, "shot_noise_dn": 0.05},
        "platform": {"seed": 564095, "texture": "dots", "texture_seed": 231512},
    }  # fmt: skip
    flow_gain = land(Config().with_overrides(world), out_dir=None, record=False).metrics
    held = land(Config().with_overrides({**world, "vehicle": {"lateral_hold_min_height_m": 0.5}}),
                out_dir=None, record=False).metrics  # fmt: skip
    assert flow_gain["outcome"] == held["outcome"] == "touchdown"
    assert flow_gain["vehicle_tilt_to_deck_deg"] > SOFT_TILT_TO_DECK_DEG and not flow_gain["soft"]
    assert held["vehicle_tilt_to_deck_deg"] < SOFT_TILT_TO_DECK_DEG - 0.5 and held["soft"], dict(held)
