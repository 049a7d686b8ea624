"""``KeyframeFlow``: the keyframe tracker that turns frames into ``x = hdot / h`` and ventral flows.

The method is described in the package docstring (``mjland.estimation.flow``) and docs/vision.md.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from dataclasses import replace
from functools import partial
from typing import Any

import cv2
import numpy as np

from mjland.config.choices import FLOW_METHODS as METHODS
from mjland.estimation.flow.frames import frame_problem, to_gray
from mjland.estimation.flow.params import FlowParams, KeyframeObservation
from mjland.estimation.flow.slope import causal_slope
from mjland.estimation.intrinsics import Intrinsics
from mjland.estimation.matchers import DISMatcher, ECCMatcher, LucasKanadeMatcher, MatchFailedError
from mjland.estimation.plane_motion import (
    LEVEL_NORMAL,
    fit_plane_motion,
    fit_plane_normal,
    rotation_from_vector,
)
from mjland.types import FlowMeasurement


def _ventral_increment(tr, fit) -> np.ndarray:
    """Camera displacement since the keyframe over the mean height, in current image axes."""
    return (tr.rot @ fit.displacement_over_height)[:2] / math.sqrt(fit.height_ratio)


class _Track:
    """One keyframe: its matcher, attitude, rotation since, and offset in the log-height chain."""

    def __init__(self, matcher, normal: np.ndarray, L0: float, Q0: np.ndarray, serial: int):
        self.matcher = matcher
        self.serial = serial
        self.normal = normal
        self.rot = np.eye(3)
        self.L0 = L0
        self.Q0 = Q0
        self.age = 0
        self.last_w: np.ndarray | None = None
        self.normal_fit: tuple[np.ndarray, np.ndarray, float] | None = None  # m, info, ln ratio
        self.offsets: list[tuple[float, float, float]] = []


class KeyframeFlow:
    """Causal estimator: one frame in (plus gyro and plane normal), one FlowMeasurement out."""

    def __init__(
        self, intrinsics: Intrinsics, method: str = "lk_keyframe", params: FlowParams | None = None
    ):
        if method not in METHODS:
            raise ValueError(f"method: got {method!r}; allowed: {', '.join(METHODS)}")
        p = params or FlowParams()
        if method == "lk_pair":
            # The single-pair baseline: a new keyframe every frame, slope of two samples.
            p = replace(
                p, keyframe_max_frames=1, handover_frames=0, slope_window=2, slope_order=1
            )
        self.intrinsics = intrinsics
        self._k = intrinsics.matrix
        self._k_inv = np.linalg.inv(self._k)
        self.method = method
        self.params = p
        tiles = (p.feature_tiles, p.feature_tiles)
        lk = partial(LucasKanadeMatcher, pyr_levels=p.lk_pyramid_levels, tiles=tiles)
        factories: dict[str, Callable[[], Any]] = {
            "lk_keyframe": lk,
            "lk_pair": lk,
            "dis_keyframe": DISMatcher,
            "ecc_keyframe": ECCMatcher,
        }
        self._matcher_factory = factories[method]
        self.reset()

    def reset(self) -> None:
        """Forget keyframes, history and the held value."""
        self._t_s = 0.0
        self._primary: _Track | None = None
        self._candidate: _Track | None = None
        self._failures = 0
        self._history: deque = deque(maxlen=self.params.slope_window)
        self._last_gyro: np.ndarray | None = None
        self._held = FlowMeasurement(0.0, valid=False, reason="no measurement yet")
        self._serial = 0
        self._chain = [0, 0]  # serial of the chain's first keyframe, frames since
        self.observations: list[KeyframeObservation] = []
        self.chain_observation: KeyframeObservation | None = None
        self.normal_observations: list[tuple[np.ndarray, np.ndarray, float]] = []

    @property
    def keyframe_age(self) -> int:
        """Frames since the keyframe in use was taken (0 without one)."""
        return 0 if self._primary is None else self._primary.age

    @property
    def keyframes(self) -> tuple[int, ...]:
        """Serials of the keyframes alive (the one in use, and a candidate during a handover)."""
        return tuple(tr.serial for tr in (self._primary, self._candidate) if tr is not None)

    def integrate_gyro(self, gyro_radps: np.ndarray, dt_s: float) -> None:
        """Add ``dt_s`` of camera rotation (rate in OpenCV camera axes) to the keyframes' derotation.

        ``update`` calls this with its own gyro; call it directly between frames when
        frames come slower than the gyro (trapezoidal rule on consecutive samples).
        """
        g = np.asarray(gyro_radps, dtype=float)
        mid = g if self._last_gyro is None else 0.5 * (g + self._last_gyro)
        self._last_gyro = g
        # Fixed points rotate opposite to the camera: X_k = exp(-[w] dt) X_{k-1}.
        step = rotation_from_vector(-mid * float(dt_s))
        for tr in (self._primary, self._candidate):
            if tr is not None:
                tr.rot = step @ tr.rot

    def _invalid(self, reason: str) -> FlowMeasurement:
        h = self._held
        return FlowMeasurement(h.divergence, h.ventral_x, h.ventral_y, valid=False, reason=reason)

    def _new_track(self, gray, normal, L0: float, Q0: np.ndarray) -> _Track:
        matcher = self._matcher_factory()
        matcher.anchor(gray)
        self._serial += 1
        self.observations.append(KeyframeObservation(self._serial, 0, 0.0))
        return _Track(matcher, normal, L0, Q0, self._serial)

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
        ``observations`` then lists this frame's keyframe measurements (a new keyframe
        with age 0), also on frames whose rate is not yet valid; ``chain_observation``
        is the chained log-height track ``L`` as one "keyframe" that restarts (a new
        serial, age 0) only when the track is lost.
        """
        self.observations = []
        self.chain_observation = None
        self.normal_observations = []
        try:
            return self._update(frame, dt_s, gyro_radps, normal_cam)
        except (cv2.error, np.linalg.LinAlgError, ValueError, FloatingPointError) as exc:
            self._fail()
            return self._invalid(f"estimator error: {type(exc).__name__}: {str(exc)[:80]}")

    def _update(self, frame, dt_s, gyro_radps, normal_cam) -> FlowMeasurement:
        p = self.params
        self._t_s += float(dt_s)
        if gyro_radps is not None:
            self.integrate_gyro(gyro_radps, dt_s)
        for tr in (self._primary, self._candidate):
            if tr is not None:
                tr.age += 1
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
        if self._primary is None:
            try:
                self._primary = self._new_track(gray, normal, 0.0, np.zeros(2))
            except MatchFailedError as exc:
                return self._invalid(str(exc))
            self._candidate = None
            self._history.clear()
            self._history.append((self._t_s, 0.0, 0.0, 0.0))
            self._chain = [self._primary.serial, 0]
            self.chain_observation = KeyframeObservation(self._primary.serial, 0, 0.0)
            return self._invalid("first frame of a new track: no motion yet")
        fit, key_px, cur_px, reason = self._track(self._primary, gray)
        if reason and self._candidate is not None and self._candidate.offsets:
            # The old keyframe failed during the overlap: hand over now.
            self._promote()
            fit, key_px, cur_px, reason = self._track(self._primary, gray)
        if reason:
            self._fail()
            return self._invalid(reason)
        self._failures = 0
        P = self._primary
        lnr = math.log(fit.height_ratio)
        self.observations.append(KeyframeObservation(P.serial, P.age, lnr, int(fit.inliers.sum())))
        q = _ventral_increment(P, fit)
        L, Q = P.L0 + lnr, P.Q0 + q
        self._history.append((self._t_s, L, Q[0], Q[1]))
        self._chain[1] += 1
        self.chain_observation = KeyframeObservation(
            self._chain[0], self._chain[1], L, int(fit.inliers.sum())
        )
        hist = np.array(self._history)
        slope = causal_slope(hist[:, 0], hist[:, 1:4], self.params.slope_order)
        inl = fit.inliers
        meas = FlowMeasurement(
            divergence=float(slope[0]),
            ventral_x=float(slope[1]),
            ventral_y=float(slope[2]),
            valid=True,
            inliers=int(inl.sum()),
            residual=fit.residual_px,
            points=cur_px[inl].astype(np.float32),
            vectors=(cur_px[inl] - key_px[inl]).astype(np.float32),
        )
        if not all(math.isfinite(v) for v in (meas.divergence, meas.ventral_x, meas.ventral_y)):
            self._fail()
            return self._invalid("non-finite fit")
        self._held = meas
        self._renew(gray, normal, fit, len(key_px), L, Q)
        return meas

    def _track(self, tr: _Track, gray):
        try:
            warp = self.params.prewarp and getattr(tr.matcher, "accepts_prediction", False)
            if warp and tr.last_w is not None:
                key_px, cur_px = tr.matcher.match(gray, self._predicted_warp(tr))
            else:
                key_px, cur_px = tr.matcher.match(gray)
        except MatchFailedError as exc:
            return None, None, None, str(exc)
        fit, reason = self._fit(tr, key_px, cur_px)
        if fit is not None:
            tr.last_w = fit.w
        return fit, key_px, cur_px, reason

    def _predicted_warp(self, tr: _Track) -> np.ndarray:
        """Keyframe to current pixels: the gyro's rotation and the last frame's plane motion."""
        w = tr.last_w if tr.last_w is not None else np.zeros(3)  # no motion fitted yet
        plane = np.eye(3) + np.outer(w, tr.normal / np.linalg.norm(tr.normal))
        return self._k @ tr.rot @ plane @ self._k_inv

    def _renew(self, gray, normal, fit, n_alive: int, L: float, Q: np.ndarray) -> None:
        """Keyframe management: start a candidate, collect its offsets, hand over."""
        p = self.params
        P, C = self._primary, self._candidate
        if C is not None:
            cfit, _, _, reason = self._track(C, gray)
            if not reason:
                lnr = math.log(cfit.height_ratio)
                self.observations.append(
                    KeyframeObservation(C.serial, C.age, lnr, int(cfit.inliers.sum()))
                )
                q = _ventral_increment(C, cfit)
                C.offsets.append((L - lnr, Q[0] - q[0], Q[1] - q[1]))
            if C.age >= p.handover_frames and C.offsets:
                self._promote()
            return
        assert P is not None  # a frame is only fitted on a keyframe
        scale = max(fit.height_ratio, 1.0 / fit.height_ratio)
        if (
            P.age >= p.keyframe_max_frames - p.handover_frames
            or scale >= p.keyframe_max_scale
            or P.matcher.alive_fraction(n_alive) < p.keyframe_min_alive
        ):
            if P.normal_fit is not None:
                # The keyframe at its largest motion: its normal, in current camera axes.
                m, info, lnr = P.normal_fit
                self.normal_observations.append((P.rot @ m, P.rot @ info @ P.rot.T, lnr))
            try:
                C = self._new_track(gray, normal, L, Q)
            except MatchFailedError:
                return  # keep the old keyframe; a later frame may have more texture
            C.offsets.append((L, Q[0], Q[1]))
            if p.handover_frames == 0:
                self._primary, self._candidate = C, None
            else:
                self._candidate = C

    def _promote(self) -> None:
        """The candidate becomes the keyframe; its offset is the mean over the later overlap."""
        C = self._candidate
        assert C is not None
        late = C.offsets[len(C.offsets) // 2 :]
        off = np.mean(np.array(late), axis=0)
        C.L0, C.Q0 = float(off[0]), off[1:3].copy()
        self._primary, self._candidate = C, None

    def _fail(self) -> None:
        self._failures += 1
        if self._failures >= self.params.reanchor_after_failures:
            # The keyframe is no longer trustworthy: start a new track on the next good frame.
            self._primary = self._candidate = None

    def _fit(self, tr: _Track, key_px: np.ndarray, cur_px: np.ndarray):
        p = self.params
        if len(key_px) < p.min_inliers:
            return None, f"too few tracked features ({len(key_px)} < {p.min_inliers})"
        k = self.intrinsics
        rays1 = k.rays(key_px)
        rays2 = k.rays(cur_px) @ tr.rot  # rows of R^T x2: derotated into keyframe axes
        derot_px = k.pixels(rays2)
        _, found = cv2.estimateAffinePartial2D(
            key_px.astype(np.float32), derot_px.astype(np.float32),
            method=cv2.RANSAC, ransacReprojThreshold=p.ransac_px, maxIters=200, confidence=0.99,
        )
        mask = np.zeros(len(key_px), bool) if found is None else np.asarray(found).reshape(-1).astype(bool)
        if not self._consensus(mask):
            # A plane's motion is a homography: a tilted deck under a large drift bends the
            # similarity's straight lines by more than the RANSAC threshold (docs/vision.md).
            _, found = cv2.findHomography(
                key_px.astype(np.float32), derot_px.astype(np.float32),
                cv2.RANSAC, p.ransac_px, maxIters=200, confidence=0.99,
            )
            if found is not None:
                mask = np.asarray(found).reshape(-1).astype(bool)
        if not self._consensus(mask):
            return None, f"tracks do not fit one motion ({int(mask.sum())}/{len(mask)} inliers)"
        fit_rot = (self._last_gyro is None) if p.fit_rotation is None else p.fit_rotation
        fit = fit_plane_motion(
            rays1[mask], rays2[mask], tr.normal,
            focal_px=k.fx_px, fit_rotation=fit_rot, huber_px=p.huber_px,
        )
        full = np.zeros(len(mask), bool)
        full[np.flatnonzero(mask)[fit.inliers]] = True
        fit = replace(fit, inliers=full)
        if full.sum() < p.min_inliers:
            return None, f"too few inliers after the plane fit ({int(full.sum())})"
        if not (fit.residual_px <= p.max_residual_px) or not fit.height_ratio > 0:
            return None, f"plane fit residual {fit.residual_px:.2f} px > {p.max_residual_px}"
        if p.estimate_normal:
            # (A fitted residual rotation, e.g. the deck's own turn, is taken out first.)
            r2 = rays2[full] @ fit.rotation if fit_rot else rays2[full]
            tr.normal_fit = self._normal_fit(rays1[full], r2, tr.normal, fit.w)
        return fit, ""

    def _consensus(self, mask: np.ndarray) -> bool:
        p = self.params
        return bool(mask.sum() >= p.min_inliers and mask.mean() >= p.min_inlier_fraction)

    def _normal_fit(self, rays1, rays2, normal, w):
        """Alternate the normal's and the motion's least squares twice (w was fitted on the old normal)."""
        out = None
        for _ in range(2):
            res = fit_plane_normal(rays1, rays2, w)
            if res is None:
                return out
            m, info = res
            out = (m, info, math.log(max(1.0 + float(m @ w), 1e-9)))
            pm = fit_plane_motion(rays1, rays2, m, focal_px=self.intrinsics.fx_px, fit_rotation=False,
                                  huber_px=self.params.huber_px)
            w = pm.w
        return out
