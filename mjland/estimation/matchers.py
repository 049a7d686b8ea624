"""Keyframe-to-current point correspondences from OpenCV: sparse LK, dense DIS, ECC; pure."""

from __future__ import annotations

from typing import Any, cast

import cv2
import numpy as np


class MatchFailedError(Exception):
    """No usable correspondences for this frame; the message says why."""


#: The strongest min-eigenvalue corner (``cornerMinEigenVal``, block 5, Sobel 3) that white pixel
#: noise makes in a 160 x 120 frame, per DN^2 of its variance: 2.5e-5 to 3.8e-5 at 1-4 DN
#: (tests/estimation/test_feature_tiles.py). A drowned tile's corner must clear it to count as
#: texture; at the floor a tile keeps only its strongest, so noise adds an outlier, not a frame.
NOISE_CORNER_PER_DN2 = 3.5e-5
#: The floor in a noise-free frame (a rendering's dither): about 0.5 DN of noise.
MIN_CORNER_EIGENVALUE = 1e-5
_LAPLACE = np.array([[1, -2, 1], [-2, 4, -2], [1, -2, 1]], np.float32)


def noise_dn(gray: np.ndarray) -> float:
    """The frame's white-noise std (DN): Immerkaer's Laplacian difference, its median for robustness.

    The kernel cancels smooth texture; for white noise its response has std 6 sigma, and the
    median of its magnitude is 0.6745 of that. Sparse strong edges (a marking) do not move it.
    """
    r = cv2.filter2D(gray.astype(np.float32), -1, _LAPLACE)[1:-1, 1:-1]
    return float(np.median(np.abs(r))) / (0.6745 * 6.0)


def _central_mask(shape: tuple[int, int], margin_px: int) -> np.ndarray:
    mask = np.zeros(shape, dtype=np.uint8)
    h, w = shape
    mask[margin_px : h - margin_px, margin_px : w - margin_px] = 255
    return mask


