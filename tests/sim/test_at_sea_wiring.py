"""The at-sea models wired into the Scene: each changes what it should and nothing else.

The models' own statistics (spectra, Allan deviations, RAOs) are tested in test_sea.py,
test_wind.py, test_motors.py, test_imu.py; here: that the Scene, given a config section,
applies them, and that without one it is the model it always was.
"""

import math

import mujoco
import numpy as np
import pytest
from tolerances import FORMULA, ROUNDING

from mjland.config import Config, resolve_path
from mjland.control import preroll
from mjland.sim import at_sea
from mjland.sim.at_sea.imu import MPU6000
from mjland.sim.at_sea.wind import QUADROTOR_DRAG
from mjland.sim.scene import ROTOR_NAMES, Scene
from mjland.sim.truth import SceneTruth, TiltedDeckTruth
from mjland.sim.world import ExactImu, GroundEffect, HeavingDeck, hooks

QUIET = {"vehicle": {"lateral_hold": False}, "ground_effect": {"enabled": False}}


def _scene(over: dict, h0: float = 3.0) -> Scene:
    cfg = Config().with_overrides(over)
    s = Scene(cfg)
    s.reset(h0, 0.0)
    return s


def test_default_sections_edit_nothing():
    """Every at-sea section at its default: no MjSpec edit, no wind, no IMU errors, no variation."""
    cfg = Config()
    assert at_sea.vehicle_variation(cfg) is None
    s = Scene(cfg)
    assert [type(p) for p in s.parts] == [GroundEffect, HeavingDeck, ExactImu]  # the paper's world
    assert hooks(s.parts, "edit_spec") == [] and hooks(s.parts, "control_step") == [s.deck.control_step]
    ref = mujoco.MjModel.from_xml_path(str(resolve_path(cfg.scene.model_path)))
    assert (s.model.njnt, s.model.nu, s.model.na) == (ref.njnt, ref.nu, ref.na)
    assert s.wind is None and s.attitude_estimate is None and s.variation is None
    assert type(s.deck) is HeavingDeck and s.deck.servos is None and type(s.truth) is SceneTruth
    assert s.deck_tilt_deg == 0.0 and s.deck_normal == (0.0, 0.0, 1.0)


def test_wind_pushes_a_level_hovering_vehicle_downwind_by_the_drag_model():
    """5 m/s towards +y, the vehicle held level: it drifts along +y only, pushed by F = drag(v - w)."""
    s = _scene(QUIET | {"wind": {"mean_speed_mps": 5.0, "direction_deg": 90.0}})
    for _ in range(100):
        s.step(0.0)
    v = s.vehicle_velocity_mps
    assert v[1] > 1.0 and abs(v[0]) < 1e-6
    w = s.wind.wind_mps
    assert w == pytest.approx((5.0 * math.cos(math.pi / 2), 5.0, 0.0), abs=ROUNDING)
    # The force applied on the last substep is the drag model's at that substep's velocity.
    f = s.data.xfrc_applied[s.vehicle_body, :3]
    assert np.allclose(f, s.wind.force_n, atol=0) and f[1] > 0.0
    xmat = s.data.xmat[s.vehicle_body].tolist()
    expected = QUADROTOR_DRAG.force_world(s.vehicle_velocity_mps.tolist(), w, xmat)
    assert np.allclose(f, expected, rtol=0.02)  # one substep of velocity change apart
    calm = _scene(QUIET)
    for _ in range(100):
        calm.step(0.0)
    assert np.all(calm.data.xfrc_applied == 0.0) and abs(calm.vehicle_velocity_mps[1]) < 1e-9


