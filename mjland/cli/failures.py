"""How a failure reaches the user: one line on stderr and an exit status (2: the input, 1: the machine)."""

from __future__ import annotations

import errno

EXIT_USAGE = 2


EXIT_ENVIRONMENT = 1


# OSErrors that a path the user gave causes (usage); every other one is the machine's.
_USAGE_ERRNOS = {errno.ENAMETOOLONG, errno.ENOTDIR, errno.EISDIR, errno.EEXIST, errno.ENOENT,
                 errno.EINVAL, errno.ELOOP}  # fmt: skip


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _os_error(exc: OSError) -> tuple[str, int]:
    """One line naming what failed and where, and its exit status (2: the path given, 1: the machine)."""
    where = exc.filename if exc.filename is not None else ""
    what = exc.strerror or type(exc).__name__
    if exc.errno == errno.ENOENT:
        return f"file not found: {where or exc}", EXIT_USAGE
    text = f"{where}: {what}" if where else f"{what}: {exc}"
    return text, EXIT_USAGE if exc.errno in _USAGE_ERRNOS else EXIT_ENVIRONMENT


def _environment_error(exc: BaseException) -> str | None:
    """The one-line message of a renderer that cannot start, else None."""
    from mjland.errors import RenderUnavailableError

    if isinstance(exc, RenderUnavailableError):
        return str(exc)
    if isinstance(exc, RuntimeError) and "MUJOCO_GL" in str(exc):  # raised by `import mujoco`
        return f"{exc}; use MUJOCO_GL=egl (the default), osmesa or glfw"
    return None
