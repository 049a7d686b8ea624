"""A strong marking does not drown a weak deck texture's corners, and camera noise adds none."""

import math

import cv2
import numpy as np
import pytest
from purity import heavy_imports

from mjland.bench.fixtures.synthetic_view import multiscale_texture
from mjland.estimation.matchers import LucasKanadeMatcher, noise_dn

RNG = np.random.default_rng(5)
H, W = 120, 160
# The central 40 x 40 px: a checkerboard of 10 px squares, the contrast of a printed pad.
PAD = (slice(40, 80), slice(60, 100))


def _frame(deck_contrast_dn: float, noise: float) -> np.ndarray:
    """A low-contrast deck texture, the pad at the centre, white noise of ``noise`` DN."""
    # (Smoothed: a deck's grain is smooth at the pixel scale, the noise is not.)
    tex = cv2.GaussianBlur(multiscale_texture(256, seed=11)[:H, :W].astype(np.float32), (0, 0), 2.0) - 128.0
    img = 128.0 + tex * (deck_contrast_dn / tex.std())
    yy, xx = np.mgrid[0:40, 0:40]
    img[PAD] = np.where(((yy // 10) + (xx // 10)) % 2 == 0, 20.0, 235.0)
    return np.clip(img + RNG.normal(0.0, noise, img.shape), 0, 255).astype(np.uint8)


def _off_pad(matcher: LucasKanadeMatcher) -> int:
    p = matcher._key_pts.reshape(-1, 2)
    on = (p[:, 1] >= 34) & (p[:, 1] < 86) & (p[:, 0] >= 54) & (p[:, 0] < 106)  # the pad and its blur
    return int((~on).sum())


def test_the_tile_selection_imports_no_mujoco():
    assert not heavy_imports("mjland.estimation.matchers")


@pytest.mark.parametrize("sigma", [1.0, 2.0, 4.0])
def test_the_noise_estimate_reads_the_noise_through_a_texture_and_a_marking(sigma):
    est = noise_dn(_frame(6.0, sigma))
    assert est == pytest.approx(sigma, rel=0.2)


def test_a_weak_deck_texture_beside_a_pad_keeps_its_corners():
    g = _frame(6.0, 2.0)
    one_tile = LucasKanadeMatcher(tiles=(1, 1))
    one_tile.anchor(g)
    tiled = LucasKanadeMatcher()
    tiled.anchor(g)
    # One threshold for the frame (1 % of the pad's corners) leaves the deck nothing.
    assert _off_pad(one_tile) <= 2
    assert _off_pad(tiled) >= 30
    assert len(tiled._key_pts) <= 2 * tiled.max_corners


@pytest.mark.parametrize("sigma", [1.0, 2.0, 4.0])
def test_noise_alone_beside_a_pad_adds_next_to_no_corner(sigma):
    # A flat deck: its tiles' strongest "corners" are the camera noise's, at most at the floor,
    # where a tile keeps only its strongest (a RANSAC outlier or two, not a drowned frame).
    m = LucasKanadeMatcher()
    m.anchor(_frame(0.0, sigma))
    assert _off_pad(m) <= 2


def test_a_frame_without_a_marking_selects_as_one_threshold_does():
    # Every tile holds corners above the frame's threshold: nothing to add, the same features.
    g = _frame(40.0, 2.0)
    g[PAD] = g[(slice(0, 40), slice(0, 40))]
    a, b = LucasKanadeMatcher(tiles=(1, 1)), LucasKanadeMatcher()
    a.anchor(g)
    b.anchor(g)
    np.testing.assert_array_equal(a._key_pts, b._key_pts)


def test_the_added_corners_track():
    # The keyframe and a frame shifted by (1.5, -1) px: the deck's added corners move with it.
    g = _frame(6.0, 0.5)
    m = LucasKanadeMatcher()
    m.anchor(g)
    shift = np.float32([[1, 0, 1.5], [0, 1, -1.0]])
    shifted = cv2.warpAffine(g, shift, (W, H), borderMode=cv2.BORDER_REFLECT)
    key, cur = m.match(shifted)
    d = cur - key
    good = np.hypot(d[:, 0] - 1.5, d[:, 1] + 1.0) < 0.3
    assert good.sum() >= 0.8 * len(d) and len(d) >= 0.9 * len(m._key_pts)
    assert math.isfinite(float(np.median(d[:, 0])))


@pytest.mark.render
@pytest.mark.parametrize("h0_m", [5.0, 1.0])
def test_a_descent_over_the_pad_on_a_weak_deck_texture_is_measured(h0_m):
    # The `grain` deck around the ArUco pad, 2 DN of noise, x = -0.3 1/s with a 0.2 m/s drift.
    # With one threshold for the frame the pad's corners alone were kept: x's spread was
    # 0.021 1/s from 5 m, and from 1 m half the frames had too few features.
    from mjland.bench.fixtures.posed_scene import PosedScene
    from mjland.config import PlatformConfig
    from mjland.estimation.flow import KeyframeFlow
    from mjland.sensing.camera import Camera

    rig = PosedScene(platform=PlatformConfig(marking="aruco", texture="grain", texture_seed=1234))
    rng = np.random.default_rng(0)
    with Camera(rig.model, W, H, occluder="deck") as cam:
        est = KeyframeFlow(cam.intrinsics)
        out = []
        for k in range(80):
            t = 0.01 * k
            rig.pose(h0_m * math.exp(-0.3 * t), xy_m=(0.8 + 0.2 * t, 0.3))
            g = cam.render_gray(rig.data).astype(np.float32)
            out.append(est.update(np.clip(g + rng.normal(0.0, 2.0, g.shape), 0, 255).astype(np.uint8), 0.01,
                                  np.zeros(3)))
    assert all(m.valid for m in out[2:]), {m.reason for m in out[2:] if not m.valid}
    x = np.array([m.divergence for m in out[45:]])
    assert abs(x.mean() + 0.3) < 0.005 and x.std() < 0.006


def test_the_tiles_are_a_flow_parameter_and_a_config_key():
    from mjland.config import Config
    from mjland.estimation.flow import FlowParams, KeyframeFlow
    from mjland.estimation.intrinsics import Intrinsics

    k = Intrinsics.from_fovy(60.0, W, H)
    assert KeyframeFlow(k)._matcher_factory().tiles == (4, 4)
    assert KeyframeFlow(k, params=FlowParams(feature_tiles=1))._matcher_factory().tiles == (1, 1)
    assert Config().sensor.vision.feature_tiles == FlowParams().feature_tiles
    with pytest.raises(ValueError, match="feature_tiles"):
        FlowParams(feature_tiles=0)
