"""Child processes that end when mjland ends, however it ends (a signal, an error, SIGKILL).

A handled signal lets mjland stop its children itself; SIGKILL does not, so each
child also ties its own life to its parent's: on Linux the kernel sends it SIGKILL
when the parent dies (``prctl(PR_SET_PDEATHSIG)``, which survives ``exec``), and a
Python child also watches its parent's pid, which covers systems without prctl. The
death signal follows the parent *thread* that started the child, so start children
from a thread that lives as long as they should (the main thread, in mjland).
Grandchildren that mjland does not start itself (Ray's daemons and agents) are ended
by a ``Watchdog`` process that outlives mjland just long enough to end them.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>
_WATCH_PERIOD_S = 0.25

# Runs in a fresh interpreter between fork and the real program: the death signal is
# set before exec, then the parent is checked (it may have died before prctl ran).
_EXEC_SHIM = (
    "import ctypes, os, sys\n"
    "ctypes.CDLL(None, use_errno=True).prctl(1, 9)\n"  # PR_SET_PDEATHSIG, SIGKILL
    "if os.getppid() != int(sys.argv[1]):\n"
    "    sys.exit(1)\n"
    "os.execvp(sys.argv[2], sys.argv[2:])\n"
)


def _linux() -> bool:
    return sys.platform.startswith("linux")


def set_parent_death_signal(sig: int = signal.SIGKILL) -> bool:
    """Ask the kernel to send ``sig`` to this process when its parent dies (Linux); True if set."""
    if not _linux():
        return False
    import ctypes

    try:
        return ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, int(sig)) == 0
    except (OSError, AttributeError):
        return False


def die_with_parent(parent_pid: int) -> None:
    """Call first thing in a Python child: it ends as soon as ``parent_pid`` is gone."""
    set_parent_death_signal()
    if os.getppid() != parent_pid:  # the parent died before the signal was set
        os._exit(1)

    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(_WATCH_PERIOD_S)
        os._exit(1)

    threading.Thread(target=watch, name="mjland-lifeline", daemon=True).start()


def tied_command(argv: list[str]) -> list[str]:
    """``argv`` run so that it is killed when this process dies (same pid, same program after exec).

    On Linux the command goes through a small Python shim that sets the death signal
    and execs it; elsewhere it is returned unchanged (the caller's signal handlers and
    ``finally`` stop the child, SIGKILL of mjland cannot).
    """
    if not _linux():
        return list(argv)
    return [sys.executable, "-I", "-c", _EXEC_SHIM, str(os.getpid()), *argv]


TOKEN_VARIABLE = "MJLAND_LIFELINE"
_WATCHDOG_PERIOD_S = 1.0
_GRACE_S = 2.0


def _process_table() -> dict[int, tuple[int, int]]:
    """pid -> (parent pid, start time in clock ticks) of every running process (Linux /proc)."""
    table = {}
    for name in os.listdir("/proc"):
        if name.isdigit():
            try:
                with open(f"/proc/{name}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except (OSError, IndexError):
                continue
            if fields[0] not in ("Z", "X"):  # zombies hold nothing any more
                table[int(name)] = (int(fields[1]), int(fields[19]))
    return table


def _carries(pid: int, entry: bytes) -> bool:
    try:
        with open(f"/proc/{pid}/environ", "rb") as f:
            return entry in f.read().split(b"\0")
    except OSError:
        return False


def _marked(entry: bytes, table: dict, known: dict[int, int], carriers: dict) -> dict[int, int]:
    """pid -> start time of what to end: the processes carrying ``entry``, the known ones, descendants.

    A known one counts while it is still the same process (its start time).

    Descendants count because a process may overwrite its own environment (Ray's agents
    retitle themselves with setproctitle, which can clobber the token).
    """
    me = os.getpid()
    for key in [k for k in carriers if table.get(k[0], (0, None))[1] != k[1]]:
        del carriers[key]  # ended processes
    roots = {}
    for pid, (_, start) in table.items():
        if pid == me:
            continue
        if (pid, start) not in carriers:
            carriers[(pid, start)] = _carries(pid, entry)
        if carriers[(pid, start)] or known.get(pid) == start:
            roots[pid] = start
    children: dict[int, list[int]] = {}
    for pid, (ppid, _) in table.items():
        children.setdefault(ppid, []).append(pid)
    found, stack = dict(roots), list(roots)
    while stack:
        for child in children.get(stack.pop(), ()):
            if child not in found and child != me:
                found[child] = table[child][1]
                stack.append(child)
    return found


def _watch(entry: str) -> None:
    """The watchdog process: remember the marked processes until stdin ends, then end them."""
    import select

    stop: list[int] = []
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is for the parent, which closes us
    signal.signal(signal.SIGHUP, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    token = entry.encode()
    known: dict[int, int] = {}
    carriers: dict = {}
    while not stop:
        ready, _, _ = select.select([0], [], [], _WATCHDOG_PERIOD_S)
        if ready and not os.read(0, 4096):
            break  # EOF: the parent closed the pipe or died
        known = _marked(token, _process_table(), known, carriers)
    for sig in (signal.SIGTERM, signal.SIGKILL):
        known = _marked(token, _process_table(), known, carriers)
        for pid in known:
            try:
                os.kill(pid, sig)
            except OSError:
                pass
        deadline = time.monotonic() + _GRACE_S
        while known and time.monotonic() < deadline:
            time.sleep(0.05)
            known = _marked(token, _process_table(), known, carriers)
    os._exit(0)


class Watchdog:
    """Ends what the programs this process starts start in turn, on ``close()`` or when it dies.

    Those are Ray's daemons and agents, which no flag of ours reaches.

    Start the programs with ``environment()`` in their environment (every descendant inherits
    it). A separate small process notes, once a second, the processes that carry the token
    and all their descendants; when the pipe that only this process holds ends, it ends
    them all (SIGTERM, then SIGKILL after 2 s). A process that drops the token and leaves
    the marked tree within its first second is missed. Linux only (it reads /proc):
    elsewhere it does nothing.
    """

    def __init__(self) -> None:
        import secrets

        self._entry = f"{TOKEN_VARIABLE}={secrets.token_hex(16)}"
        self._proc = None
        if _linux():
            env = {k: v for k, v in os.environ.items() if k != TOKEN_VARIABLE}
            root = str(Path(__file__).resolve().parents[1])  # the folder holding mjland/
            code = (f"import sys; sys.path.insert(0, {root!r}); "
                    f"from mjland.process.lifeline import _watch; _watch({self._entry!r})")  # fmt: skip
            self._proc = subprocess.Popen([sys.executable, "-I", "-c", code], stdin=subprocess.PIPE, env=env)

    def environment(self) -> dict[str, str]:
        """The variable to give the programs whose descendants are ended."""
        name, _, value = self._entry.partition("=")
        return {name: value} if self._proc is not None else {}

    def close(self, timeout_s: float = 10.0) -> None:
        """End the marked processes still running, now, and wait for that."""
        if self._proc is None or self._proc.stdin is None:
            return
        self._proc.stdin.close()
        try:
            self._proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:  # a watchdog that does not end is killed
            self._proc.kill()
            self._proc.wait()
        self._proc = None


__all__ = ["Watchdog", "die_with_parent", "set_parent_death_signal", "tied_command"]
