"""Signals that stop mjland: a landing finishes its step, other work unwinds at once.

``stop_requests()`` swaps in a handler that only sets a flag, which the loop reads once
per control step: the step in progress finishes, so the recorder's buffers, the
trajectory and the metrics stay consistent (a KeyboardInterrupt raised between any
two bytecodes could not promise that). A second signal raises KeyboardInterrupt at
once, for a user who will not wait. The previous handlers are restored on exit.
Handlers can only be set from the main thread; elsewhere the flag never rises and
Ctrl-C stays Python's KeyboardInterrupt.

``raising_on_signals()`` is the blunt form for code that holds no step to finish (a sweep's
parent, a replay server): SIGINT, SIGTERM and SIGHUP raise at once, so ``finally`` blocks run.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class StopRequest:
    """Whether a stop was asked for, and by which signal ("SIGINT", "SIGTERM")."""

    def __init__(self) -> None:
        self.signal_name: str | None = None

    def __bool__(self) -> bool:
        return self.signal_name is not None

    def _handle(self, signum: int, frame) -> None:
        if self.signal_name is not None:
            raise KeyboardInterrupt
        self.signal_name = signal.Signals(signum).name


@contextmanager
def stop_requests(enabled: bool = True) -> Iterator[StopRequest]:
    """Within the block, SIGINT and SIGTERM set the yielded flag instead of stopping the process."""
    stop = StopRequest()
    if not enabled:
        yield stop
        return
    with _handlers(SIGNALS, stop._handle):
        yield stop


@contextmanager
def raising_on_signals(exception: type[BaseException] = KeyboardInterrupt) -> Iterator[None]:
    """Within the block SIGINT, SIGTERM and SIGHUP raise ``exception(signal name)`` in the main thread.

    An ignored SIGINT or SIGHUP stays ignored (``nohup``, a backgrounded job); SIGTERM always
    raises. Elsewhere than the main thread nothing is installed.
    """

    def _raise(signum: int, frame) -> None:
        raise exception(signal.Signals(signum).name)

    wanted = [getattr(signal, name, None) for name in ("SIGINT", "SIGTERM", "SIGHUP")]
    kept = [sig for sig in wanted if sig is not None
            and (sig == signal.SIGTERM or signal.getsignal(sig) != signal.SIG_IGN)]  # fmt: skip
    with _handlers(kept, _raise):
        yield


@contextmanager
def _handlers(signals, handler) -> Iterator[None]:
    """``handler`` for each of ``signals`` within the block, the previous ones restored after.

    Only the main thread may set handlers: elsewhere nothing is installed.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {}
    try:
        for sig in signals:
            previous[sig] = signal.signal(sig, handler)
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old if old is not None else signal.SIG_DFL)


__all__ = ["StopRequest", "raising_on_signals", "stop_requests"]
