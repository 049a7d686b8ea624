"""The one global ``mjcb_control`` slot, shared by every Scene in the process.

MuJoCo has a single process-wide control callback. mjland installs one
dispatcher there and keeps a table ``id(MjData) -> handler``: MuJoCo passes the
very MjData Python object that is being stepped (checked by a test), so each
Scene's handler runs only for its own data, and two Scenes step side by side
without fighting. A Scene registers in ``__init__`` and unregisters in
``close()``; when the table empties the slot is cleared. If some other code has
put its own callback in the slot, ``register`` refuses with an error instead of
silently replacing it.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco

Handler = Callable[[mujoco.MjModel, mujoco.MjData], None]

_handlers: dict[int, Handler] = {}


def _dispatch(m: mujoco.MjModel, d: mujoco.MjData) -> None:
    handler = _handlers.get(id(d))
    if handler is not None:
        handler(m, d)


def register(data: mujoco.MjData, handler: Handler) -> None:
    """Route MuJoCo's control callback for ``data`` to ``handler`` (installs the dispatcher)."""
    current = mujoco.get_mjcb_control()
    if current is not None and current is not _dispatch:
        raise RuntimeError(
            "mujoco's global control callback (mujoco.set_mjcb_control) is already set by "
            f"other code ({current!r}); mjland's ground effect needs it. Clear it with "
            "mujoco.set_mjcb_control(None) before creating a Scene."
        )
    if id(data) in _handlers:
        raise RuntimeError("this MjData already has a control handler registered")
    _handlers[id(data)] = handler
    if current is None:
        mujoco.set_mjcb_control(_dispatch)


def unregister(data: mujoco.MjData) -> None:
    """Stop routing for ``data``; clears the global slot when no Scene is left."""
    _handlers.pop(id(data), None)
    if not _handlers and mujoco.get_mjcb_control() is _dispatch:
        mujoco.set_mjcb_control(None)


def active_count() -> int:
    """How many MjData currently have a handler (open Scenes)."""
    return len(_handlers)
