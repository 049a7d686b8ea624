"""Rerun recording of one landing (docs/architecture.md, "Recording"), and a null recorder.

Everything goes through an explicit ``rr.RecordingStream`` (never the global one)
to an ``.rrd`` file on the ``sim_time`` timeline (seconds). Steps are buffered and
sent in columns (``send_columns``) every ``flush_every`` steps: one ``rr.log`` call
per scalar costs many times a scalar sent in a column (docs/architecture.md, "Costs
behind the code").

The file is written through ``mjland.recording.sink`` into a hidden ``.NAME.part``
beside ``path`` (created at the start), renamed to ``path`` by ``close()``: so a file at
``path`` is always a whole recording. On a write error (a full disk) the recording stops
(later steps are dropped), and ``close()`` removes the partial file and raises
``RecordingWriteError``; the landing itself goes on.
Entity paths and series styles are in ``mjland.recording.entities``, the configuration and
metrics text in ``mjland.recording.documents``, the vehicle's and deck's shapes in
``mjland.recording.geometry``, the images' cadence and JPEG encoding in
``mjland.recording.images``, the flow plot's range in ``mjland.recording.flow_range``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from mjland.interfaces import SceneLayout, StepRecord
from mjland.recording.documents import config_markdown, metrics_markdown
from mjland.recording.entities import (
    CAMERA_FLOW,
    CAMERA_IMAGE,
    EVENT_ADAPTATION,
    EVENT_CONTROL,
    EVENT_INVALID,
    EVENT_LOG,
    EVENT_MARKERS,
    EVENT_RATE_WINDOW_S,
    EVENT_RATES,
    RUN_CONFIG,
    RUN_SUMMARY,
    SCALARS,
    TIMELINE,
    WORLD,
    WORLD_DECK,
    WORLD_TRAJECTORY,
    WORLD_VEHICLE,
)
from mjland.recording.events import EventLog, EventRate
from mjland.recording.flow_range import FLOW_RANGE_SKIP_S, FlowRange
from mjland.recording.geometry import DECK_GRID_M, layout_shapes
from mjland.recording.images import RECORDED_IMAGE_HZ, JpegEncoder, image_every_for
from mjland.recording.sink import PipeToFile, RecordingWriteError

#: Steps per segment of the drawn path (each segment is logged when its last step is).
TRAJECTORY_SEGMENT_STEPS = 10


class RecorderClosedError(RuntimeError):
    """A step was logged after ``close()``."""


class NullRecorder:
    """The ``--no-record`` recorder: same interface, does nothing."""

    path = None

    def log_step(self, rec: StepRecord) -> None:
        """Ignore the step."""

    def log_event(self, t_s: float, text: str, *, level: str = "INFO") -> None:
        """Ignore the event."""

    def log_summary(self, metrics: Mapping[str, Any]) -> None:
        """Ignore the summary."""

    def close(self) -> None:
        """Nothing to close."""

    def __enter__(self) -> NullRecorder:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class RerunRecorder:
    """Writes a landing to an ``.rrd`` file through an explicit ``rr.RecordingStream``.

    The layout (``mjland.recording.blueprint``) is built at ``close`` from what the run
    recorded, so that it shows no view without data; the event log's lines come from
    ``mjland.recording.events``.
    """

    def __init__(
        self,
        path: str | Path,
        *,
        run_name: str,
        application_id: str = "mjland",
        image_every: int = 1,
        jpeg_quality: int = 80,
        flush_every: int = 100,
        arrow_scale: float = 1.0,
        config_text: str | None = None,
        properties: Mapping[str, str | int | float | bool] | None = None,
        layout: SceneLayout | None = None,
    ):
        if not isinstance(image_every, int) or isinstance(image_every, bool) or image_every < 1:
            raise ValueError(f"record.image_every: must be an integer >= 1, got {image_every!r}")
        self._jpeg = JpegEncoder(jpeg_quality)  # (checks jpeg_quality)
        if not isinstance(flush_every, int) or flush_every < 1:
            raise ValueError(f"record.flush_every: must be an integer >= 1, got {flush_every!r}")
        if not np.isfinite(arrow_scale) or arrow_scale <= 0:
            raise ValueError(f"record.arrow_scale: must be > 0, got {arrow_scale!r}")
        self.path = Path(path)
        if not self.path.parent.is_dir():
            raise ValueError(f"record.path: folder {self.path.parent} does not exist; create it first")
        # Imported here so that `--no-record` runs never pay rerun's import.
        import rerun as rr

        self._rr = rr
        self._image_every = image_every
        self._flush_every = flush_every
        self._arrow_scale = float(arrow_scale)
        self._part_path = self.path.with_name(f".{self.path.name}.part")
        self._writer = PipeToFile(self._part_path)
        self._closed = False
        self._frames_seen = 0
        self._steps_buffered = 0
        self._styled: set[str] = set()
        self._log = EventLog()
        self._rates = {name: EventRate(EVENT_RATE_WINDOW_S) for name in EVENT_RATES}
        self._rate_now = {EVENT_CONTROL: 0.0, EVENT_ADAPTATION: 0.0}
        self._rate_max = 0.0
        self._flow_range = FlowRange()
        self._trail_last: np.ndarray | None = None  # the last point of the drawn path
        self._trail: list[np.ndarray] = []
        self._has = {"camera": False, "config": bool(config_text), "summary": False, "event_log": False,
                     "invalid": False, "failsafe": False}  # fmt: skip
        self._reset_buffers()

        try:
            self._stream = rr.RecordingStream(application_id)
            self._stream.save(self._writer.sink_path)
            self._stream.send_recording_name(run_name)
            props: dict[str, Any] = {"run_name": run_name, **(properties or {})}
            self._stream.send_property("mjland", rr.AnyValues(**props))
            self._log_static(run_name, config_text, layout)
        except BaseException:
            self._discard()
            raise

    # -- public interface -------------------------------------------------

    def log_step(self, rec: StepRecord) -> None:
        """Buffer one control step; sent to the file every ``flush_every`` steps."""
        if self._closed:
            raise RecorderClosedError("log_step after close(): the recording is already finished")
        if self._writer.error is not None:
            return  # the file cannot be written (e.g. a full disk): the recording has stopped
        t = float(rec.t_s)
        self._t.append(t)
        for name, (field, _, _) in SCALARS.items():
            self._scalars[name].append(float(getattr(rec, field)))
        fired = {EVENT_CONTROL: bool(rec.solved), EVENT_ADAPTATION: bool(rec.adapted)}
        for name, (_, _, counted) in EVENT_RATES.items():
            rate = self._rates[name].update(t, fired[counted])
            self._rate_values[name].append(rate)
            self._rate_now[counted] = rate
            self._rate_max = max(self._rate_max, rate)
        for name, flag in fired.items():
            if flag:  # the event's dot sits on its rate's curve
                self._events[name].append((t, self._rate_now[name]))
        if not rec.measurement_valid:
            self._events[EVENT_INVALID].append((t, 0.0))
            self._has["invalid"] = True
        if rec.failsafe_engaged:
            self._has["failsafe"] = True
        self._log.step(t, adapted=bool(rec.adapted), valid=bool(rec.measurement_valid),
                       solver_fault=bool(rec.solver_fault), reason=rec.invalid_reason)  # fmt: skip
        self._flow_range.note(t, (rec.x_measured, rec.x_true, rec.x_ref))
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
        if self._steps_buffered >= self._flush_every:
            self._flush()

    def log_event(self, t_s: float, text: str, *, level: str = "INFO") -> None:
        """A text entry at ``t_s`` on the event log (e.g. the failsafe, an interruption)."""
        if self._closed:
            raise RecorderClosedError("log_event after close(): the recording is already finished")
        self._log.add(t_s, text, level)
        self._send_log_lines()

    def log_summary(self, metrics: Mapping[str, Any]) -> None:
        """The run's metrics as a static text document, a recording property and the final log lines."""
        if self._closed:
            raise RecorderClosedError("log_summary after close(): the recording is already finished")
        rr = self._rr
        self._stream.log(RUN_SUMMARY, rr.TextDocument(metrics_markdown(metrics), media_type="text/markdown"),
                         static=True)  # fmt: skip
        self._has["summary"] = True
        values = {k: v for k, v in metrics.items() if isinstance(v, str | int | float | bool)}
        if values:
            self._stream.send_property("metrics", rr.AnyValues(**values))
        self._log.summary(metrics)
        self._send_log_lines()

    def close(self) -> None:
        """Send what is buffered and the run's layout, write the file and move it to ``path``; idempotent.

        Raises ``RecordingWriteError`` (nothing left at either name) if the file cannot
        be written.
        """
        if self._closed:
            return
        self._closed = True
        try:
            try:
                if self._writer.error is None:
                    self._log.finish_runs()
                    self._send_log_lines()
                    if self._trail:
                        self._cut_trail(self._trail_t)
                    self._flush()
                    self._stream.send_blueprint(self._blueprint(), make_active=True, make_default=True)
            finally:
                try:
                    self._stream.flush()
                finally:
                    self._stream.disconnect()  # Rerun writes the footer and closes its end
                    self._writer.finish()
            exc = self._writer.error
            if exc is not None:
                raise RecordingWriteError(
                    getattr(exc, "errno", None), getattr(exc, "strerror", None) or str(exc), str(self.path)
                ) from exc
            os.replace(self._part_path, self.path)
        except BaseException:
            self._discard()
            raise

    def _discard(self) -> None:
        """Stop the writer and remove the partial file (after a failure)."""
        try:
            self._writer.finish(timeout_s=5.0)
        except OSError:
            pass
        self._part_path.unlink(missing_ok=True)

    def __enter__(self) -> RerunRecorder:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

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

    def _blueprint(self):
        from mjland.recording.blueprint import RecordedRun, run_blueprint

        return run_blueprint(RecordedRun(
            **self._has,
            flow_range=self._flow_range.range(),
            rate_max=self._rate_max,
        ))  # fmt: skip

    def _style(self, name: str, style) -> None:
        """A series' or entity's static style, logged once, with its first data (no empty entities)."""
        if name not in self._styled:
            self._stream.log(name, style, static=True)
            self._styled.add(name)

    def _send_log_lines(self) -> None:
        rr, s = self._rr, self._stream
        for line in self._log.take():
            s.set_time(TIMELINE, duration=_seconds_to_ns(np.asarray([line.t_s]))[0])
            s.log(EVENT_LOG, rr.TextLog(line.text, level=line.level))
            self._has["event_log"] = True
        if self._has["event_log"]:
            s.reset_time()

    def _time(self, t: list[float]):
        return [self._rr.TimeColumn(TIMELINE, duration=_seconds_to_ns(np.asarray(t)))]

    def _flush(self) -> None:
        """Send the buffered steps as columns (one chunk per entity)."""
        rr, s = self._rr, self._stream
        if self._t:
            times = self._time(self._t)
            for name, values in self._scalars.items():
                _, label, color = SCALARS[name]
                self._style(name, rr.SeriesLines(names=label, colors=[color]))
                s.send_columns(name, times, rr.Scalars.columns(scalars=np.asarray(values)))
            for name, values in self._rate_values.items():
                label, color, _ = EVENT_RATES[name]
                self._style(name, rr.SeriesLines(names=label, colors=[color], widths=1.5))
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
                self._style(name, style)
                t, level = zip(*events, strict=True)
                s.send_columns(name, self._time(list(t)), rr.Scalars.columns(scalars=np.asarray(level)))
        if self._segments:
            self._style(WORLD_TRAJECTORY, rr.LineStrips3D.from_fields(colors=[(230, 120, 30)], radii=0.01))
            s.send_columns(
                WORLD_TRAJECTORY,
                self._time(self._segment_t),
                rr.LineStrips3D.columns(strips=self._segments).partition([1] * len(self._segments)),
            )
        if self._image_t:
            self._has["camera"] = True
            s.send_columns(
                CAMERA_IMAGE,
                self._time(self._image_t),
                rr.EncodedImage.columns(
                    blob=self._image_jpeg, media_type=["image/jpeg"] * len(self._image_jpeg)
                ),
            )
        if self._arrow_t:
            self._style(CAMERA_FLOW, rr.Arrows2D.from_fields(colors=[(255, 40, 40)], radii=0.4))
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

    def _log_static(
        self,
        run_name: str,
        config_text: str | None,
        layout: SceneLayout | None,
    ) -> None:
        rr, s = self._rr, self._stream
        if config_text:
            doc = config_markdown(run_name, config_text)
            s.log(RUN_CONFIG, rr.TextDocument(doc, media_type="text/markdown"), static=True)
        s.log(WORLD, rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        if layout is not None:  # the vehicle and the deck box with its grid, from the model
            for path, shape in layout_shapes(rr, layout):
                s.log(path, shape, static=True)


def _seconds_to_ns(t_s: np.ndarray) -> np.ndarray:
    """Seconds to whole nanoseconds, rounded (Rerun truncates floats: 2.05 s became 2049999999 ns)."""
    return np.round(np.asarray(t_s, dtype=np.float64) * 1e9).astype("timedelta64[ns]")


def import_libraries() -> None:
    """Import rerun and the blueprint now (once per process), e.g. before timing a landing."""
    import importlib

    for module in ("rerun", "mjland.recording.blueprint"):
        importlib.import_module(module)


def make_recorder(path: str | Path | None, run_name: str, **options) -> RerunRecorder | NullRecorder:
    """A ``RerunRecorder`` writing ``path``, or a ``NullRecorder`` when ``path`` is None."""
    if path is None:
        return NullRecorder()
    return RerunRecorder(path, run_name=run_name, **options)


# The moved names (sink, documents, geometry, images, flow_range) stay importable from here.
__all__ = [
    "DECK_GRID_M", "FLOW_RANGE_SKIP_S", "RECORDED_IMAGE_HZ", "TRAJECTORY_SEGMENT_STEPS", "NullRecorder",
    "RecorderClosedError", "RecordingWriteError", "RerunRecorder", "image_every_for", "import_libraries",
    "make_recorder", "metrics_markdown",
]
