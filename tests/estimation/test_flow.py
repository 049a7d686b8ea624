"""Pure flow-estimator tests (no MuJoCo): known warps of a texture give the known flow."""

import math

import cv2
import numpy as np
import pytest
from purity import heavy_imports
from tolerances import FORMULA, ROUNDING

from mjland.bench.fixtures.synthetic_view import PlaneView, multiscale_texture
from mjland.config import FLOW_ESTIMATORS, FLOW_METHODS
from mjland.estimation.flow import FlowParams, KeyframeFlow, frame_problem
from mjland.estimation.intrinsics import Intrinsics
from mjland.estimation.plane_motion import fit_plane_motion, rotation_from_vector

K = Intrinsics.from_fovy(60.0, 160, 120)
TEXTURE = multiscale_texture(1024, seed=3)


def _similarity_pair(scale: float, angle_rad: float, shift_px: tuple[float, float]):
    """Keyframe and a frame warped about the principal point: p2 = s R(angle) p1 + shift."""
    big = TEXTURE[:360, :480]
    c = np.array([K.cx_px + 160, K.cy_px + 120])  # principal point of the central crop
    r = np.array([[math.cos(angle_rad), -math.sin(angle_rad)], [math.sin(angle_rad), math.cos(angle_rad)]])
    a = scale * r
    t = c - a @ c + np.asarray(shift_px)
    m = np.column_stack([a, t]).astype(np.float32)
    warped = cv2.warpAffine(big, m, (big.shape[1], big.shape[0]), flags=cv2.INTER_CUBIC)
    crop = (slice(120, 240), slice(160, 320))
    return big[crop].copy(), warped[crop].copy()


def _pair_estimate(f0, f1, dt_s, gyro=None, params=None):
    est = KeyframeFlow(K, params=params)
    est.update(f0, dt_s, gyro)
    return est.update(f1, dt_s, gyro)


def test_flow_modules_import_no_mujoco():
    modules = ("mjland.estimation.flow", "mjland.estimation.plane_motion",
               "mjland.bench.fixtures.synthetic_view", "mjland.sensing.sensors", "mjland.estimation.vision",
               "mjland.sim.deck_texture")
    assert heavy_imports(*modules) == []


def test_every_allowed_method_and_estimator_builds():
    from mjland.estimation.vision import VisionEstimator

    intr = Intrinsics.from_fovy(60.0, 160, 120)
    for method in FLOW_METHODS:
        KeyframeFlow(intr, method)
    for estimator in FLOW_ESTIMATORS:
        VisionEstimator.named(intr, np.eye(3), estimator=estimator)


def test_plane_fit_recovers_exact_motion_on_a_tilted_plane():
    # Noise-free correspondences of x2 ~ R (I + w n^T) x1: the fit must be exact (1e-9).
    rng = np.random.default_rng(1)
    n = np.array([0.05, -0.03, 1.0])
    n /= np.linalg.norm(n)
    w = np.array([0.02, -0.01, -0.03])
    rot = rotation_from_vector([0.004, -0.002, 0.01])
    x1 = np.column_stack([rng.uniform(-0.5, 0.5, (80, 2)), np.ones(80)])
    x2 = (x1 + np.outer(x1 @ n, w)) @ rot.T
    fit = fit_plane_motion(x1, x2, n, focal_px=100.0, fit_rotation=True, iterations=6)
    np.testing.assert_allclose(fit.w, w, atol=FORMULA)
    np.testing.assert_allclose(fit.rotation, rot, atol=FORMULA)
    assert fit.height_ratio == pytest.approx(1.0 + n @ w, abs=ROUNDING)
    assert fit.inliers.all()


@pytest.mark.parametrize("scale", [1.03, 0.97])
def test_known_scale_gives_known_divergence(scale):
    dt = 0.1
    m = _pair_estimate(*_similarity_pair(scale, 0.0, (0.0, 0.0)), dt)
    x_true = -math.log(scale) / dt  # the image grows by s = h1/h2
    assert m.valid, m.reason
    # One frame pair: LK's ~0.02 px sub-pixel error at ~40 px radius is ~5e-4 in log s,
    # i.e. 0.005 1/s at dt = 0.1 s; 0.01 1/s leaves a factor of two.
    assert m.divergence == pytest.approx(x_true, abs=0.01)
    assert abs(m.ventral_x) < 0.01 and abs(m.ventral_y) < 0.01


