"""At sea, counted as it happened: an impact is an impact, and the vehicle's start holds no truth.

Flights here use the synthetic sensor on tuning seeds (0-9): the evaluation draws of the
committed campaigns (sweep seeds >= 1000) are never flown by a test.
"""

import math

import numpy as np
import pytest
from purity import heavy_imports

from mjland.campaigns.sweep.matrix import why_not_soft
from mjland.config import Config, ConfigError
from mjland.control import preroll
from mjland.landing import land
from mjland.results.metrics import BESIDE_DECK_M
from mjland.sim.at_sea.wind import QUADROTOR_DRAG
from mjland.sim.scene import Scene

#: A deck heaving at up to 1.8 m/s (faster than the failsafe's least climb) in a light wind:
#: the camera goes black 0.5 m above it and stays black, so the failsafe flies when the deck
#: comes up under the vehicle.
ROUGH_LOSS = {
    "platform": {"profile": "sine", "amplitude_m": 1.5, "sine": {"omega_rad_s": 1.2}},
    "wind": {"mean_speed_mps": 4.0, "turbulence": "light"},
    "imu": {"enabled": True},
    "run": {"seed": 7, "h0_m": 6.0},
    "sensor_loss": {"duration_s": 5.0, "below_m": 0.5},
}


def test_a_failsafe_flown_impact_is_a_crash_and_the_outcome_follows_the_speed():
    m = land(Config().with_overrides(ROUGH_LOSS), record=False).metrics
    assert m["failsafe_engaged_at_touchdown"] is True, m
    speed = m["touchdown_speed_mps"]
    assert speed is not None and speed > Config().run.crash_speed_mps
    assert m["outcome"] == "crash" and m["fault_reason"] is None and not m["soft"]
    gap = m["sensor_gap_at_touchdown_s"]
    assert Config().failsafe.hold_after_s <= gap < Config().failsafe.abort_after_s
    assert why_not_soft(m) == "crash"
    # The very same flight, judged with a crash threshold above its speed: a touchdown.
    lenient = Config().with_overrides(ROUGH_LOSS | {"run": ROUGH_LOSS["run"] | {"crash_speed_mps": 5.0}})
    m2 = land(lenient, record=False).metrics
    assert m2["touchdown_speed_mps"] == speed
    assert m2["outcome"] == "touchdown" and m2["failsafe_engaged_at_touchdown"] is True
    assert why_not_soft(m2) == "hard"


def test_a_loss_in_the_air_still_ends_sensor_lost_with_no_touchdown_figures():
    over = {"wind": {"mean_speed_mps": 4.0}, "sensor_loss": {"duration_s": 10.0, "below_m": 2.0}}
    m = land(Config().with_overrides(over), record=False).metrics
    assert m["outcome"] == "fault" and m["fault_reason"] == "sensor lost", m
    assert m["touchdown_speed_mps"] is None and m["failsafe_engaged_at_touchdown"] is None
    assert why_not_soft(m) == "sensor lost"


@pytest.fixture(scope="module")
def default_landing():
    """The default (synthetic, calm) landing's metrics, flown once for the tests that read them."""
    return land(Config(), record=False).metrics


def test_a_touchdown_with_the_controller_flying_says_so(default_landing):
    m = default_landing
    assert m["outcome"] == "touchdown" and m["failsafe_engaged_at_touchdown"] is False
    assert m["sensor_gap_at_touchdown_s"] == 0.0


def test_the_matrix_names_an_impact_before_anything_else():
    hard_and_off = {"outcome": "touchdown", "touchdown_speed_mps": 0.3, "touchdown_offset_m": 9.0,
                    "rebounded": True, "vehicle_tilt_to_deck_deg": 30.0}  # fmt: skip
    assert why_not_soft(hard_and_off) == "hard"
    assert why_not_soft({"outcome": "crash", "touchdown_speed_mps": 2.0, "rebounded": True}) == "crash"
    assert why_not_soft({"outcome": "touchdown", "touchdown_speed_mps": 0.05, "rebounded": True}) == "rebound"


# -- no truth in the vehicle's start ------------------------------------------------------


def test_the_start_never_reads_the_wind():
    """A Scene built for one wind, its true wind swapped for another: the reset start is the same."""
    cfg = Config().with_overrides({"wind": {"mean_speed_mps": 8.0, "direction_deg": 30.0}})
    s = Scene(cfg)
    s.reset(5.0, 0.0)
    before = (list(s.inner_loop.flow_integral), s.vehicle_quat.copy())
    other = Config().with_overrides({"wind": {"mean_speed_mps": 2.0, "direction_deg": 200.0}})
    s.wind.cfg = other.wind  # the world changes; the vehicle is not told
    s.reset(5.0, 0.0)
    assert s.inner_loop.flow_integral == before[0] == [0.0, 0.0]
    assert np.array_equal(s.vehicle_quat, before[1])