def test_the_lateral_integral_holds_station_in_a_steady_wind():
    """The hold's integral settles its own trim in a steady wind (hover gains, then the landing's); P drifts.

    The drag feed-forward is off: this is the integral alone (with it: test_drag_feedforward.py).
    """
    wind = {"wind": {"mean_speed_mps": 5.0}, "ground_effect": {"enabled": False}}
    held = _scene(wind | {"vehicle": {"drag_feedforward": False}})
    drifting = _scene(wind | {"vehicle": {"lateral_hold_ki": 0.0, "max_tilt_deg": 10.0,
                                          "drag_feedforward": False}})
    held.inner_loop.set_lateral_gains(preroll.HOVER_KP, preroll.HOVER_KI)
    for k in range(1500):
        if k == 600:  # the settling hover's 6 s, then the landing's own gains, bumplessly
            v = Config().vehicle
            held.inner_loop.set_lateral_gains(v.lateral_hold_gain, v.lateral_hold_ki)
        for s in (held, drifting):  # a height hold: the tilted rotor plane's drag has a vertical share
            s.step(-2.0 * s.height_rate_mps, s.true_ventral_flow)
    assert abs(held.vehicle_velocity_mps[0]) < 0.05
    roll, pitch = held.inner_loop.trim_rad
    assert math.degrees(abs(pitch)) > 1.0 and abs(roll) < 0.1 * abs(pitch)  # the trim leans into the wind
    assert drifting.vehicle_velocity_mps[0] > 0.5  # the 10 deg proportional hold leaves a steady drift



def test_a_gust_below_a_height_starts_when_the_camera_first_comes_that_low_over_the_deck():
    """wind.gust_below_m: no gust while higher; it starts at the first wind sample at or under it."""
    gust = {"gust_speed_mps": 4.0, "gust_start_s": 0.0, "gust_rise_s": 0.2, "gust_below_m": 1.0}
    s = _scene(QUIET | {"wind": gust}, h0=1.5)
    heights, winds = [], []
    for _ in range(300):
        heights.append(s.height_m)  # the camera's height at the period's start: the sample's
        s.step(-1.0)
        winds.append(s.wind.wind_mps[0])
        if s.wind.field.started:
            break
    assert s.wind.field.started, "the vehicle came down past 1 m and no gust started"
    k = len(heights) - 1  # the period whose first sample met the height
    assert heights[k] <= 1.0 < min(heights[:k])
    assert s.wind.field.started[0] == pytest.approx(k * Config().scene.control_dt_s, abs=ROUNDING)
    assert all(w == 0.0 for w in winds)  # the 1-cosine starts from zero at its trigger
    timed = _scene(QUIET | {"wind": gust | {"gust_below_m": 20.0}}, h0=1.5)  # the default: any height
    assert timed.wind.field.started == (0.0,)

@pytest.mark.parametrize("tau", [0.03, 0.05])
def test_motor_lag_step_response_in_the_scene_has_the_configured_time_constant(tau):
    """A step in u from hover: each rotor follows c1 - (c1 - c0) exp(-t / tau) at every control step."""
    # The inner loop not inverting the lag (it does by default): the rotors' own response.
    s = _scene(QUIET | {"motors": {"time_constant_s": tau}, "vehicle": {"motor_time_constant_s": 0.0}})
    rotors = s.rotor_actuators
    c0 = s.inner_loop.hover_thrust_n
    assert np.allclose(s.data.act, c0, atol=ROUNDING)  # settled at hover by reset
    acts, forces, times = [], [], []
    t0 = s.time_s
    for _ in range(20):
        s.step(2.0)
        acts.append(s.data.act[s.model.actuator_actadr[rotors]].copy())
        forces.append(s.data.actuator_force[rotors].copy())
        times.append(s.time_s - t0)
    c1 = s.thrust_commands_n
    t = np.array(times)[:, None]
    model = c1 - (c1 - c0) * np.exp(-t / tau)
    # MuJoCo's actuator_force is from the start of the last substep, one physics step earlier.
    model_force = c1 - (c1 - c0) * np.exp(-(t - s.model.opt.timestep) / tau)
    # The commands stay within rounding of m (g + u) / 4 (level, no rates): the response is the filter's.
    assert np.allclose(c1, s.vehicle_params.mass_kg * (s.vehicle_params.gravity_mps2 + 2.0) / 4, rtol=1e-6)
    assert np.allclose(np.array(acts), model, rtol=1e-9)
    assert np.allclose(np.array(forces), model_force, rtol=1e-9)
    instant = _scene(QUIET)
    instant.step(2.0)
    assert np.allclose(instant.data.actuator_force[instant.rotor_actuators], instant.thrust_commands_n)


