"""The landing pad's pose from one grey frame: its ArUco markers, their edges, one PnP over all; pure.

``PadPoseEstimator(layout, intrinsics).estimate(gray)`` returns the camera's pose relative
to the pad (``PadPose``), or None when no marker of the pad is readable. It knows the
pad's layout (``mjland.sim.deck_marking.PadLayout``, the pad's drawing) and the camera's
intrinsics (``mjland.vision.camera.Camera.intrinsics``); never the scene's truth.

1. **Detection** (``cv2.aruco.ArucoDetector``). OpenCV's detector drops a candidate that
   holds an identified marker, so a nested pad shows only its innermost readable marker
   per pass; the estimator paints each identified marker over with the light around it and
   detects again where its host must be, until no new marker of the pad appears
   ("peeling": the outer marker then reads as drawn). It accepts the dictionary's one
   correctable bit (an inner marker too small to resolve is a grey blot on its host's four
   central cells) and only the pad's ids; the quads OpenCV rejects get a second reading
   (``_read_candidate``) that skips the cells an inner marker covers.
2. **Corners from edges.** The detector's corners (sub-pixel refined) sit inside a small
   marker by a fraction of a pixel, so it reads too far away. Each of the four outer edges
   is found instead: along the edge, the intensity profile across it (its dark border
   inside, the light quiet zone outside, both plain there) gives the edge's position as the
   centroid of its gradient, a line is fitted through those points, and the corners are the
   lines' intersections. At 10 m the pad's centre comes out 0.09 cm off in camera axes
   instead of 7.7 cm (medians, docs/deck_marking.md).
3. **Pose.** Markers below ``min_side_px`` are dropped (their corners are too coarse:
   measured, docs/deck_marking.md); the corners of all the others, with their known pad-frame
   positions, go into one planar PnP (``SOLVEPNP_IPPE``, then Levenberg-Marquardt on the
   reprojection error). A marker whose corners the fused pose misses by more than
   ``max_marker_rms_px`` is dropped and the pose solved again.

Axes: the pad frame of ``mjland.sim.deck_marking`` (origin at the pad's centre on its
surface, z up its normal); the camera's axes are OpenCV's (x right, y down, z forward),
as ``mjland.vision.camera`` uses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from mjland.sim.deck_marking import PadLayout
from mjland.vision.intrinsics import Intrinsics


@dataclass(frozen=True)
class PadPoseParams:
    """What the estimator accepts: the smallest marker, the worst marker fit, the edge search."""

    # A marker of fewer pixels per side is not used: below ~18 px its corners put the camera
    # several per cent of its height off (docs/deck_marking.md, "Accuracy by marker size").
    min_side_px: float = 18.0
    # A marker whose corners the fused pose misses by more (rms, px) is an outlier.
    max_marker_rms_px: float = 1.0
    # Half-width of the profile across an edge, in the marker's cells (clipped to 1-4 px): it
    # must stay inside the plain band either side of the edge (deck_marking.PLAIN_EDGE_CELLS).
    edge_window_cells: float = 0.5
    # At most this many passes of detect-and-paint-over (the pad's nesting depth is enough).
    max_passes: int = 4
    # Corners from the markers' edges; False keeps OpenCV's (sub-pixel) corners, for comparison.
    edge_corners: bool = True

    def __post_init__(self):
        for name in ("min_side_px", "max_marker_rms_px", "edge_window_cells"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"PadPoseParams.{name}: expected a number > 0, got {v!r}")
        if isinstance(self.max_passes, bool) or not isinstance(self.max_passes, int) or self.max_passes < 1:
            raise ValueError(f"PadPoseParams.max_passes: expected an integer >= 1, got {self.max_passes!r}")
        if not isinstance(self.edge_corners, bool):
            raise ValueError(f"PadPoseParams.edge_corners: expected true or false, got {self.edge_corners!r}")


@dataclass(frozen=True)
class MarkerSighting:
    """One marker of the pad found in a frame: its id, its 4 corners (px, ArUco's order), its mean side px."""

    marker_id: int
    corners_px: np.ndarray
    side_px: float


@dataclass(frozen=True)
class PadPose:
    """The camera relative to the pad, from one frame.

    ``position_m``: the camera's centre from the pad's centre, in pad axes (m; z is its
    height above the pad's plane). ``rotation``: pad axes to camera axes (3 x 3;
    ``X_cam = rotation @ X_pad + translation``). ``normal_camera``: the pad's (the
    deck's) unit normal in camera axes, pointing from the camera to the deck.
    ``reprojection_rms_px``: rms distance of the used corners from their reprojection.
    ``marker_ids``: the markers used, ``seen_ids``: all the pad's markers found.
    """

    position_m: np.ndarray
    rotation: np.ndarray
    translation_m: np.ndarray
    normal_camera: np.ndarray
    reprojection_rms_px: float
    marker_ids: tuple[int, ...]
    seen_ids: tuple[int, ...]


def _side_px(q: np.ndarray) -> float:
    return float(np.mean(np.linalg.norm(q - np.roll(q, -1, axis=0), axis=1)))


def refine_corners(
    gray: np.ndarray, corners_px: np.ndarray, cells: int, window_cells: float = 0.5
) -> np.ndarray | None:
    """A dark square marker's 4 corners from its outer edges (see the module); None if an edge is not found.

    ``gray``: float32 image; ``corners_px``: 4 x 2 initial corners (any order around the
    square); ``cells``: cells across the marker (its border cells included).
    """
    q = np.asarray(corners_px, dtype=float).reshape(4, 2)
    centre = q.mean(axis=0)
    cell = _side_px(q) / cells
    w = float(np.clip(window_cells * cell, 1.0, 4.0))
    offsets = np.arange(-w, w + 1e-9, 0.25)
    mid = 0.5 * (offsets[1:] + offsets[:-1])
    lines = []
    for i in range(4):
        a, b = q[i], q[(i + 1) % 4]
        length = float(np.linalg.norm(b - a))
        if length < 3.0:
            return None
        d = (b - a) / length
        n = np.array([-d[1], d[0]])
        if n @ (0.5 * (a + b) - centre) < 0:
            n = -n  # outward: from the dark border to the light around it
        # Points along the edge, clear of the corners (the profile there crosses the other edge).
        t = np.linspace(0.15, 0.85, max(4, int(0.7 * length)))
        base = a[None, :] + t[:, None] * (b - a)[None, :]
        pts = base[:, None, :] + offsets[None, :, None] * n[None, None, :]
        xs = pts[..., 0].astype(np.float32)
        ys = pts[..., 1].astype(np.float32)
        prof = cv2.remap(gray, xs, ys, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE).astype(float)
        grad = np.clip(np.diff(prof, axis=1), 0.0, None)  # dark inside to light outside
        mass = grad.sum(axis=1)
        ok = mass > 1e-6
        if ok.sum() < 3:
            return None
        s = (grad[ok] * mid[None, :]).sum(axis=1) / mass[ok]
        edge = base[ok] + s[:, None] * n[None, :]
        m = edge.mean(axis=0)
        _, _, vt = np.linalg.svd(edge - m)
        normal = np.array([-vt[0][1], vt[0][0]])
        lines.append((normal, float(normal @ m)))
    out = np.empty((4, 2))
    for i in range(4):
        (n1, c1), (n2, c2) = lines[(i + 3) % 4], lines[i]  # corner i joins edges i-1 and i
        a_mat = np.array([n1, n2])
        if abs(np.linalg.det(a_mat)) < 1e-6:
            return None
        out[i] = np.linalg.solve(a_mat, np.array([c1, c2]))
    if np.max(np.linalg.norm(out - q, axis=1)) > max(2.0, cell):
        return None  # the edges moved a corner by more than a cell: not this marker's edges
    return out


class PadPoseEstimator:
    """The camera's pose relative to the pad, frame by frame (stateless between frames)."""

    def __init__(self, layout: PadLayout, intrinsics: Intrinsics, params: PadPoseParams | None = None):
        self.layout = layout
        self.intrinsics = intrinsics
        self.params = PadPoseParams() if params is None else params
        self._k = intrinsics.matrix
        self._corners_m = {m.marker_id: m.corners_m() for m in layout.markers}
        dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, layout.dictionary))
        det = cv2.aruco.DetectorParameters()
        det.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
        det.errorCorrectionRate = 1.0  # the dictionary's correctable bits (one for 4x4_50)
        self._detector = cv2.aruco.ArucoDetector(dictionary, det)
        self._bits = {
            m.marker_id: cv2.aruco.Dictionary.getBitsFromByteList(
                dictionary.bytesList[m.marker_id : m.marker_id + 1], dictionary.markerSize
            ).astype(bool)
            for m in layout.markers
        }
        self._checked = {m.marker_id: _uncovered_cells(layout, m) for m in layout.markers}

    def detect(self, gray: np.ndarray) -> list[MarkerSighting]:
        """The pad's markers in ``gray`` (H x W uint8), corners from their edges, largest first."""
        img = np.asarray(gray)
        if img.ndim != 2 or img.dtype != np.uint8:
            raise ValueError(f"PadPoseEstimator: expected an H x W uint8 frame, got {img.dtype} {img.shape}")
        work = img.copy()
        found: dict[int, np.ndarray] = {}
        regions: list[tuple[int, int, int, int] | None] = [None]  # None: the whole frame
        for _ in range(self.params.max_passes):
            new: list[int] = []
            for roi in regions:
                x0, y0, x1, y1 = (0, 0, img.shape[1], img.shape[0]) if roi is None else roi
                corners, ids, rejected = self._detector.detectMarkers(work[y0:y1, x0:x1])
                hits = (
                    []
                    if ids is None
                    else [
                        (int(i), c.reshape(4, 2).astype(float))
                        for c, i in zip(corners, ids.ravel(), strict=True)
                    ]
                )
                # A second reading of the candidates OpenCV rejected (see _read_candidate).
                hits += [
                    h
                    for h in (self._read_candidate(work[y0:y1, x0:x1], r.reshape(4, 2)) for r in rejected)
                    if h is not None
                ]
                for mid, q in hits:
                    q = q + (x0, y0)
                    if mid in self._corners_m and mid not in found:
                        found[mid] = q
                        new.append(mid)
                    _paint_over(work, q)
            # The next pass looks only where a new marker's host must be (its layout says where).
            regions = [r for r in (self._host_region(mid, found, img.shape) for mid in new) if r is not None]
            if not regions:
                break
        grey_f = img.astype(np.float32)
        out = []
        for mid, q in found.items():
            refined = None
            if self.params.edge_corners:
                refined = refine_corners(grey_f, q, self.layout.cells, self.params.edge_window_cells)
            q2 = q if refined is None else refined
            out.append(MarkerSighting(mid, q2, _side_px(q2)))
        out.sort(key=lambda s: -s.side_px)
        return out

    def _read_candidate(self, image: np.ndarray, quad: np.ndarray) -> tuple[int, np.ndarray] | None:
        """(id, corners in ArUco's order) when a quad OpenCV rejected reads as one of the pad's markers.

        OpenCV samples a marker at 4 px per cell and thresholds it as a whole (Otsu), so a
        20 px marker (3.3 px cells) whose centre holds a nested marker too small to resolve
        (a grey blot) often fails its reading. Here the quad is resampled at 8 px per cell,
        each cell's mean over its central half is compared with the midpoint between its
        border's dark level and its brightest cell, and the bits must equal the marker's exactly
        (in one of the 4 rotations), the border all dark; the cells an inner marker of
        the layout covers are not read.
        """
        q = np.asarray(quad, dtype=np.float32).reshape(4, 2)
        side = _side_px(q)
        if side < 0.9 * self.params.min_side_px:
            return None
        n = self.layout.cells
        k = 8  # px per cell
        dst = np.array([[0, 0], [n * k, 0], [n * k, n * k], [0, n * k]], np.float32)
        warped = cv2.warpPerspective(
            image, cv2.getPerspectiveTransform(q, dst), (n * k, n * k), flags=cv2.INTER_LINEAR
        )
        cells = warped.reshape(n, k, n, k)[:, k // 4 : 3 * k // 4, :, k // 4 : 3 * k // 4].mean(axis=(1, 3))
        border = np.ones((n, n), bool)
        border[1:-1, 1:-1] = False
        black = float(np.median(cells[border]))
        inner = cells[1:-1, 1:-1]
        white = float(inner.max())
        if white - black < 40.0:
            return None  # no contrast: not a marker
        threshold = 0.5 * (black + white)
        if np.any(cells[border] > threshold):
            return None
        bits = inner > threshold
        for mid, want in self._bits.items():
            check = self._checked[mid]
            for r in range(4):
                if np.array_equal(np.rot90(want, r)[np.rot90(check, r)], bits[np.rot90(check, r)]):
                    # rot90 turns the marker's top-left to the quad's corner (4 - r) % 4. The
                    # contour's corners refined as OpenCV refines those it reads (CORNER_REFINE_SUBPIX).
                    win = int(max(1, min(5, round(0.3 * side / n))))
                    ref = cv2.cornerSubPix(
                        image,
                        q.reshape(-1, 1, 2).copy(),
                        (win, win),
                        (-1, -1),
                        (cv2.TERM_CRITERIA_MAX_ITER | cv2.TERM_CRITERIA_EPS, 30, 0.1),
                    )
                    return mid, np.roll(ref.reshape(4, 2).astype(float), -((4 - r) % 4), axis=0)
        return None

    def _host_region(
        self, marker_id: int, found: dict[int, np.ndarray], shape
    ) -> tuple[int, int, int, int] | None:
        """The frame's box (x0, y0, x1, y1) where the smallest marker around ``marker_id`` must lie.

        None when there is none, it is found already, or it cannot lie wholly in the frame
        (the detector reads only whole markers). The box is the host, mapped by the
        homography of the found marker's corners, with two of its cells around it.
        """
        inner = self.layout.marker(marker_id)
        hosts = [
            m
            for m in self.layout.markers
            if m.size_m > inner.size_m
            and max(abs(inner.centre_m[0] - m.centre_m[0]), abs(inner.centre_m[1] - m.centre_m[1]))
            < 0.5 * m.size_m
        ]
        if not hosts:
            return None
        host = min(hosts, key=lambda m: m.size_m)
        if host.marker_id in found:
            return None
        homography, _ = cv2.findHomography(self._corners_m[marker_id][:, :2], found[marker_id])
        if homography is None:
            return None
        x, y = host.centre_m
        half = 0.5 * host.size_m
        body = np.array(
            [[x - half, y + half], [x + half, y + half], [x + half, y - half], [x - half, y - half]]
        )
        pts = cv2.perspectiveTransform(body[None, :, :], homography)[0]
        # Margins of two host cells: the homography of a small marker is extrapolated a few times its size.
        margin = 2.0 * _side_px(pts) / self.layout.cells
        h, w = shape
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        if lo[0] < -margin or lo[1] < -margin or hi[0] > w - 1 + margin or hi[1] > h - 1 + margin:
            return None  # the host reaches outside the frame
        x0, y0 = np.floor(lo - margin).astype(int)
        x1, y1 = np.ceil(hi + margin).astype(int) + 1
        return max(int(x0), 0), max(int(y0), 0), min(int(x1), w), min(int(y1), h)

    def estimate(self, gray: np.ndarray) -> PadPose | None:
        """The camera's pose relative to the pad from ``gray``; None when no marker of the pad is usable."""
        seen = self.detect(gray)
        used = [s for s in seen if s.side_px >= self.params.min_side_px]
        while used:
            solved = self._solve(used)
            if solved is None:
                return None
            rvec, tvec, per_marker = solved
            worst = int(np.argmax(per_marker))
            if per_marker[worst] > self.params.max_marker_rms_px and len(used) > 1:
                used = used[:worst] + used[worst + 1 :]
                continue
            rot, _ = cv2.Rodrigues(rvec)
            t = tvec.reshape(3)
            if t[2] <= 0.0:
                return None  # the pad behind the camera: not a view of it
            n_pts = 4 * len(used)
            rms = float(math.sqrt(sum(4 * e * e for e in per_marker) / n_pts))
            return PadPose(
                position_m=-rot.T @ t,
                rotation=rot,
                translation_m=t.copy(),
                normal_camera=-rot[:, 2].copy(),
                reprojection_rms_px=rms,
                marker_ids=tuple(s.marker_id for s in used),
                seen_ids=tuple(s.marker_id for s in seen),
            )
        return None

    def _solve(self, used: list[MarkerSighting]) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        obj = np.vstack([self._corners_m[s.marker_id] for s in used]).astype(np.float64)
        img = np.vstack([s.corners_px for s in used]).astype(np.float64)
        try:
            ok, rvec, tvec = cv2.solvePnP(obj, img, self._k, None, flags=cv2.SOLVEPNP_IPPE)
            if not ok:
                return None
            rvec, tvec = cv2.solvePnPRefineLM(obj, img, self._k, None, rvec, tvec)
        except cv2.error:
            return None
        if not (np.all(np.isfinite(rvec)) and np.all(np.isfinite(tvec))):
            return None
        proj, _ = cv2.projectPoints(obj, rvec, tvec, self._k, None)
        err = np.linalg.norm(proj.reshape(-1, 2) - img, axis=1).reshape(len(used), 4)
        return rvec, tvec, np.sqrt(np.mean(err**2, axis=1))


def _uncovered_cells(layout: PadLayout, marker) -> np.ndarray:
    """The data cells of ``marker`` (rows, columns as its image shows them) that no smaller marker covers."""
    n = layout.cells - 2
    cell = marker.size_m / layout.cells
    x0 = marker.centre_m[0] - 0.5 * marker.size_m + cell  # the data cells' left edge (pad x)
    y0 = marker.centre_m[1] + 0.5 * marker.size_m - cell  # their top edge (pad y)
    free = np.ones((n, n), bool)
    for other in layout.markers:
        if other.size_m >= marker.size_m:
            continue
        h = 0.5 * other.size_m + cell / layout.cells  # the inner marker and a little of its blur
        for i in range(n):
            for j in range(n):
                cx0, cx1 = x0 + j * cell, x0 + (j + 1) * cell
                cy1, cy0 = y0 - i * cell, y0 - (i + 1) * cell
                if (
                    cx0 < other.centre_m[0] + h
                    and cx1 > other.centre_m[0] - h
                    and cy0 < other.centre_m[1] + h
                    and cy1 > other.centre_m[1] - h
                ):
                    free[i, j] = False
    return free


def _paint_over(img: np.ndarray, q: np.ndarray, grow: float = 1.3, ring: float = 1.6) -> None:
    """Fill a found marker (``q`` grown by ``grow`` about its centre) with the median of the ring around it.

    The ring (from ``grow`` to ``ring`` times the marker) lies in the light that surrounds a
    nested marker, so the host marker then reads as if the inner one were not drawn.
    """
    h, w = img.shape
    centre = q.mean(axis=0)
    inner = np.round((centre + grow * (q - centre)) * 16).astype(np.int32)
    outer = np.round((centre + ring * (q - centre)) * 16).astype(np.int32)
    x0, y0 = np.floor(np.min(centre + ring * (q - centre), axis=0)).astype(int)
    x1, y1 = np.ceil(np.max(centre + ring * (q - centre), axis=0)).astype(int)
    x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1 + 1, w), min(y1 + 1, h)
    if x1 <= x0 or y1 <= y0:
        return
    mask = np.zeros((y1 - y0, x1 - x0), np.uint8)
    shift = np.array([x0, y0], np.int32) * 16
    cv2.fillConvexPoly(mask, outer - shift, 1, lineType=cv2.LINE_8, shift=4)
    cv2.fillConvexPoly(mask, inner - shift, 2, lineType=cv2.LINE_8, shift=4)
    window = img[y0:y1, x0:x1]
    ring_px = window[mask == 1]
    white = int(np.median(ring_px)) if ring_px.size else 255
    window[mask == 2] = white