def _steady_trim_deg(cfg: Config, mass_kg: float, g: float) -> float:
    w = cfg.wind
    a = math.radians(w.direction_deg)
    air = (w.mean_speed_mps * math.cos(a), w.mean_speed_mps * math.sin(a), 0.0)
    f = QUADROTOR_DRAG.force_world((0.0, 0.0, 0.0), air, (1, 0, 0, 0, 1, 0, 0, 0, 1))
    return math.degrees(math.atan(math.hypot(f[0], f[1]) / (mass_kg * g)))


@pytest.mark.parametrize("speed, direction", [(5.0, 0.0), (8.0, 135.0)])
def test_the_settling_hover_finds_the_wind_trim_on_its_own(speed, direction):
    """In a steady wind the hover before t = 0 settles on the tilt that balances the drag."""
    cfg = Config().with_overrides({"wind": {"mean_speed_mps": speed, "direction_deg": direction},
                                   "run": {"seed": 3}})  # fmt: skip
    from mjland.compose import build
    from mjland.control.external import ExternalCommand

    parts = build(cfg, controller=ExternalCommand())  # the settling hover alone: no scheme asked
    scene, ep = parts.scene, parts.episode()
    ep.reset()
    roll, pitch = scene.inner_loop.wind_tilt_rad  # its trim and the drag feed-forward
    p = scene.vehicle_params
    want = _steady_trim_deg(cfg, p.mass_kg, p.gravity_mps2)
    assert math.degrees(math.hypot(roll, pitch)) == pytest.approx(want, rel=0.15)
    # The landing's clock starts at 0 with the run's start: camera h0 above the deck, hdot = v0.
    assert scene.time_s == 0.0
    assert scene.height_m == pytest.approx(cfg.run.h0_m, abs=1e-9)
    assert scene.height_rate_mps == pytest.approx(cfg.run.v0_mps, abs=0.05)
    assert np.hypot(*scene.vehicle_velocity_mps[:2]) < 0.3  # a hover, not a drift


def test_no_settling_hover_in_the_papers_world():
    assert preroll.settle_steps(Config()) == 0
    assert preroll.settle_steps(Config().with_overrides({"sea": {"state": 4}})) == 0
    for world in ({"wind": {"mean_speed_mps": 1.0}}, {"imu": {"enabled": True}},
                  {"motors": {"mass_rel_std": 0.05}}):  # fmt: skip
        assert preroll.settle_steps(Config().with_overrides(world)) == 600
        assert preroll.settle_steps(Config().with_overrides(world | {"run": {"settle_s": 0.0}})) == 0


def test_the_landing_in_wind_is_measured_from_its_own_t0():
    over = {"wind": {"mean_speed_mps": 5.0, "turbulence": "light"}, "imu": {"enabled": True}}
    r = land(Config().with_overrides(over), record=False)
    t = r.trajectory["t_s"]
    assert t[0] == pytest.approx(0.0, abs=1e-12) and np.all(np.diff(t) > 0)
    assert r.trajectory["h_m"][0] == pytest.approx(Config().run.h0_m, abs=0.02)
    assert r.metrics["outcome"] == "touchdown" and r.metrics["soft"], r.metrics


# -- the vehicle's defaults hold where the weather is on -----------------------------------


def test_the_vehicle_inverts_its_rotors_nominal_lag_by_default():
    cfg = Config().with_overrides({"motors": {"time_constant_s": 0.03}})
    assert cfg.vehicle.motor_time_constant_s == "nominal"
    assert cfg.vehicle.motor_tau_s(cfg.motors.time_constant_s) == 0.03
    assert Scene(cfg).inner_loop._lag_keep == pytest.approx(math.exp(-0.01 / 0.03))
    assert Scene(Config()).inner_loop._lag_keep is None  # the paper's instant rotors: nothing to invert
    with pytest.raises(ConfigError, match="vehicle.motor_time_constant_s"):
        Config().with_overrides({"vehicle": {"motor_time_constant_s": "auto"}})