def test_the_inner_loop_inverting_the_nominal_lag_reaches_each_desired_thrust_in_one_period():
    """Rotors lagged 30 ms, the inner loop inverting it: thrust m (g + u) / 4 at each step's end."""
    vehicle = {"motor_time_constant_s": 0.03, "lateral_hold": False}
    s = _scene(QUIET | {"motors": {"time_constant_s": 0.03}, "vehicle": vehicle})
    rotors = s.rotor_actuators
    p = s.vehicle_params
    for u in (2.0, 2.0, -1.0, 0.5):
        s.step(u)
        want = p.mass_kg * (p.gravity_mps2 + u) / 4
        act = s.data.act[s.model.actuator_actadr[rotors]]
        assert np.allclose(act, want, rtol=1e-6)  # (the level attitude's PD torques are ~1e-9 N)
        assert np.allclose(s.inner_loop.motor_model, act, rtol=1e-9)  # its model is the motors' state


def test_imu_on_corrupts_the_readings_and_flies_on_an_estimate_not_the_model():
    """Readings carry MPU-6000 white noise; the inner loop flies on an estimate; the model is unchanged."""
    s = _scene({"imu": {"enabled": True}})
    off = _scene({})
    assert (s.model.nq, s.model.nu, s.model.na) == (off.model.nq, off.model.nu, off.model.na)
    errs = []
    for _ in range(1000):
        s.step(0.0, s.true_ventral_flow)
        errs.append(s.body_rates - s.data.sensor("gyro").data)
    errs = np.array(errs)
    density = MPU6000.gyro_noise_density
    sigma = density / math.sqrt(s.config.scene.control_dt_s)
    assert np.std(errs, axis=0) == pytest.approx([sigma] * 3, rel=0.1)
    q_est, q_true = s.attitude_estimate, s.vehicle_quat
    err_deg = math.degrees(2 * math.acos(min(1.0, abs(float(np.dot(q_est, q_true))))))
    assert 0.0 < err_deg < 1.0  # an estimate, close to but not the truth
    assert off.attitude_estimate is None
    assert np.array_equal(off.body_rates, off.data.sensor("gyro").data)


def test_sea_state_4_moves_the_deck_along_its_profile_and_raises_it():
    """The hinges track the profile's roll and pitch; the deck rests high enough for the sea's heave."""
    s = _scene(QUIET | {"sea": {"state": 4}}, h0=8.0)
    assert type(s.truth) is TiltedDeckTruth  # heights and clearances to the deck's plane
    prof = s.profile
    assert s.deck_rest_surface_z_m == pytest.approx(at_sea.deck_rest_height_m(prof), abs=FORMULA)
    # The lowest surface the sea's heave can reach stays the margin above the ground plane.
    assert s.deck_rest_surface_z_m - prof.max_heave_m >= at_sea.DECK_GROUND_MARGIN_M - FORMULA
    worst = 0.0
    for _ in range(2000):
        s.step(0.0)
        roll, pitch = s.deck.servos.angles(s.data)
        t = s.time_s
        worst = max(worst, abs(roll - prof.roll(t)), abs(pitch - prof.pitch(t)))
    assert worst < 1e-4  # rad: the servos track the profile (as in test_deck_tilt.py)
    bound_roll, bound_pitch = prof.max_tilt_rad
    assert math.radians(s.deck_tilt_deg) <= math.hypot(bound_roll, bound_pitch)
    assert s.deck_tilt_deg > 0.05


def test_over_a_tilted_deck_the_height_is_the_ray_straight_down():
    """h over a rolled and pitched deck equals MuJoCo's ray from the camera down to the deck geom."""
    s = _scene(QUIET | {"sea": {"state": 5}, "wind": {"mean_speed_mps": 1.0, "direction_deg": 45.0}}, h0=4.0)
    for k in range(600):
        s.step(0.0)
        if k % 100 == 99:
            geomid = np.array([-1], dtype=np.int32)
            dist = mujoco.mj_ray(s.model, s.data, s.camera_position, np.array([0.0, 0.0, -1.0]),
                                 None, 1, s.vehicle_body, geomid)
            assert geomid[0] == s.deck_geom
            assert s.height_m == pytest.approx(dist, abs=1e-9)
    assert s.deck_tilt_deg > 0.1 and abs(s.vehicle_position[0]) > 0.5  # tilted, and off the centre
    # hdot is the rate of h: a central difference over one control step agrees.
    h0, rate = s.height_m, s.height_rate_mps
    s.step(0.0)
    assert (s.height_m - h0) / s.config.scene.control_dt_s == pytest.approx(rate, abs=0.02)


