"""The drag feed-forward (``vehicle.drag_feedforward``): the balancing tilt, its wiring, and what it holds.

The tilt is checked against the balance it claims (thrust along the tilted body z cancelling
the drag's horizontal share), with rotations built here from their ZYX angles, not from the
function's own algebra; in the Scene, against a steady wind that a hold blind to the drift
(zero ventral flow, no integral) only resists with the feed-forward.
"""

import math

import numpy as np
import pytest
from tolerances import FORMULA

from mjland.config import Config
from mjland.sim.scene import Scene
from mjland.sim.vehicle import DRAG_FILTER_S, drag_tilt

G = 9.81


def _zyx(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Body-to-world rotation for ZYX angles: Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))  # fmt: skip
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


def _quat(r: np.ndarray) -> tuple[float, float, float, float]:
    """(w, x, y, z) of a rotation matrix whose angle is below 180 deg."""
    w = 0.5 * math.sqrt(max(1.0 + np.trace(r), 0.0))
    return w, (r[2, 1] - r[1, 2]) / (4 * w), (r[0, 2] - r[2, 0]) / (4 * w), (r[1, 0] - r[0, 1]) / (4 * w)


@pytest.mark.parametrize("case", range(12))
def test_the_tilt_balances_the_body_plane_force_it_is_given(case):
    """At the returned tilt (same heading) the thrust's horizontal share cancels the force, per unit mass."""
    rng = np.random.default_rng(100 + case)
    roll, pitch, yaw = rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), rng.uniform(-math.pi, math.pi)
    r = _zyx(roll, pitch, yaw)
    f_plane = rng.uniform(-4.0, 4.0, size=2)  # body x, y specific force (m/s^2)
    d_world = r @ np.array([f_plane[0], f_plane[1], 0.0])  # the air's force over the mass
    r_ff, p_ff = drag_tilt(tuple(f_plane), _quat(r), G)
    thrust_dir = _zyx(r_ff, p_ff, yaw) @ np.array([0.0, 0.0, 1.0])
    a = G / thrust_dir[2]  # the thrust per unit mass that holds the vehicle's weight at that tilt
    assert a * thrust_dir[:2] + d_world[:2] == pytest.approx([0.0, 0.0], abs=FORMULA)


def test_no_force_no_tilt_and_a_push_along_x_pitches_against_it():
    level = (1.0, 0.0, 0.0, 0.0)
    assert drag_tilt((0.0, 0.0), level, G) == (0.0, 0.0)
    roll, pitch = drag_tilt((2.0, 0.0), level, G)  # pushed towards +x: tilt the thrust towards -x
    assert roll == 0.0 and pitch == pytest.approx(-math.atan(2.0 / G), abs=FORMULA)
    roll, pitch = drag_tilt((0.0, 2.0), level, G)  # pushed towards +y: roll tilts the thrust to -y
    assert pitch == 0.0 and roll == pytest.approx(math.atan(2.0 / G), abs=FORMULA)


STEADY = {"wind": {"mean_speed_mps": 5.0, "direction_deg": 30.0}, "ground_effect": {"enabled": False},
          "vehicle": {"lateral_hold_ki": 0.0}}  # fmt: skip


def _fly(drag_feedforward: bool, steps: int = 300) -> tuple[Scene, list[np.ndarray]]:
    """A hover in a steady wind whose hold sees no drift (zero ventral flow): only the feed-forward acts.

    Returns the Scene and its horizontal velocity after each second.
    """
    over = STEADY | {"vehicle": STEADY["vehicle"] | {"drag_feedforward": drag_feedforward}}
    s = Scene(Config().with_overrides(over))
    s.reset(3.0, 0.0)
    seconds = []
    for k in range(1, steps + 1):
        s.step(-2.0 * s.height_rate_mps, (0.0, 0.0))
        if k % 100 == 0:
            seconds.append(s.vehicle_velocity_mps[:2].copy())
    return s, seconds


def test_in_a_steady_wind_the_feed_forward_holds_still_what_the_blind_hold_lets_blow_away():
    (held, v_held), (_, v_blown) = _fly(True), _fly(False)
    assert np.hypot(*v_blown[0]) > 1.5  # level, the drag accelerates it at ~2.5 m/s^2 from rest
    # Held: it leans upwind within a few filter lags; from then on the drag it balances is all but
    # gone (what is left is the drag along body z the feed-forward neglects: a few per cent).
    assert np.hypot(*(v_held[2] - v_held[0])) / 2.0 < 0.1
    roll, pitch = held.inner_loop.drag_tilt_rad
    steady = math.atan(np.hypot(*held.wind.force_n[:2]) / (held.vehicle_params.mass_kg * 9.81))
    assert math.hypot(roll, pitch) == pytest.approx(steady, rel=0.1)
    wind_dir = math.radians(30.0)  # it leans into the wind: its thrust tilts upwind
    thrust_h = held.data.xmat[held.vehicle_body].reshape(3, 3)[:2, 2]
    assert thrust_h @ np.array([math.cos(wind_dir), math.sin(wind_dir)]) < -0.9 * np.hypot(*thrust_h)


