"""The one global ``mjcb_control`` slot, shared by every Scene in the process.

MuJoCo has a single process-wide control callback. mjland puts one dispatcher
there and keeps a table ``id(MjData) -> handler``: MuJoCo passes the very
MjData Python object being stepped (checked by a test), so each Scene's handler
runs only for its own data and two Scenes step side by side without fighting.
A Scene registers in ``__init__`` and unregisters in ``close()``.

The dispatcher is installed only *while a Scene steps* (``acquire`` before
``mj_step``, ``release`` after; nested or threaded steps are counted), never
between steps, because MuJoCo 4.0.1's Python bindings fail to compile any model
("engine error: Python exception raised") while a Python control callback is
installed: the compiler calls the callback with an MjData that has no Python
object. So other code may load models freely between steps. If other code has
put its own callback in the slot, ``acquire`` refuses with an error instead of
silently replacing it.
"""

from __future__ import annotations

import threading
from collections.abc import Callable

import mujoco

Handler = Callable[[mujoco.MjModel, mujoco.MjData], None]

_handlers: dict[int, Handler] = {}
_depth = 0
_lock = threading.Lock()


def _dispatch(m: mujoco.MjModel, d: mujoco.MjData) -> None:
    handler = _handlers.get(id(d))
    if handler is not None:
        handler(m, d)


def register(data: mujoco.MjData, handler: Handler) -> None:
    """Route MuJoCo's control callback for ``data`` to ``handler`` while it steps."""
    if id(data) in _handlers:
        raise RuntimeError("this MjData already has a control handler registered")
    _handlers[id(data)] = handler


def unregister(data: mujoco.MjData) -> None:
    """Stop routing for ``data``."""
    _handlers.pop(id(data), None)


def acquire() -> None:
    """Install the dispatcher in MuJoCo's global control slot (before mj_step/mj_forward)."""
    global _depth
    with _lock:
        if _depth == 0:
            current = mujoco.get_mjcb_control()
            if current is not None and current is not _dispatch:
                raise RuntimeError(
                    "mujoco's global control callback (mujoco.set_mjcb_control) is set by other "
                    f"code ({current!r}); mjland's ground effect needs that slot while a Scene "
                    "steps. Clear it with mujoco.set_mjcb_control(None)."
                )
            mujoco.set_mjcb_control(_dispatch)
        _depth += 1


def release() -> None:
    """Undo one ``acquire``; the slot is cleared when no Scene is stepping."""
    global _depth
    with _lock:
        _depth -= 1
        if _depth <= 0:
            _depth = 0
            mujoco.set_mjcb_control(None)


def active_count() -> int:
    """How many MjData have a handler registered (open Scenes)."""
    return len(_handlers)
