"""The recorder of one landing: an explicit ``rr.RecordingStream`` to an ``.rrd`` file, and a null one.

Everything goes through an explicit ``rr.RecordingStream`` (never the global one)
to an ``.rrd`` file on the ``sim_time`` timeline (seconds). Steps are buffered and
sent in columns every ``flush_every`` steps (``mjland.recording.recorder.columns``).

The file is written through ``mjland.recording.sink`` into a hidden ``.NAME.part``
beside ``path`` (created at the start), renamed to ``path`` by ``close()``: so a file at
``path`` is always a whole recording. On a write error (a full disk) the recording stops
(later steps are dropped), and ``close()`` removes the partial file and raises
``RecordingWriteError``; the landing itself goes on.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from mjland.interfaces import SceneLayout, StepRecord
from mjland.recording.documents import config_markdown, metrics_markdown
from mjland.recording.entities import EVENT_LOG, RUN_CONFIG, RUN_SUMMARY, TIMELINE, WORLD
from mjland.recording.events import EventLog
from mjland.recording.geometry import layout_shapes
from mjland.recording.images import JpegEncoder
from mjland.recording.recorder.columns import StepColumns, seconds_to_ns
from mjland.recording.sink import PipeToFile, RecordingWriteError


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
        jpeg = JpegEncoder(jpeg_quality)  # (checks jpeg_quality)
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
        self._part_path = self.path.with_name(f".{self.path.name}.part")
        self._writer = PipeToFile(self._part_path)
        self._closed = False
        self._log = EventLog()
        self._columns = StepColumns(rr, jpeg=jpeg, image_every=image_every, flush_every=flush_every,
                                    arrow_scale=arrow_scale)  # fmt: skip
        self._has = {"config": bool(config_text), "summary": False, "event_log": False}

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
        self._log.step(float(rec.t_s), adapted=bool(rec.adapted), valid=bool(rec.measurement_valid),
                       solver_fault=bool(rec.solver_fault), reason=rec.invalid_reason)  # fmt: skip
        if self._columns.add(rec):
            self._columns.send(self._stream)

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
                    self._columns.end_trail()
                    self._columns.send(self._stream)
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

    def _blueprint(self):
        from mjland.recording.blueprint import RecordedRun, run_blueprint

        c = self._columns
        return run_blueprint(RecordedRun(
            **self._has, **c.seen,
            flow_range=c.flow_range.range(),
            rate_max=c.rate_max,
        ))  # fmt: skip

    def _send_log_lines(self) -> None:
        rr, s = self._rr, self._stream
        for line in self._log.take():
            s.set_time(TIMELINE, duration=seconds_to_ns(np.asarray([line.t_s]))[0])
            s.log(EVENT_LOG, rr.TextLog(line.text, level=line.level))
            self._has["event_log"] = True
        if self._has["event_log"]:
            s.reset_time()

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


__all__ = ["NullRecorder", "RecorderClosedError", "RerunRecorder", "import_libraries", "make_recorder"]