def test_off_it_never_reads_the_accelerometer_and_resets_with_the_loop():
    s, _ = _fly(False, steps=50)
    assert s.inner_loop.drag_tilt_rad == (0.0, 0.0) and s.inner_loop.specific_force_xy == [0.0, 0.0]
    on, _ = _fly(True, steps=50)
    assert on.inner_loop.drag_tilt_rad != (0.0, 0.0)
    on.reset(3.0, 0.0)
    assert on.inner_loop.drag_tilt_rad == (0.0, 0.0) and on.inner_loop.specific_force_xy == [0.0, 0.0]


def test_the_filter_is_a_first_order_lag_of_its_time_constant():
    """A step in the specific force reaches 1 - 1/e of itself after DRAG_FILTER_S."""
    s = Scene(Config().with_overrides({"vehicle": {"drag_feedforward": True}}))
    s.reset(3.0, 0.0)
    loop = s.inner_loop
    quat, rates = [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    n = round(DRAG_FILTER_S / loop.dt_s)
    for _ in range(n):
        loop.command(0.0, quat, rates, (0.0, 0.0), None, [1.0, 0.0, 9.81])
    assert loop.specific_force_xy[0] == pytest.approx(1.0 - math.exp(-1.0), rel=1e-9)


def test_with_the_default_integral_the_trim_keeps_only_what_the_feed_forward_misses():
    """The defaults in a steady wind: station held, the lean the feed-forward's, the integral's small."""
    s = Scene(Config().with_overrides({"wind": {"mean_speed_mps": 5.0}, "ground_effect": {"enabled": False}}))
    s.reset(3.0, 0.0)
    for _ in range(1500):
        s.step(-2.0 * s.height_rate_mps, s.true_ventral_flow)
    assert np.hypot(*s.vehicle_velocity_mps[:2]) < 0.05
    steady = math.atan(np.hypot(*s.wind.force_n[:2]) / (s.vehicle_params.mass_kg * 9.81))
    assert math.hypot(*s.inner_loop.wind_tilt_rad) == pytest.approx(steady, rel=0.05)
    assert math.hypot(*s.inner_loop.trim_rad) < 0.1 * steady  # measured: the drag along body z


def test_a_flow_hold_resuming_from_guidance_flies_the_guidance_trim_feed_forward_included():
    """Guidance's trim is the whole lean; the flow hold integrates it less the feed-forward (bumpless)."""
    from mjland.types import LateralCommand

    s = Scene(Config().with_overrides({"vehicle": {"drag_feedforward": True}}))
    s.reset(3.0, 0.0)
    loop = s.inner_loop
    loop.drag_tilt_rad = (0.05, -0.20)
    loop.hold_tilt(LateralCommand(0.1, -0.3, trim_roll_rad=0.08, trim_pitch_rad=-0.25))
    assert loop.wind_tilt_rad == pytest.approx((0.08, -0.25), abs=FORMULA)
    assert loop.tilt_command((0.0, 0.0)) == pytest.approx((0.08, -0.25), abs=FORMULA)  # bumpless


def test_the_hand_back_is_bumpless_when_guidance_trim_and_feed_forward_lean_opposite_ways():
    """Trim and feed-forward 0.6 rad apart (more than the default 30 deg limit): the integral's one bound
    keeps the guidance trim, where a bound of the limit alone on the integral would not.
    """
    from mjland.types import LateralCommand

    s = Scene(Config())
    s.reset(3.0, 0.0)
    loop = s.inner_loop
    lim = math.radians(Config().vehicle.max_tilt_deg)
    loop.drag_tilt_rad = (-0.30, 0.40)
    loop.hold_tilt(LateralCommand(0.0, 0.0, trim_roll_rad=0.25, trim_pitch_rad=-0.20))
    assert loop.tilt_command((0.0, 0.0)) == pytest.approx((0.25, -0.20), abs=FORMULA)
    # A guidance trim past the limit is flown at the limit.
    loop.hold_tilt(LateralCommand(0.0, 0.0, trim_roll_rad=0.0, trim_pitch_rad=-0.9))
    assert loop.tilt_command((0.0, 0.0))[1] == pytest.approx(-lim, abs=FORMULA)
