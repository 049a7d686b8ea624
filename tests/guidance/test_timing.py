"""The touchdown's timing layer (pure): approach, hold above the deck, commit when it is predicted quiet."""

import math

import numpy as np
import pytest
from purity import heavy_imports

from mjland.guidance.timing import (
    APPROACH,
    COMMITTED,
    HOLD,
    DeckTiming,
    DivergenceHold,
    TimingParams,
    descent_time_s,
)

DT = 0.01
PERIOD_S = 8.0  # a frigate's roll period at sea states 3-5


def test_pure():
    assert heavy_imports("mjland.guidance.timing") == []


def _fly(timing, *, roll_deg, seconds, valid=lambda t: True, u=-1.0, h0=4.0, rng=None):
    """Feed ``timing`` a descent h = h0 e^{-0.3 t} (held once the layer holds) over a deck rolling
    ``roll_deg(t)`` deg at ``PERIOD_S``; returns the commands flown and the states, step by step.
    """
    rng = rng or np.random.default_rng(0)
    out, states = [], []
    h = h0
    for k in range(int(round(seconds / DT))):
        t = k * DT
        if timing.state != HOLD:
            h = h0 * math.exp(-0.3 * t) if timing.state == APPROACH else h
        roll = math.radians(roll_deg(t)) * math.sin(2 * math.pi * t / PERIOD_S) + 1e-4 * rng.standard_normal()
        pitch = 0.3 * roll * math.cos(1.3) + 1e-4 * rng.standard_normal()
        heave = 0.2 * math.sin(2 * math.pi * t / 9.0)
        x = -0.3 if timing.state == APPROACH else 0.0
        out.append(timing.command(t, u, x, True, height_m=h, heave_m=heave, roll_rad=roll, pitch_rad=pitch,
                                  valid=valid(t)))
        states.append(timing.state)
    return np.array(out), states


def test_holds_at_the_hold_height_and_passes_the_command_through_until_then():
    tm = DeckTiming(TimingParams(hold_height_m=1.5, max_wait_s=100.0))
    u, states = _fly(tm, roll_deg=lambda t: 8.0, seconds=6.0)
    k = states.index(HOLD)
    assert 4.0 * math.exp(-0.3 * k * DT) <= 1.5 < 4.0 * math.exp(-0.3 * (k - 1) * DT)
    assert np.all(u[:k] == -1.0)  # the controller's command, untouched
    assert tm.hold_height_m == pytest.approx(1.5, abs=0.01)
    assert tm.hold_s == pytest.approx(6.0 - DT - k * DT, abs=1e-9)


def test_waits_while_the_deck_is_rough_then_commits_when_it_is_predicted_quiet():
    quiet_from = 45.0
    tm = DeckTiming(TimingParams(hold_height_m=1.5, max_wait_s=100.0))
    u, states = _fly(tm, roll_deg=lambda t: 8.0 if t < quiet_from else 0.5, seconds=70.0)
    assert tm.commit_reason == "quiescent", tm.last_verdict
    assert quiet_from < tm.committed_s < quiet_from + 10.0
    hold = [i for i, s in enumerate(states) if s == HOLD]
    assert hold[0] * DT < 4.0 and (hold[-1] + 1) * DT == pytest.approx(tm.committed_s)
    # Held all along the rough part, though the predictor was ready from 30 s of history.
    assert tm.predictor.ready
    k_commit = int(round(tm.committed_s / DT))
    assert np.all(u[k_commit:] == -1.0)  # committed: the controller's command again
    assert states[-1] == COMMITTED


def test_a_deck_that_never_goes_quiet_is_landed_on_after_max_wait_and_says_timeout():
    tm = DeckTiming(TimingParams(hold_height_m=1.5, max_wait_s=30.0))
    _fly(tm, roll_deg=lambda t: 8.0, seconds=40.0)
    assert tm.commit_reason == "timeout"
    assert tm.hold_s == pytest.approx(30.0, abs=DT)
    v = tm.last_verdict
    assert v is not None and not v.ok and v.reason.startswith("roll")


def test_an_invalid_deck_estimate_never_holds_and_passes_the_command_through():
    tm = DeckTiming(TimingParams(hold_height_m=1.5))
    u, states = _fly(tm, roll_deg=lambda t: 0.5, seconds=30.0, valid=lambda t: False, h0=1.2)
    assert set(states) == {APPROACH}
    assert np.all(u == -1.0)
    assert tm.hold_s == 0.0 and tm.commit_reason is None


def test_a_deck_lost_from_view_while_holding_commits_and_says_lost():
    tm = DeckTiming(TimingParams(hold_height_m=1.5, lost_after_s=2.0))
    _, states = _fly(tm, roll_deg=lambda t: 0.5, seconds=12.0, valid=lambda t: t < 6.0)
    assert tm.commit_reason == "lost"
    assert tm.committed_s == pytest.approx(6.0 - DT + 2.0, abs=1.5 * DT)
    assert states[int(7.0 / DT)] == HOLD  # a gap shorter than lost_after_s keeps the hold


def test_the_descent_time_is_the_exponential_descent_at_x_ref():
    p = TimingParams(x_ref=-0.3, touchdown_height_m=0.15)
    assert descent_time_s(1.5, p) == pytest.approx(math.log(10.0) / 0.3)
    # The forecast reaches the end of a descent from the hold height.
    assert DeckTiming(TimingParams(hold_height_m=4.0)).predictor.params.horizon_s >= descent_time_s(4.0, p)


def test_the_hold_law_drives_the_divergence_to_zero_on_a_point_mass_with_an_unknown_bias():
    """hdot = v, vdot = u + b, x measured with noise: x -> 0, h -> the height held, whatever b."""
    p = TimingParams()
    rng = np.random.default_rng(1)
    for bias in (-1.0, 0.0, 1.5):
        h, v = 1.5, -0.45  # caught descending at x_ref = -0.3
        law = DivergenceHold(h, 0.0, p)
        xs, hs = [], []
        for _ in range(int(20.0 / DT)):
            x = v / h + 0.01 * rng.standard_normal()
            u = law.step(x, DT)
            v += (u + bias) * DT
            h += v * DT
            xs.append(v / h)
            hs.append(h)
        xs, hs = np.array(xs), np.array(hs)
        late = slice(int(15.0 / DT), None)
        assert np.max(np.abs(xs[late])) < 0.02, bias
        assert np.max(np.abs(hs[late] - 1.5)) < 0.05, bias
        assert np.min(hs) > 1.0, bias  # never near the deck while holding
        assert law.height_m == pytest.approx(h, rel=0.02)  # the divergence's integral is the height


def test_params_refuse_bad_values():
    with pytest.raises(ValueError, match="hold_height_m"):
        TimingParams(hold_height_m=0.0)
    with pytest.raises(ValueError, match="x_ref"):
        TimingParams(x_ref=0.1)
    with pytest.raises(ValueError, match="touchdown_height_m"):
        TimingParams(hold_height_m=0.5, touchdown_height_m=0.6)
