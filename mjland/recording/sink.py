"""The recording's file sink: a pipe that a thread of ours copies into a file, and its write error.

Rerun's file sink writes into the pipe, and the thread copies the pipe into the file
(``RerunRecorder`` gives it a hidden ``.NAME.part``, renamed at the end): so a write
error (a full disk) is an ``OSError`` mjland sees. Rerun's own file writer would report
it only as log lines on stderr and keep going. (Rerun's memory sink would do the same
with no thread, but holds several times the file's size in memory until the end.)
"""

from __future__ import annotations

import os
import threading
from pathlib import Path


class RecordingWriteError(OSError):
    """The recording could not be written (e.g. no space left); no partial file was left."""


class PipeToFile:
    """A pipe whose bytes a thread copies into ``path``; a write error is kept, never raised there."""

    def __init__(self, path: Path):
        self.path = path
        self.error: OSError | None = None
        # Exclusive: a leftover .part of another run is not silently taken over.
        self._file = open(path, "xb")  # closed by the copying thread
        self._read_fd, self._write_fd = os.pipe()
        self._thread = threading.Thread(target=self._copy, name="mjland-recording-writer", daemon=True)
        self._thread.start()

    @property
    def sink_path(self) -> str:
        """A path that opens the pipe's writing end (Rerun's file sink opens it)."""
        return f"/dev/fd/{self._write_fd}"

    def _copy(self) -> None:
        with os.fdopen(self._read_fd, "rb", buffering=0) as pipe:
            while chunk := pipe.read(1 << 16):
                if self.error is None:  # after an error, drain the pipe so Rerun never blocks
                    try:
                        self._file.write(chunk)
                    except OSError as exc:
                        self.error = exc
        try:
            self._file.close()
        except OSError as exc:
            self.error = self.error or exc

    def finish(self, timeout_s: float = 60.0) -> None:
        """After Rerun closed its end: close ours, wait for the last bytes to be written."""
        if self._write_fd >= 0:
            os.close(self._write_fd)
            self._write_fd = -1
        self._thread.join(timeout_s)
        if self._thread.is_alive() and self.error is None:
            self.error = TimeoutError(f"the recording writer did not finish within {timeout_s} s")
