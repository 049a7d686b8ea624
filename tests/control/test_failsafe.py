"""The sensor-loss failsafe on its own: a 1-D vehicle over a deck, every loss across the envelope.

The plant is the vertical point mass of the stopping arithmetic in mjland/control/failsafe.py:
the vehicle accelerates at exactly the command (the accelerometer reads g + u), the
deck heaves as the "sine" profile (0.5 m at 0.6 rad/s: up to 0.3 m/s), rising fastest
at the loss. Before the loss the vehicle tracks x_ref exactly from the
envelope's top (20 m, so the failsafe's height bound is tight: the worst case); from
the loss on the controller is hostile (it commands -5 m/s^2, the MPC's floor).
"""

import math

import pytest
from purity import heavy_imports

from mjland.config import H0_MAX_M, V0_MAX_MPS, ConfigError, FailsafeConfig
from mjland.control.failsafe import Failsafe

G = 9.81
DT = 0.01
CLEARANCE = 0.10  # camera above the feet (models/quadrotor.xml)
SUBSTEPS = 5


DEFAULT_FAILSAFE = FailsafeConfig()


def fly_loss(x_ref, h_loss, *, h0=H0_MAX_M, deck_amp=0.0, deck_omega=0.6, config=DEFAULT_FAILSAFE,
             after_s=None, regain_after_s=None):  # fmt: skip
    """Track x_ref down to h_loss, then lose the sensor. Returns (impact speed or None, log dict)."""
    fs = Failsafe(config, dt_s=DT, gravity_mps2=G, clearance_m=CLEARANCE)
    h = h0  # camera above the deck
    v = x_ref * h  # relative vertical speed
    t = 0.0
    z_deck = v_deck = 0.0
    # Deck phase chosen so the deck rises toward the vehicle fastest at the loss.
    t_loss = math.log(h_loss / h0) / x_ref
    phase = -deck_omega * t_loss
    u = x_ref**2 * h
    after_s = config.abort_after_s + 0.5 if after_s is None else after_s
    log = {"engaged_at": None, "v_rel_at_abort": None, "lost_at": None, "min_gap": math.inf}
    lost_sensor = False
    while t < t_loss + after_s:
        blind = t >= t_loss and not (regain_after_s is not None and t >= t_loss + regain_after_s)
        lost_sensor |= blind
        x_meas = v / h
        u_ctrl = -5.0 if blind else x_ref**2 * h + (x_ref - x_meas) * 2.0 * abs(x_ref) * h
        a_deck = -deck_amp * deck_omega**2 * math.sin(deck_omega * t + phase)
        accel_z = G + u  # specific force over the period just flown
        u = fs.command(not blind, x_meas, u_ctrl, accel_z)
        if fs.event == "engaged":
            log["engaged_at"] = t
        if fs.event == "lost":
            log["lost_at"] = t
            log["v_rel_at_abort"] = v
        for _ in range(SUBSTEPS):
            h_dt = DT / SUBSTEPS
            a_deck = -deck_amp * deck_omega**2 * math.sin(deck_omega * t + phase)
            v += (u - a_deck) * h_dt
            h += v * h_dt
            t += h_dt
            v_deck += a_deck * h_dt
            z_deck += v_deck * h_dt
            log["min_gap"] = min(log["min_gap"], h - CLEARANCE)
            if h - CLEARANCE <= 0.0:
                return -v, log
        if not lost_sensor and h <= h_loss:
            t_loss = t  # numerical drift of the tracking: the loss starts here
    return None, log


ENVELOPE_X = (-0.1, -0.3, -0.6, -1.0)
LOSS_HEIGHTS = (19.0, 10.0, 3.0, 1.0, 0.4, 0.2, 0.15)


@pytest.mark.parametrize("x_ref", ENVELOPE_X)
@pytest.mark.parametrize("h_loss", LOSS_HEIGHTS)
@pytest.mark.parametrize("deck_amp", (0.0, 0.5))
def test_a_loss_anywhere_in_the_envelope_never_hits_the_deck_hard(x_ref, h_loss, deck_amp):
    impact, log = fly_loss(x_ref, h_loss, deck_amp=deck_amp)
    if impact is not None:
        # Only from a few camera heights above the feet, at the speed the descent had there,
        # or the heaving deck meeting a vehicle that hovers lower than its amplitude.
        assert impact <= 0.5, (impact, log)
        assert h_loss <= 0.4, (impact, log)
    else:
        assert log["engaged_at"] is not None and log["lost_at"] is not None
        if deck_amp == 0.0:
            # Stopped: the descent is cancelled by the time the run would be aborted.
            assert log["v_rel_at_abort"] >= -0.02, log


@pytest.mark.parametrize("x_ref", ENVELOPE_X)
def test_losses_high_up_stop_well_above_the_deck(x_ref):
    for h_loss in (19.0, 10.0, 3.0):
        impact, log = fly_loss(x_ref, h_loss)
        assert impact is None
        assert log["min_gap"] >= 0.2 * h_loss, (h_loss, log)


def test_the_docstring_arithmetic_for_x_minus_06_from_20_m():
    # mjland/control/failsafe.py: v_w = 12 m/s, a_req = 4.1 m/s^2, braking at 2 a_req stops >= 8.7 m up.
    impact, log = fly_loss(-0.6, 20.0 - 1e-9)
    assert impact is None
    assert log["min_gap"] >= 8.7


