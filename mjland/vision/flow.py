"""Optic flow ``x = hdot / h`` and ventral flows from camera frames; pure (OpenCV, no mujoco).

Method (docs/vision.md): a keyframe is held for several frames; its features are
tracked into every new frame (no drift accumulates within a keyframe); the
gyro-derotated correspondences are fitted robustly by the plane-induced homography
(``mjland.vision.plane_motion``), which gives the height ratio ``h / h_key``
exactly. Chaining keyframes gives a low-noise log-height track ``L(t) = log h``;
``x = dL/dt`` and the ventral flows are the slopes of a short causal
least-squares line over the last ``slope_window`` frames. Only past frames are used.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import cv2
import numpy as np

from mjland.vision.intrinsics import Intrinsics
from mjland.vision.matchers import DISMatcher, ECCMatcher, LucasKanadeMatcher, MatchFailed
from mjland.vision.measurement import FlowMeasurement
from mjland.vision.plane_motion import LEVEL_NORMAL, fit_plane_motion, rotation_from_vector

METHODS = ("lk_keyframe", "lk_pair", "dis_keyframe", "ecc_keyframe")


@dataclass(frozen=True)
class FlowParams:
    """Tuning of the estimator; the defaults are the measured best (docs/vision.md)."""

    keyframe_max_frames: int = 40
    keyframe_max_scale: float = 1.15
    keyframe_min_alive: float = 0.5
    slope_window: int = 10
    min_inliers: int = 12
    min_inlier_fraction: float = 0.5
    max_residual_px: float = 1.0
    huber_px: float = 0.3
    ransac_px: float = 1.5
    fit_rotation: bool = True
    reanchor_after_failures: int = 3
    black_level: float = 10.0
    overexposed_level: float = 250.0
    overexposed_fraction: float = 0.5
    min_contrast: float = 4.0

    def __post_init__(self):
        if self.keyframe_max_frames < 1:
            raise ValueError("FlowParams.keyframe_max_frames: must be >= 1")
        if self.slope_window < 2:
            raise ValueError("FlowParams.slope_window: must be >= 2 (a slope needs two samples)")
        if not self.keyframe_max_scale > 1.0:
            raise ValueError("FlowParams.keyframe_max_scale: must be > 1")
        if self.min_inliers < 4:
            raise ValueError("FlowParams.min_inliers: must be >= 4")


def frame_problem(gray: np.ndarray, params: FlowParams = FlowParams()) -> str:
    """Why ``gray`` cannot give flow (black, over-exposed, uniform, non-finite), or ''."""
    if gray.ndim != 2 or gray.size == 0:
        return f"frame is not a 2-D grayscale image (shape {gray.shape})"
    if gray.dtype != np.uint8 and not np.all(np.isfinite(gray)):
        return "frame has non-finite pixels"
    mean, std = cv2.meanStdDev(gray)
    mean, std = float(mean[0, 0]), float(std[0, 0])
    if mean < params.black_level:
        return f"black frame (mean gray {mean:.1f} < {params.black_level})"
    bright = float(np.count_nonzero(gray >= params.overexposed_level)) / gray.size
    if bright > params.overexposed_fraction:
        return f"over-exposed frame ({100 * bright:.0f}% pixels >= {params.overexposed_level:.0f})"
    if std < params.min_contrast:
        return f"uniform frame (gray std {std:.2f} < {params.min_contrast})"
    return ""


def _slope(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Least-squares slopes of the columns of ``y`` against ``t``."""
    tc = t - t.mean()
    return (tc @ (y - y.mean(axis=0))) / (tc @ tc)


def to_gray(frame: np.ndarray) -> np.ndarray:
    """uint8 grayscale view of an RGB or gray frame."""
    if frame.ndim == 3:
        frame = cv2.cvtColor(np.ascontiguousarray(frame), cv2.COLOR_RGB2GRAY)
    if frame.dtype != np.uint8:
        frame = np.clip(np.nan_to_num(frame), 0, 255).astype(np.uint8)
    return frame


