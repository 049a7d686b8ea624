"""SIGINT and SIGTERM during a landing: finish the step, end the run as "interrupted", write it all.

(``raising_on_signals`` is the blunt form for code that holds no step to finish: a sweep's
parent, a replay server; each signal raises at once so ``finally`` blocks run.)

``stop_requests()`` swaps in a handler that only sets a flag, which the loop reads once
per control step: the step in progress finishes, so the recorder's buffers, the
trajectory and the metrics stay consistent (a KeyboardInterrupt raised between any
two bytecodes could not promise that). A second signal raises KeyboardInterrupt at
once, for a user who will not wait. The previous handlers are restored on exit.
Handlers can only be set from the main thread; elsewhere the flag never rises and
Ctrl-C stays Python's KeyboardInterrupt.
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
    if not enabled or threading.current_thread() is not threading.main_thread():
        yield stop
        return
    previous = {s: signal.getsignal(s) for s in SIGNALS}
    try:
        for s in SIGNALS:
            signal.signal(s, stop._handle)
        yield stop
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler if handler is not None else signal.SIG_DFL)


@contextmanager
def raising_on_signals(exception: type[BaseException] = KeyboardInterrupt) -> Iterator[None]:
    """Within the block SIGINT, SIGTERM and SIGHUP raise ``exception(signal name)`` in the main thread.

    An ignored SIGINT or SIGHUP stays ignored (``nohup``, a backgrounded job); SIGTERM always
    raises. Elsewhere than the main thread nothing is installed.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def _raise(signum: int, frame) -> None:
        raise exception(signal.Signals(signum).name)

    previous = {}
    for name in ("SIGINT", "SIGTERM", "SIGHUP"):
        sig = getattr(signal, name, None)
        if sig is None or (sig != signal.SIGTERM and signal.getsignal(sig) == signal.SIG_IGN):
            continue
        previous[sig] = signal.signal(sig, _raise)
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler if handler is not None else signal.SIG_DFL)


__all__ = ["StopRequest", "raising_on_signals", "stop_requests"]