def test_known_translation_gives_known_ventral_flow():
    dt, s, shift = 0.1, 1.02, (3.0, -2.0)
    m = _pair_estimate(*_similarity_pair(s, 0.0, shift), dt)
    assert m.valid, m.reason
    # Camera moved by -shift/f in units of h (image moves against the camera).
    expect = -np.asarray(shift) / K.fx_px / math.sqrt(s) / dt
    # 0.02 px LK error over f = 104 px is 2e-4 in units of h: 0.002 1/s; tolerance 0.005.
    assert m.ventral_x == pytest.approx(expect[0], abs=0.005)
    assert m.ventral_y == pytest.approx(expect[1], abs=0.005)
    assert m.divergence == pytest.approx(-math.log(s) / dt, abs=0.01)


def test_yaw_rotation_is_removed_by_the_gyro_or_fitted_without_it():
    dt, s, angle = 0.1, 1.02, math.radians(3.0)
    f0, f1 = _similarity_pair(s, angle, (0.0, 0.0))
    # Fixed points turn by +angle about the optical axis: the camera yawed by -angle.
    with_gyro = _pair_estimate(f0, f1, dt, gyro=np.array([0.0, 0.0, -angle / dt]))
    without = _pair_estimate(f0, f1, dt)
    for m in (with_gyro, without):
        assert m.valid, m.reason
        assert m.divergence == pytest.approx(-math.log(s) / dt, abs=0.01)
        assert abs(m.ventral_x) < 0.01 and abs(m.ventral_y) < 0.01


def test_pitch_rotation_flow_is_derotated_by_the_gyro():
    # A pure 2 deg camera pitch moves the whole image by ~3.6 px, like a lateral move.
    view = PlaneView(TEXTURE, 0.004, K)
    dt, theta = 0.1, math.radians(2.0)
    f0 = view.render(np.array([0.0, 0.0, 1.0]))
    f1 = view.render(np.array([0.0, 0.0, 1.0]), attitude_rotvec=np.array([theta, 0.0, 0.0]))
    gyro = np.array([theta / dt, 0.0, 0.0])
    derot = _pair_estimate(f0, f1, dt, gyro=gyro)
    raw = _pair_estimate(f0, f1, dt, gyro=np.zeros(3))  # a gyro that reads zero: no derotation
    assert derot.valid and raw.valid
    # Rotational flow theta/dt = 0.35 1/s would show as ventral flow without derotation.
    assert abs(raw.ventral_y) > 0.25
    assert abs(derot.ventral_x) < 0.01 and abs(derot.ventral_y) < 0.01
    assert abs(derot.divergence) < 0.01


def test_a_fast_drift_over_a_tilted_plane_keeps_its_track():
    # 1 m/s at 0.6 m over a plane 20 deg off the optical axis: the keyframe's tracks shear
    # by more than the similarity's RANSAC threshold within its life, as a rolled deck does.
    view = PlaneView(TEXTURE, 0.004, K)
    tilt = np.array([math.radians(20.0), 0.0, 0.0])
    normal = view.camera_rotation(tilt) @ np.array([0.0, 0.0, -1.0])
    est = KeyframeFlow(K)
    h, v, dt = 0.6, 1.0, 0.01
    ms = [est.update(view.render(np.array([v * k * dt, 0.0, h]), tilt), dt, np.zeros(3), normal)
          for k in range(80)]
    bad = [m.reason for m in ms[1:] if not m.valid]
    assert not bad, bad[:3]
    vx = np.array([m.ventral_x for m in ms[45:]])
    # Across the drift the tilted plane's height is the camera's: v / h within 1 %.
    assert np.mean(vx) == pytest.approx(v / h, rel=0.01)