class FlowEstimator:
    """Causal estimator: one frame in (plus gyro and plane normal), one FlowMeasurement out."""

    def __init__(
        self, intrinsics: Intrinsics, method: str = "lk_keyframe", params: FlowParams | None = None
    ):
        if method not in METHODS:
            raise ValueError(f"method: got {method!r}; allowed: {', '.join(METHODS)}")
        p = params or FlowParams()
        if method == "lk_pair":
            # The single-pair baseline: re-anchor every frame, slope of two samples.
            p = FlowParams(**{**p.__dict__, "keyframe_max_frames": 1, "slope_window": 2})
        self.intrinsics = intrinsics
        self.method = method
        self.params = p
        self._matcher_factory = {
            "lk_keyframe": LucasKanadeMatcher,
            "lk_pair": LucasKanadeMatcher,
            "dis_keyframe": DISMatcher,
            "ecc_keyframe": ECCMatcher,
        }[method]
        self.reset()

    def reset(self) -> None:
        """Forget keyframe, history and held value."""
        self.matcher = self._matcher_factory()
        self._t_s = 0.0
        self._has_key = False
        self._key_normal = LEVEL_NORMAL
        self._key_rot = np.eye(3)
        self._key_L = 0.0
        self._key_Q = np.zeros(2)
        self._frames_since_key = 0
        self._failures = 0
        self._history: deque = deque(maxlen=self.params.slope_window)
        self._last_gyro = None
        self._held = FlowMeasurement(0.0, valid=False, reason="no measurement yet")

    def _integrate_gyro(self, gyro, dt_s: float) -> None:
        if gyro is None:
            return
        g = np.asarray(gyro, dtype=float)
        mid = g if self._last_gyro is None else 0.5 * (g + self._last_gyro)
        self._last_gyro = g
        # Fixed points rotate opposite to the camera: X_k = exp(-[w] dt) X_{k-1}.
        self._key_rot = rotation_from_vector(-mid * dt_s) @ self._key_rot

    def _invalid(self, reason: str) -> FlowMeasurement:
        h = self._held
        return FlowMeasurement(h.divergence, h.ventral_x, h.ventral_y, valid=False, reason=reason)

    def _anchor(self, gray: np.ndarray, normal: np.ndarray, L: float, Q: np.ndarray) -> None:
        self.matcher.anchor(gray)
        self._has_key = True
        self._key_normal = normal
        self._key_rot = np.eye(3)
        self._key_L, self._key_Q = L, Q
        self._frames_since_key = 0
        self._failures = 0

    def update(
        self,
        frame: np.ndarray,
        dt_s: float,
        gyro_radps: np.ndarray | None = None,
        normal_cam: np.ndarray | None = None,
    ) -> FlowMeasurement:
        """Next frame ``dt_s`` after the previous one; gyro and normal in camera (OpenCV) axes.

        ``gyro_radps`` is the camera's angular rate; ``normal_cam`` the unit vector from
        the camera towards the deck (down), (0, 0, 1) for a level camera. Never raises
        on a bad frame: returns the held value with ``valid=False`` and the reason.
        """
        try:
            return self._update(frame, dt_s, gyro_radps, normal_cam)
        except (cv2.error, np.linalg.LinAlgError, ValueError, FloatingPointError) as exc:
            self._has_key = self._has_key and self._failures < self.params.reanchor_after_failures
            self._failures += 1
            return self._invalid(f"estimator error: {type(exc).__name__}: {str(exc)[:80]}")

    def _update(self, frame, dt_s, gyro_radps, normal_cam) -> FlowMeasurement:
        p = self.params
        self._t_s += float(dt_s)
        self._integrate_gyro(gyro_radps, float(dt_s))
        self._frames_since_key += 1
        normal = LEVEL_NORMAL if normal_cam is None else np.asarray(normal_cam, dtype=float)
        gray = to_gray(np.asarray(frame))
        if gray.shape != (self.intrinsics.height, self.intrinsics.width):
            return self._invalid(
                f"frame {gray.shape[1]}x{gray.shape[0]} does not match intrinsics "
                f"{self.intrinsics.width}x{self.intrinsics.height}"
            )
        problem = frame_problem(gray, p)
        if problem:
            self._fail()
            return self._invalid(problem)
        if not self._has_key:
            try:
                self._anchor(gray, normal, 0.0, np.zeros(2))
            except MatchFailed as exc:
                return self._invalid(str(exc))
            self._history.clear()
            self._history.append((self._t_s, 0.0, 0.0, 0.0))
            return self._invalid("first frame of a new track: no motion yet")
        try:
            key_px, cur_px = self.matcher.match(gray)
        except MatchFailed as exc:
            self._fail()
            return self._invalid(str(exc))
        fit, reason = self._fit(key_px, cur_px)
        if reason:
            self._fail()
            return self._invalid(reason)
        self._failures = 0
        L = self._key_L + math.log(fit.height_ratio)
        Q = self._key_Q + fit.displacement_over_height[:2] / math.sqrt(fit.height_ratio)
        self._history.append((self._t_s, L, Q[0], Q[1]))
        hist = np.array(self._history)
        if len(hist) < 2:
            return self._invalid("one sample: no slope yet")
        slope = _slope(hist[:, 0], hist[:, 1:4])
        n_in = int(fit.inliers.sum())
        inl = fit.inliers
        meas = FlowMeasurement(
            divergence=float(slope[0]),
            ventral_x=float(slope[1]),
            ventral_y=float(slope[2]),
            valid=True,
            inliers=n_in,
            residual=fit.residual_px,
            points=cur_px[inl].astype(np.float32),
            vectors=(cur_px[inl] - key_px[inl]).astype(np.float32),
        )
        if not all(math.isfinite(v) for v in (meas.divergence, meas.ventral_x, meas.ventral_y)):
            self._fail()
            return self._invalid("non-finite fit")
        self._held = meas
        alive = self.matcher.alive_fraction(len(key_px))
        scale = max(fit.height_ratio, 1.0 / fit.height_ratio)
        if (
            self._frames_since_key >= p.keyframe_max_frames
            or scale >= p.keyframe_max_scale
            or alive < p.keyframe_min_alive
        ):
            try:
                self._anchor(gray, normal, L, Q)
            except MatchFailed:
                pass  # keep the old keyframe; tracking may still recover
        return meas

    def _fail(self) -> None:
        self._failures += 1
        if self._failures >= self.params.reanchor_after_failures:
            # The keyframe is no longer trustworthy: start a new track on the next good frame.
            self._has_key = False

    def _fit(self, key_px: np.ndarray, cur_px: np.ndarray):
        p = self.params
        if len(key_px) < p.min_inliers:
            return None, f"too few tracked features ({len(key_px)} < {p.min_inliers})"
        k = self.intrinsics
        rays1 = k.rays(key_px)
        rays2 = k.rays(cur_px) @ self._key_rot  # rows of R^T x2: derotated into keyframe axes
        derot_px = k.pixels(rays2)
        _, mask = cv2.estimateAffinePartial2D(
            key_px.astype(np.float32), derot_px.astype(np.float32),
            method=cv2.RANSAC, ransacReprojThreshold=p.ransac_px, maxIters=200, confidence=0.99,
        )
        if mask is None:
            return None, "robust similarity fit failed"
        mask = mask.reshape(-1).astype(bool)
        if mask.sum() < p.min_inliers or mask.mean() < p.min_inlier_fraction:
            return None, (
                f"tracks do not fit one motion ({int(mask.sum())}/{len(mask)} inliers)"
            )
        fit = fit_plane_motion(
            rays1[mask], rays2[mask], self._key_normal,
            focal_px=k.fx_px, fit_rotation=p.fit_rotation, huber_px=p.huber_px,
        )
        full = np.zeros(len(mask), bool)
        full[np.flatnonzero(mask)[fit.inliers]] = True
        fit = type(fit)(fit.w, fit.rotation, fit.height_ratio, full, fit.residual_px)
        if full.sum() < p.min_inliers:
            return None, f"too few inliers after the plane fit ({int(full.sum())})"
        if not (fit.residual_px <= p.max_residual_px) or not fit.height_ratio > 0:
            return None, f"plane fit residual {fit.residual_px:.2f} px > {p.max_residual_px}"
        return fit, ""