def test_short_gaps_do_not_engage_and_the_command_is_not_lowered():
    fs = Failsafe(FailsafeConfig(hold_after_s=0.2), dt_s=DT, gravity_mps2=G, clearance_m=CLEARANCE)
    assert fs.command(True, -0.3, 1.5, G + 1.5) == 1.5
    for _ in range(19):  # 0.19 s of invalid measurements
        assert fs.command(False, -0.3, -4.0, G + 1.5) == 1.5  # floored at the last valid command
        assert not fs.engaged
    fs.command(False, -0.3, -4.0, G + 1.5)  # the 20th: 0.2 s
    assert fs.engaged and fs.event == "engaged" and fs.stats.engagements == 1


def _engaged(config=DEFAULT_FAILSAFE, invalid_steps=50):
    fs = Failsafe(config, dt_s=DT, gravity_mps2=G, clearance_m=CLEARANCE)
    fs.command(True, -0.3, 0.2, G)
    for _ in range(invalid_steps):
        fs.command(False, -0.3, -1.0, G)
    assert fs.engaged
    return fs


def test_hands_back_after_release_after_s_of_valid_measurements_in_a_row():
    fs = _engaged()
    n = round(DEFAULT_FAILSAFE.release_after_s / DT)
    assert n == 20
    for _ in range(n - 1):
        assert fs.holds_back(True) and fs.holds_back(False)
        assert fs.command(True, -0.2, -0.7, G) != -0.7  # still the failsafe's command
        assert fs.engaged and fs.event is None
    assert not fs.holds_back(True) and fs.holds_back(False)  # the 20th valid one would release
    assert fs.command(True, -0.2, -0.7, G) == -0.7
    assert fs.event == "released" and not fs.engaged
    assert fs.released_after_s == pytest.approx(0.5 + 0.19)  # the gap and the wait for the streak
    assert fs.release_after_s == pytest.approx(0.2)
    assert fs.stats.engaged_steps == 50 - 19 + 19  # from the 20th invalid step on, and while confirming
    assert fs.stats.longest_gap_steps == 50  # the sensor's own gap
    assert fs.stats.invalid_steps == 50


def test_one_valid_frame_among_invalid_ones_does_not_hand_back():
    fs = _engaged()
    for _ in range(10):
        fs.command(True, -0.05, -2.0, G)  # a frame or a few called valid (the ground past the deck)
        for _ in range(3):
            fs.command(False, -0.05, -2.0, G)
        assert fs.engaged
    assert fs.stats.engagements == 1
    assert fs.stats.longest_gap_steps == 50  # each valid frame ends the sensor's own gap


def test_a_flickering_sensor_still_ends_the_run_at_the_abort():
    fs = _engaged(FailsafeConfig(abort_after_s=1.0))
    k = 0
    while not fs.lost:
        fs.command(k % 6 != 5, -0.3, -1.0, G)  # five valid frames, one invalid, ...
        k += 1
        assert fs.gap_s <= 1.0 + 1e-9
    assert fs.engaged and fs.gap_s == pytest.approx(1.0) and fs.event == "lost"


def test_release_after_zero_hands_back_at_the_first_valid_measurement():
    fs = _engaged(FailsafeConfig(release_after_s=0.0))
    assert not fs.holds_back(True)
    assert fs.command(True, -0.2, -0.7, G) == -0.7
    assert fs.event == "released" and not fs.engaged
    assert fs.released_after_s == pytest.approx(0.5)


def test_the_command_while_confirming_is_the_blind_command():
    # The same accelerometer readings give the same commands, valid or not, until released.
    a, b = _engaged(), _engaged()
    for k in range(19):
        accel = G + 0.3 * math.sin(k)
        assert a.command(True, -0.2, -0.7, accel) == b.command(False, -0.2, -0.7, accel)
    assert a.height_bound_m == b.height_bound_m


def test_release_must_fit_before_the_abort():
    with pytest.raises(ConfigError, match="failsafe.abort_after_s"):
        FailsafeConfig(hold_after_s=0.2, release_after_s=0.3, abort_after_s=0.5)


def test_recovered_sensor_lands_on_the_controller_again():
    impact, log = fly_loss(-0.3, 3.0, regain_after_s=1.0, after_s=30.0)
    assert log["engaged_at"] is not None and log["lost_at"] is None


def test_abort_after_the_configured_time():
    fs = Failsafe(FailsafeConfig(abort_after_s=0.5), dt_s=DT, gravity_mps2=G, clearance_m=CLEARANCE)
    fs.command(True, -0.3, 0.0, G)
    events = []
    for _ in range(49):
        fs.command(False, 0.0, 0.0, G)
        events.append(fs.event)
    assert not fs.lost
    fs.command(False, 0.0, 0.0, G)  # 0.5 s
    assert fs.lost and fs.event == "lost" and events.count("lost") == 0


def test_before_any_valid_measurement_it_assumes_the_fastest_start():
    fs = Failsafe(FailsafeConfig(), dt_s=DT, gravity_mps2=G, clearance_m=CLEARANCE)
    for _ in range(20):
        u = fs.command(False, 0.0, 0.0, G)
    assert fs.engaged
    # Cancelling an unknown descent of up to V0_MAX_MPS at the strongest allowed deceleration.
    assert fs.decel_mps2 == FailsafeConfig().max_accel_mps2
    assert u == pytest.approx(min(FailsafeConfig().max_accel_mps2, 10.0 * V0_MAX_MPS))


def test_disabled_failsafe_passes_the_command_through():
    fs = Failsafe(FailsafeConfig(enabled=False), dt_s=DT, gravity_mps2=G, clearance_m=CLEARANCE)
    for _ in range(1000):
        assert fs.command(False, -0.3, -3.0, G) == -3.0
    assert not fs.engaged and not fs.lost and fs.stats.invalid_steps == 1000


def test_failsafe_is_pure():
    assert heavy_imports("mjland.control.failsafe") == []