def _descent(method="lk_keyframe", n_frames=140, vxy=(0.2, -0.1), h0=2.0, x=-0.3, params=None):
    view = PlaneView(TEXTURE, 0.004, K)
    est = KeyframeFlow(K, method, params)
    dt = 0.01
    out = []
    for k in range(n_frames):
        t = k * dt
        h = h0 * math.exp(x * t)
        f = view.render(np.array([vxy[0] * t, vxy[1] * t, h]))
        m = est.update(f, dt, np.zeros(3))
        out.append((m.divergence, m.ventral_x, m.ventral_y, vxy[0] / h, -vxy[1] / h, m.valid))
    return np.array(out)


def test_keyframe_descent_meets_the_papers_noise_level():
    r = _descent()[45:]  # after the 40-frame slope window has filled
    err = r[:, 0] + 0.3
    assert r[:, 5].all()
    # 35 dB at x = -0.3 is an rms error of 0.0053 1/s (docs/architecture.md, "The world"): the
    # estimator must beat it.
    assert np.sqrt(np.mean(err**2)) < 0.0053
    # Ventral flows (camera x = world x, camera y = -world y): within 0.01 1/s rms.
    assert np.sqrt(np.mean((r[:, 1] - r[:, 3]) ** 2)) < 0.01
    assert np.sqrt(np.mean((r[:, 2] - r[:, 4]) ** 2)) < 0.01


# Mean over 20 frames within 3 % of x for the keyframe methods. The single-pair
# baseline overestimates by ~12 % (a ~0.02 px LK bias on 0.15 px per-frame motion,
# docs/vision.md): the reason for keyframes; it gets 17 %. DIS (dense, fast preset)
# reads ~4 % low here (its patch flow is smoothed towards zero): it gets 7 %.
METHOD_TOL = {"lk_keyframe": 0.01, "dis_keyframe": 0.02, "ecc_keyframe": 0.01, "lk_pair": 0.05}


@pytest.mark.parametrize("method", FLOW_METHODS)
def test_every_method_measures_the_descent(method):
    r = _descent(method, n_frames=70, vxy=(0.1, 0.0))[50:]
    assert r[:, 5].all()
    assert np.mean(r[:, 0]) == pytest.approx(-0.3, abs=METHOD_TOL[method])


@pytest.mark.parametrize(
    "frame, reason",
    [
        (np.zeros((120, 160), np.uint8), "black"),
        (np.full((120, 160), 128, np.uint8), "uniform"),
        (np.full((120, 160), 255, np.uint8), "over-exposed"),
    ],
)
def test_bad_frames_are_named(frame, reason):
    assert reason in frame_problem(frame)
    est = KeyframeFlow(K)
    for _ in range(3):
        m = est.update(frame, 0.01)
        assert not m.valid and reason in m.reason


def test_noise_only_frames_are_invalid():
    rng = np.random.default_rng(0)
    est = KeyframeFlow(K)
    results = [est.update(rng.integers(0, 256, (120, 160), dtype=np.uint8), 0.01) for _ in range(20)]
    assert not any(m.valid for m in results)
    assert all(m.reason for m in results)


def test_smooth_textureless_frame_has_too_few_features():
    ramp = np.tile(np.linspace(60, 200, 160), (120, 1)).astype(np.uint8)
    m = KeyframeFlow(K).update(ramp, 0.01)
    assert not m.valid and "features" in m.reason


def test_bad_frame_mid_descent_holds_the_last_good_value_and_recovers():
    view = PlaneView(TEXTURE, 0.004, K)
    est = KeyframeFlow(K)
    dt = 0.01
    good = None
    for k in range(80):
        h = 2.0 * math.exp(-0.3 * k * dt)
        frame = np.zeros((120, 160), np.uint8) if 50 <= k < 53 else view.render(np.array([0, 0, h]))
        m = est.update(frame, dt)
        if k == 49:
            good = m
        if 50 <= k < 53:
            assert not m.valid and m.divergence == good.divergence
    assert m.valid and m.divergence == pytest.approx(-0.3, abs=0.02)


def test_wrong_frame_size_is_invalid_not_an_exception():
    m = KeyframeFlow(K).update(np.zeros((10, 10), np.uint8), 0.01)
    assert not m.valid and "does not match" in m.reason


def test_params_validate():
    with pytest.raises(ValueError, match="slope_window"):
        FlowParams(slope_window=1, slope_order=1)
    with pytest.raises(ValueError, match="method"):
        KeyframeFlow(K, "nope")