def test_blind_the_lateral_hold_keeps_its_trim():
    s = Scene(Config())
    loop = s.inner_loop
    loop.flow_integral = [-0.5, 0.25]
    roll, pitch = loop.tilt_command(None)
    ki = Config().vehicle.lateral_hold_ki
    assert (roll, pitch) == pytest.approx((-ki * 0.25, ki * 0.5))
    assert loop.flow_integral == [-0.5, 0.25]  # frozen, not integrated
    loop.set_lateral_gains(0.8, 0.8)  # bumpless: the trim tilt is kept
    assert loop.tilt_command(None) == pytest.approx((roll, pitch))


def test_the_failsafe_reads_the_vertical_from_the_attitude():
    """A vehicle hovering tilted into the wind reads +g vertically, whatever its body z reads."""
    windy = {"wind": {"mean_speed_mps": 10.0}, "ground_effect": {"enabled": False}}
    s = Scene(Config().with_overrides(windy))
    s.reset(5.0, 0.0)
    s.inner_loop.set_lateral_gains(preroll.HOVER_KP, preroll.HOVER_KI)
    for _ in range(800):
        s.step(-2.0 * s.height_rate_mps, s.true_ventral_flow)
    assert s.tilt_deg > 10.0
    g = s.vehicle_params.gravity_mps2
    assert abs(s.accelerometer[2] - g) > 0.5  # body z: thrust and the tilted rotor plane's drag
    assert s.vertical_specific_force_mps2 == pytest.approx(g, abs=0.1)


def test_the_hover_the_loss_window_and_the_loss_table_are_pure():
    modules = ("mjland.control.preroll", "mjland.sensing.sensor_loss", "mjland.campaigns.sweep.losses")
    assert heavy_imports(*modules) == []


# -- decks that differ ---------------------------------------------------------------------


@pytest.mark.slow  # seconds of CPU: the full suite's, not the fast lane's
def test_the_deck_texture_varies_across_a_sweeps_draws():
    from mjland.campaigns.sweep.spec import SweepSpec
    from mjland.sim.deck_texture import deck_texture_for

    vary = {"texture": {"choice": ["noise", "grid", "dots", "grain", "cellular"]},
            "texture_seed": {"integers": [1000, 1000000]}}  # fmt: skip
    spec = SweepSpec(n=6, vary=vary)
    platforms = [Config().with_overrides(spec.overrides(i)).platform for i in range(spec.n)]
    assert len({p.texture_seed for p in platforms}) == spec.n and len({p.texture for p in platforms}) > 1
    images = [deck_texture_for(p) for p in platforms]
    assert all(img is not None for img in images)
    for i in range(1, len(images)):
        assert not np.array_equal(images[0], images[i])


@pytest.mark.slow  # seconds of CPU: the full suite's, not the fast lane's
def test_every_committed_vision_campaign_draws_its_texture():
    from mjland.campaigns.doc_tables import repo_root
    from mjland.campaigns.sweep.spec import load_sweep

    files = sorted((repo_root() / "docs" / "sweeps").glob("*.toml"))
    vision = []
    for f in files:
        spec = load_sweep(f)
        kinds = spec.cross.get("sensor") or [spec.base.get("sensor", {}).get("kind", "synthetic")]
        if "vision" in kinds:
            vision.append(f.name)
            assert "texture" in spec.vary and "texture_seed" in spec.vary, f.name
    assert len(vision) >= 8


def test_a_vehicle_blown_off_the_deck_is_counted_off_the_deck_not_as_a_timeout(default_landing):
    """No lateral hold in an 8 m/s wind: it drifts past the deck's edge and descends beside it."""
    over = {"wind": {"mean_speed_mps": 8.0}, "vehicle": {"lateral_hold": False},
            "run": {"seed": 3, "max_time_s": 20.0}}  # fmt: skip
    m = land(Config().with_overrides(over), record=False).metrics
    assert m["outcome"] == "timeout" and m["touchdown_speed_mps"] is None, m
    assert m["lowest_gear_clearance_m"] < -BESIDE_DECK_M  # measured: -0.086 m
    assert why_not_soft(m) == "off the deck"
    # A landing on the deck ends at its first contact, the feet at the surface (measured: +3e-5 m).
    assert abs(default_landing["lowest_gear_clearance_m"]) < 0.005
    # A row written before the key keeps its reason; one that stayed above the deck is a timeout.
    assert why_not_soft({"outcome": "timeout"}) == "timeout"
    assert why_not_soft({"outcome": "timeout", "lowest_gear_clearance_m": 0.3}) == "timeout"
    assert why_not_soft({"outcome": "fault", "fault_reason": "sensor lost",
                         "lowest_gear_clearance_m": -1.0}) == "off the deck"  # fmt: skip
