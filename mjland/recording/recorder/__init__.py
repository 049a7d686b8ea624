"""Rerun recording of one landing (docs/architecture.md, "Recording"), and a null recorder.

Modules: ``stream`` (``RerunRecorder``: the explicit ``rr.RecordingStream``, its ``.rrd`` file
written whole or not at all, the event log, the summary and the layout at close;
``NullRecorder``; ``make_recorder``) and ``columns`` (``StepColumns``: each control step
buffered and sent in columns, one chunk per entity). Entity paths and series styles are in
``mjland.recording.entities``, the configuration and metrics text in
``mjland.recording.documents``, the vehicle's and deck's shapes in ``mjland.recording.geometry``,
the images' cadence and JPEG encoding in ``mjland.recording.images``, the flow plot's range in
``mjland.recording.flow_range``.
"""

from mjland.recording.documents import metrics_markdown
from mjland.recording.flow_range import FLOW_RANGE_SKIP_S
from mjland.recording.geometry import DECK_GRID_M
from mjland.recording.images import RECORDED_IMAGE_HZ, image_every_for
from mjland.recording.recorder.columns import TRAJECTORY_SEGMENT_STEPS
from mjland.recording.recorder.stream import (
    NullRecorder,
    RecorderClosedError,
    RerunRecorder,
    import_libraries,
    make_recorder,
)
from mjland.recording.sink import RecordingWriteError

# The names moved out over time (sink, documents, geometry, images, flow_range) stay importable here.
__all__ = [
    "DECK_GRID_M", "FLOW_RANGE_SKIP_S", "RECORDED_IMAGE_HZ", "TRAJECTORY_SEGMENT_STEPS", "NullRecorder",
    "RecorderClosedError", "RecordingWriteError", "RerunRecorder", "image_every_for", "import_libraries",
    "make_recorder", "metrics_markdown",
]
