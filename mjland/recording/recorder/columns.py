"""One landing's steps, buffered and sent to a Rerun stream in columns (``send_columns``).

One ``rr.log`` call per scalar costs many times a scalar sent in a column (docs/architecture.md,
"Costs behind the code"), so ``StepColumns.add`` buffers each control step (the scalars, the
event rates and markers, the vehicle's and deck's poses, the drawn path in segments, the
camera's JPEG frames and flow arrows) and ``send`` writes what is buffered, one chunk per
entity. It also notes what the run showed (a camera, an invalid measurement, the failsafe;
the flow's range and the highest event rate) for the layout the recorder builds at close.
Rerun is passed in, never imported here: a run that does not record never pays its import.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mjland.interfaces import StepRecord
from mjland.recording.entities import (
    CAMERA_FLOW,
    CAMERA_IMAGE,
    EVENT_ADAPTATION,
    EVENT_CONTROL,
    EVENT_INVALID,
    EVENT_MARKERS,
    EVENT_RATE_WINDOW_S,
    EVENT_RATES,
    SCALARS,
    TIMELINE,
    WORLD_DECK,
    WORLD_TRAJECTORY,
    WORLD_VEHICLE,
)
from mjland.recording.events import EventRate
from mjland.recording.flow_range import FlowRange
from mjland.recording.images import JpegEncoder

#: Steps per segment of the drawn path (each segment is logged when its last step is).
TRAJECTORY_SEGMENT_STEPS = 10


def seconds_to_ns(t_s: np.ndarray) -> np.ndarray:
    """Seconds to whole nanoseconds, rounded (Rerun truncates floats: 2.05 s became 2049999999 ns)."""
    return np.round(np.asarray(t_s, dtype=np.float64) * 1e9).astype("timedelta64[ns]")


class StepColumns:
    """The buffered steps of one recording and their columnar send (module docstring)."""

    def __init__(self, rr: Any, *, jpeg: JpegEncoder, image_every: int, flush_every: int, arrow_scale: float):
        """``rr``: the ``rerun`` module; the other arguments are ``RerunRecorder``'s, checked there."""
        self._rr = rr
        self._jpeg = jpeg
        self._image_every = image_every
        self._flush_every = flush_every
        self._arrow_scale = float(arrow_scale)
        self._frames_seen = 0
        self._styled: set[str] = set()
        self._rates = {name: EventRate(EVENT_RATE_WINDOW_S) for name in EVENT_RATES}
        self._rate_now = {EVENT_CONTROL: 0.0, EVENT_ADAPTATION: 0.0}
        self.rate_max = 0.0  # the highest event rate so far (the layout's axis)
        self.flow_range = FlowRange()
        self.seen = {"camera": False, "invalid": False, "failsafe": False}  # what the layout shows
        self._trail_last: np.ndarray | None = None  # the last point of the drawn path
        self._trail: list[np.ndarray] = []
        self._reset_buffers()

    def add(self, rec: StepRecord) -> bool:
        """Buffer one control step; True when ``flush_every`` steps are buffered (time to ``send``)."""
        t = float(rec.t_s)
        self._t.append(t)
        for name, (field, _, _) in SCALARS.items():
            self._scalars[name].append(float(getattr(rec, field)))
        fired = {EVENT_CONTROL: bool(rec.solved), EVENT_ADAPTATION: bool(rec.adapted)}
        for name, (_, _, counted) in EVENT_RATES.items():
            rate = self._rates[name].update(t, fired[counted])
            self._rate_values[name].append(rate)
            self._rate_now[counted] = rate
            self.rate_max = max(self.rate_max, rate)
        for name, flag in fired.items():
            if flag:  # the event's dot sits on its rate's curve
                self._events[name].append((t, self._rate_now[name]))
        if not rec.measurement_valid:
            self._events[EVENT_INVALID].append((t, 0.0))
            self.seen["invalid"] = True
        if rec.failsafe_engaged:
            self.seen["failsafe"] = True
        self.flow_range.note(t, (rec.x_measured, rec.x_true, rec.x_ref))
        pos = np.array(rec.vehicle_pos, dtype=np.float64)  # copy: a view may move
        self._vehicle_pos.append(pos)
        self._trail.append(pos)
        q = rec.vehicle_quat  # MuJoCo order w, x, y, z; Rerun wants x, y, z, w.
        self._vehicle_xyzw.append((q[1], q[2], q[3], q[0]))
        self._deck_xyz.append((rec.deck_pos[0], rec.deck_pos[1], rec.deck_z_m))
        dq = rec.deck_quat if rec.deck_quat is not None else (1.0, 0.0, 0.0, 0.0)
        self._deck_xyzw.append((dq[1], dq[2], dq[3], dq[0]))
        if len(self._trail) >= TRAJECTORY_SEGMENT_STEPS:
            self._cut_trail(t)

        draw_image = False
        if rec.frame is not None:
            draw_image = self._frames_seen % self._image_every == 0
            self._frames_seen += 1
            if draw_image:
                self._image_t.append(t)
                self._image_jpeg.append(self._jpeg.encode(rec.frame))
        # Arrows go with the image they are drawn on; without a camera frame they stand alone.
        has_flow = rec.flow_points is not None and rec.flow_vectors is not None
        if has_flow and (draw_image or rec.frame is None):
            pts = np.asarray(rec.flow_points, dtype=np.float32).reshape(-1, 2)
            vec = np.asarray(rec.flow_vectors, dtype=np.float32).reshape(-1, 2)
            if pts.shape != vec.shape:
                raise ValueError(
                    f"StepRecord.flow_vectors: shape {vec.shape} must match flow_points {pts.shape}"
                )
            self._arrow_t.append(t)
            # The arrow ends at the tracked point: from where the feature was to where it is.
            self._arrow_origins.append(pts - vec * self._arrow_scale)
            self._arrow_vectors.append(vec * self._arrow_scale)
        elif draw_image:
            # A new image with no flow: clear the previous frame's arrows.
            self._arrow_t.append(t)
            self._arrow_origins.append(np.zeros((0, 2), np.float32))
            self._arrow_vectors.append(np.zeros((0, 2), np.float32))

        self._steps_buffered += 1
        return self._steps_buffered >= self._flush_every

    def end_trail(self) -> None:
        """The path's last points become its last segment (at the run's end)."""
        if self._trail:
            self._cut_trail(self._trail_t)

    def send(self, s: Any) -> None:
        """Send the buffered steps to stream ``s`` as columns (one chunk per entity), then empty them."""
        rr = self._rr
        if self._t:
            times = self._time(self._t)
            for name, values in self._scalars.items():
                _, label, color = SCALARS[name]
                self._style(s, name, rr.SeriesLines(names=label, colors=[color]))
                s.send_columns(name, times, rr.Scalars.columns(scalars=np.asarray(values)))
            for name, values in self._rate_values.items():
                label, color, _ = EVENT_RATES[name]
                self._style(s, name, rr.SeriesLines(names=label, colors=[color], widths=1.5))
                s.send_columns(name, times, rr.Scalars.columns(scalars=np.asarray(values)))
            s.send_columns(
                WORLD_VEHICLE,
                times,
                rr.Transform3D.columns(
                    translation=np.asarray(self._vehicle_pos, dtype=np.float64).reshape(-1, 3),
                    quaternion=np.asarray(self._vehicle_xyzw, dtype=np.float64),
                ),
            )
            s.send_columns(
                WORLD_DECK,
                times,
                rr.Transform3D.columns(
                    translation=np.asarray(self._deck_xyz, dtype=np.float64),
                    quaternion=np.asarray(self._deck_xyzw, dtype=np.float64),
                ),
            )
        for name, events in self._events.items():
            if events:
                label, color, marker = EVENT_MARKERS[name]
                style = rr.SeriesPoints(names=label, colors=[color], markers=marker, marker_sizes=2.0)
                self._style(s, name, style)
                t, level = zip(*events, strict=True)
                s.send_columns(name, self._time(list(t)), rr.Scalars.columns(scalars=np.asarray(level)))
        if self._segments:
            self._style(s, WORLD_TRAJECTORY, rr.LineStrips3D.from_fields(colors=[(230, 120, 30)], radii=0.01))
            s.send_columns(
                WORLD_TRAJECTORY,
                self._time(self._segment_t),
                rr.LineStrips3D.columns(strips=self._segments).partition([1] * len(self._segments)),
            )
        if self._image_t:
            self.seen["camera"] = True
            s.send_columns(
                CAMERA_IMAGE,
                self._time(self._image_t),
                rr.EncodedImage.columns(
                    blob=self._image_jpeg, media_type=["image/jpeg"] * len(self._image_jpeg)
                ),
            )
        if self._arrow_t:
            self._style(s, CAMERA_FLOW, rr.Arrows2D.from_fields(colors=[(255, 40, 40)], radii=0.4))
            lengths = [len(o) for o in self._arrow_origins]
            s.send_columns(
                CAMERA_FLOW,
                self._time(self._arrow_t),
                rr.Arrows2D.columns(
                    origins=np.concatenate(self._arrow_origins),
                    vectors=np.concatenate(self._arrow_vectors),
                ).partition(lengths),
            )
        self._reset_buffers()

    # -- internals --------------------------------------------------------

    def _reset_buffers(self) -> None:
        self._t: list[float] = []
        self._scalars: dict[str, list[float]] = {name: [] for name in SCALARS}
        self._rate_values: dict[str, list[float]] = {name: [] for name in EVENT_RATES}
        self._events: dict[str, list[tuple[float, float]]] = {name: [] for name in EVENT_MARKERS}
        self._vehicle_pos: list[np.ndarray] = []
        self._vehicle_xyzw: list[tuple[float, float, float, float]] = []
        self._deck_xyz: list[tuple[float, float, float]] = []
        self._deck_xyzw: list[tuple[float, float, float, float]] = []
        self._image_t: list[float] = []
        self._image_jpeg: list[bytes] = []
        self._arrow_t: list[float] = []
        self._arrow_origins: list[np.ndarray] = []
        self._arrow_vectors: list[np.ndarray] = []
        self._segment_t: list[float] = []
        self._segments: list[np.ndarray] = []
        self._steps_buffered = 0

    def _cut_trail(self, t: float) -> None:
        """The path's points so far become one segment, joined to the previous one."""
        pts = np.asarray(self._trail)
        if self._trail_last is not None:
            pts = np.vstack([self._trail_last, pts])
        self._segment_t.append(t)
        self._segments.append(pts)
        self._trail_last = pts[-1].copy()
        self._trail = []

    @property
    def _trail_t(self) -> float:
        return self._t[-1] if self._t else (self._segment_t[-1] if self._segment_t else 0.0)

    def _style(self, s: Any, name: str, style) -> None:
        """A series' or entity's static style, logged once, with its first data (no empty entities)."""
        if name not in self._styled:
            s.log(name, style, static=True)
            self._styled.add(name)

    def _time(self, t: list[float]):
        return [self._rr.TimeColumn(TIMELINE, duration=seconds_to_ns(np.asarray(t)))]


__all__ = ["StepColumns", "TRAJECTORY_SEGMENT_STEPS", "seconds_to_ns"]