class LucasKanadeMatcher:
    """Shi-Tomasi corners on the keyframe, tracked into each frame by pyramidal LK."""

    accepts_prediction = True

    def __init__(
        self,
        *,
        max_corners: int = 100,
        quality_level: float = 0.01,
        min_distance_px: float = 6.0,
        win_px: int = 13,
        pyr_levels: int = 3,
        min_features: int = 12,
        tiles: tuple[int, int] = (4, 4),
    ):
        self.max_corners = max_corners
        self.tiles = tiles
        self.quality_level = quality_level
        self.min_distance_px = min_distance_px
        self.win = (win_px, win_px)
        self.pyr_levels = pyr_levels
        self.min_features = min_features
        self.criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 30, 1e-3)
        self._key_img: np.ndarray | None = None
        self._key_pts = np.zeros((0, 1, 2), np.float32)
        self._cur_pts = self._key_pts

    def anchor(self, gray: np.ndarray) -> int:
        """Make ``gray`` the keyframe; returns the number of features found."""
        mask = _central_mask(gray.shape, self.win[0] // 2 + 2)
        pts = cv2.goodFeaturesToTrack(
            gray, self.max_corners, self.quality_level, self.min_distance_px, mask=mask, blockSize=5
        )
        pts = self._drowned_tiles(gray, mask, np.zeros((0, 1, 2), np.float32) if pts is None else pts)
        if len(pts) < self.min_features:
            raise MatchFailedError(f"too few features on the keyframe ({len(pts)} < {self.min_features})")
        self._key_pts = pts.astype(np.float32)
        self._cur_pts = self._key_pts.copy()
        self._key_img = gray.copy()
        return len(pts)

    def _drowned_tiles(self, gray: np.ndarray, mask: np.ndarray, pts: np.ndarray) -> np.ndarray:
        """Add corners in the tiles the frame's quality threshold emptied but that hold texture.

        A strong marking (a pad's black and white squares) sets the threshold, ``quality_level``
        times the strongest corner, above every corner of a weak deck texture around it: the
        keyframe's features then sit on the pad alone, a short lever for the scale. A tile whose
        strongest corner is below that threshold but above the camera noise's (estimated from
        the frame) gets its own selection, relative to its own strongest, up to its share of
        ``max_corners``. A frame with no such tile keeps exactly the frame-wide selection.
        """
        rows, cols = self.tiles
        if rows * cols <= 1:
            return pts
        eig = cv2.cornerMinEigenVal(gray, 5, ksize=3)  # as goodFeaturesToTrack(blockSize=5)
        eig[mask == 0] = 0.0
        threshold = self.quality_level * float(eig.max())
        h, w = gray.shape
        bounds = [(slice(i * h // rows, (i + 1) * h // rows), slice(j * w // cols, (j + 1) * w // cols))
                  for i in range(rows) for j in range(cols)]  # fmt: skip
        drowned = [b for b in bounds if float(eig[b].max()) < threshold]
        if not drowned:
            return pts
        floor = max(NOISE_CORNER_PER_DN2 * noise_dn(gray) ** 2, MIN_CORNER_EIGENVALUE)
        free = mask.copy()  # not within min_distance of a corner already taken
        for p in pts.reshape(-1, 2):
            cv2.circle(free, (int(round(p[0])), int(round(p[1]))), int(self.min_distance_px), 0, -1)
        share = max(self.max_corners // (rows * cols), 1)
        found = [pts]
        for ys, xs in drowned:
            tile = np.zeros_like(mask)
            tile[ys, xs] = free[ys, xs]
            top = float(eig[tile > 0].max()) if tile.any() else 0.0
            if not top > floor:
                continue
            quality = max(self.quality_level, floor / top)
            more = cv2.goodFeaturesToTrack(gray, share, quality, self.min_distance_px, mask=tile, blockSize=5)
            if more is not None:
                found.append(more.astype(np.float32))
        return np.concatenate(found) if len(found) > 1 else pts

    def match(
        self, gray: np.ndarray, predicted: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Keyframe and current pixel positions (N x 2) of the tracks still alive.

        ``predicted`` (3 x 3, keyframe pixels to current pixels) warps the keyframe
        before tracking, so each LK window compares patches of the same scale and
        rotation: plain LK, a translation per window, is biased when a keyframe's
        patches have grown or turned by several percent.
        """
        if self._key_img is None or len(self._key_pts) == 0:
            raise MatchFailedError("no keyframe")
        template: Any = self._key_img
        start: Any = self._key_pts
        if predicted is not None:
            h, w = gray.shape
            template = cv2.warpPerspective(
                self._key_img, predicted, (w, h), flags=cv2.INTER_LINEAR,
                borderMode=cv2.BORDER_REPLICATE,
            )
            start = cv2.perspectiveTransform(self._key_pts, predicted)
        # (OpenCV's Python binding takes images here, not prebuilt pyramids.)
        nxt, status, _ = cv2.calcOpticalFlowPyrLK(
            template,
            gray,
            start.astype(np.float32),
            self._cur_pts.copy(),
            winSize=self.win,
            maxLevel=self.pyr_levels,
            criteria=self.criteria,
            flags=cv2.OPTFLOW_USE_INITIAL_FLOW,
        )
        if nxt is None:
            raise MatchFailedError("LK returned no tracks")
        h, w = gray.shape
        p = nxt.reshape(-1, 2)
        ok = (status.reshape(-1) == 1) & np.all(np.isfinite(p), axis=1)
        ok &= (p[:, 0] >= 0) & (p[:, 0] <= w - 1) & (p[:, 1] >= 0) & (p[:, 1] <= h - 1)
        # Failed tracks stay at their last position as the next initial guess.
        self._cur_pts[ok] = nxt[ok]
        return self._key_pts.reshape(-1, 2)[ok].astype(float), p[ok].astype(float)

    def alive_fraction(self, n_alive: int) -> float:
        """Fraction of the keyframe's features still tracked."""
        return n_alive / max(len(self._key_pts), 1)


class DISMatcher:
    """Dense DIS flow from the keyframe, sampled on a grid of textured pixels."""

    def __init__(self, *, stride_px: int = 8, margin_px: int = 8, min_features: int = 12):
        self.dis = cv2.DISOpticalFlow.create(cv2.DISOPTICAL_FLOW_PRESET_FAST)
        self.stride = stride_px
        self.margin = margin_px
        self.min_features = min_features
        self._key: np.ndarray | None = None
        self._grid = np.zeros((0, 2), np.float32)
        self._flow: np.ndarray | None = None

    def anchor(self, gray: np.ndarray) -> int:
        """Make ``gray`` the keyframe; grid points where the gradient is strong enough."""
        h, w = gray.shape
        ys, xs = np.mgrid[self.margin : h - self.margin : self.stride,
                          self.margin : w - self.margin : self.stride]
        gx = cv2.Sobel(gray, cv2.CV_32F, 1, 0, ksize=3)
        gy = cv2.Sobel(gray, cv2.CV_32F, 0, 1, ksize=3)
        mag = cv2.GaussianBlur(np.hypot(gx, gy), (0, 0), 2.0)
        g = mag[ys, xs]
        keep = g > 0.25 * np.median(mag)
        if keep.sum() < self.min_features:
            raise MatchFailedError(f"too few textured grid points ({int(keep.sum())})")
        self._grid = np.column_stack([xs[keep], ys[keep]]).astype(np.float32)
        self._key = gray.copy()
        self._flow = None
        return len(self._grid)

    def match(self, gray: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Keyframe grid points and where DIS moves them in ``gray``."""
        if self._key is None:
            raise MatchFailedError("no keyframe")
        flow = self.dis.calc(self._key, gray, cast(Any, self._flow))  # None: no initial flow
        self._flow = flow
        xi = self._grid[:, 0].astype(int)
        yi = self._grid[:, 1].astype(int)
        cur = self._grid + flow[yi, xi]
        return self._grid.astype(float), cur.astype(float)

    def alive_fraction(self, n_alive: int) -> float:
        """Fraction of grid points still used."""
        return n_alive / max(len(self._grid), 1)


class ECCMatcher:
    """Direct registration: ECC homography from the keyframe, sampled on a grid."""

    def __init__(self, *, iterations: int = 30, eps: float = 1e-5, grid: int = 7):
        self.criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, iterations, eps)
        self.grid_n = grid
        self._key: np.ndarray | None = None
        self._warp = np.eye(3, dtype=np.float32)

    def anchor(self, gray: np.ndarray) -> int:
        """Make ``gray`` the keyframe (float copy); the warp restarts at identity."""
        self._key = gray.astype(np.float32)
        self._warp = np.eye(3, dtype=np.float32)
        h, w = gray.shape
        xs = np.linspace(0.15 * w, 0.85 * w, self.grid_n)
        ys = np.linspace(0.15 * h, 0.85 * h, self.grid_n)
        self._grid = np.array([(x, y) for y in ys for x in xs])
        return len(self._grid)

    def match(self, gray: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Grid points of the keyframe and their images under the registered homography."""
        if self._key is None:
            raise MatchFailedError("no keyframe")
        warp: Any = self._warp.copy()
        try:
            _, warp = cv2.findTransformECC(
                self._key, gray.astype(np.float32), warp, cv2.MOTION_HOMOGRAPHY,
                self.criteria, cast(Any, None), 3,  # no mask (OpenCV's stubs want an array)
            )
        except cv2.error as exc:
            raise MatchFailedError(f"ECC did not converge ({str(exc).splitlines()[-1][:60]})") from None
        self._warp = warp
        g = np.column_stack([self._grid, np.ones(len(self._grid))]) @ warp.astype(float).T
        return self._grid.copy(), g[:, :2] / g[:, 2:3]

    def alive_fraction(self, n_alive: int) -> float:
        """All grid points always exist."""
        return 1.0