def test_mass_and_thrust_gains_vary_the_truth_not_what_the_inner_loop_knows():
    s = _scene({"motors": {"mass_rel_std": 0.1, "thrust_gain_rel_std": 0.05, "seed": 3}})
    v = s.variation
    nominal = Scene(Config())
    assert s.vehicle_params == nominal.vehicle_params  # the inner loop's (nominal) numbers
    assert s.model.body_subtreemass[s.vehicle_body] == pytest.approx(
        v.mass_scale * nominal.model.body_subtreemass[nominal.vehicle_body], rel=FORMULA
    )
    assert v.mass_scale != 1.0 and len(set(v.thrust_gains)) == len(ROTOR_NAMES)
    s.step(0.0)
    gains = s.model.actuator_gainprm[s.rotor_actuators, 0]
    assert np.allclose(gains, np.array(v.thrust_gains) * s.ground_effect_factors, rtol=ROUNDING)


def test_a_flat_heaving_deck_gives_todays_touchdown_figures():
    """The default deck: normal speed = vertical speed (the same expression), deck tilt 0."""
    from mjland import land

    m = land(Config().with_overrides({"run": {"seed": 3, "h0_m": 1.0, "v0_mps": 0.0}}), record=False).metrics
    assert m["outcome"] == "touchdown"
    assert m["touchdown_speed_mps"] == m["touchdown_normal_speed_mps"] == m["touchdown_vertical_speed_mps"]
    assert m["deck_tilt_at_contact_deg"] == 0.0 and m["tipped_on_deck"] is False
    assert m["touchdown_offset_m"] < 0.1 and m["vehicle_tilt_to_deck_deg"] < 1.0


def test_disturbances_are_seeded_and_reproducible():
    over = {"sea": {"state": 3}, "wind": {"mean_speed_mps": 3.0, "turbulence": "light"},
            "imu": {"enabled": True}, "motors": {"time_constant_s": 0.03, "mass_rel_std": 0.05}}  # fmt: skip
    runs = []
    for seed in (5, 5, 6):
        s = _scene(over | {"run": {"seed": seed}})
        for _ in range(200):
            s.step(0.0, s.true_ventral_flow)
        runs.append(np.concatenate([s.data.qpos, s.data.qvel, s.body_rates]))
    assert np.array_equal(runs[0], runs[1]) and not np.array_equal(runs[0], runs[2])


@pytest.mark.slow
def test_a_vision_landing_at_sea_state_4_in_wind():
    """One vision ETAC landing at sea state 4, 5 m/s wind with light turbulence, IMU noise, motor lag."""
    from mjland import land

    cfg = Config().with_overrides({
        "run": {"seed": 1001}, "sensor": {"kind": "vision"}, "sea": {"state": 4},
        "wind": {"mean_speed_mps": 5.0, "direction_deg": 30.0, "turbulence": "light"},
        "imu": {"enabled": True}, "motors": {"time_constant_s": 0.03},
        "vehicle": {"lateral_hold_ki": 0.1, "max_tilt_deg": 30.0, "motor_time_constant_s": 0.03},
    })  # fmt: skip
    m = land(cfg, record=False).metrics
    assert m["outcome"] == "touchdown", m["fault_reason"]
    assert m["touchdown_speed_mps"] == m["touchdown_normal_speed_mps"]
    assert 0.0 < m["touchdown_normal_speed_mps"] < 0.5
    assert 0.0 < m["deck_tilt_at_contact_deg"] < 6.0  # a rolling, pitching deck (bound ~5 deg at SS4)
    assert m["touchdown_offset_m"] < 8.0 and m["tipped_on_deck"] is False
    assert m["vehicle_tilt_to_deck_deg"] < 30.0
