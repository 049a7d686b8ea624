"""`mjland replay`: open a run's Rerun recording in the native viewer or serve the web viewer."""

from __future__ import annotations

import errno
import ipaddress
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.parse
import warnings
from pathlib import Path

from mjland.errors import InputError
from mjland.process.interrupts import raising_on_signals
from mjland.process.lifeline import tied_command

RECORDING_NAME = "recording.rrd"
RRD_MAGIC_PREFIX = b"RRF"  # every .rrd begins "RRF" + format version ("RRF2" in Rerun 0.41)
_WILDCARD_BINDS = ("0.0.0.0", "::")
_SERVER_START_TIMEOUT_S = 20.0
_START_ATTEMPTS = 3


class ReplayError(InputError):
    """The recording cannot be replayed (missing, not a recording, no viewer); says why."""


class ReplayServerError(RuntimeError):
    """The web viewer cannot serve (a port another program holds, no privileges): the machine's state."""


def resolve_recording(path: str | Path) -> Path:
    """The ``.rrd`` named by ``path`` (a run folder or the file), checked to be a recording."""
    p = Path(path)
    if p.is_dir():
        rrd = p / RECORDING_NAME
        if not rrd.is_file():
            raise ReplayError(
                f"replay: {p} has no {RECORDING_NAME} (was the run made with --no-record?)"
            )
    elif p.is_file():
        rrd = p
    else:
        raise ReplayError(f"replay: {p} not found; give a run folder or an .rrd file")
    with rrd.open("rb") as f:
        head = f.read(4)
    if not head.startswith(RRD_MAGIC_PREFIX):
        raise ReplayError(f"replay: {rrd} is not a Rerun recording (no .rrd header)")
    import rerun as rr

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a footer-less file warns before it fails below
            recordings = rr.chunk.RrdReader(rrd).recordings()
    except (RuntimeError, ValueError, OSError) as exc:
        first_line = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ReplayError(f"replay: {rrd} is not a readable Rerun recording ({first_line})") from None
    if not recordings:
        raise ReplayError(f"replay: {rrd} holds no recording (only blueprints)")
    return rrd


def rerun_cli() -> list[str]:
    """The command that runs the ``rerun`` binary shipped with the installed rerun-sdk."""
    override = os.environ.get("RERUN_CLI_PATH")
    if override:
        return [override]
    import rerun_cli

    pkg = Path(rerun_cli.__file__).parent
    suffix = ".exe" if sys.platform.startswith("win") else ""
    for candidate in (pkg / "Rerun.app" / "Contents" / "MacOS" / "Rerun", pkg / f"rerun{suffix}"):
        if candidate.is_file():
            return [str(candidate)]
    found = shutil.which("rerun")
    if found:
        return [found]
    raise ReplayError("replay: the rerun viewer is not installed; pip install 'rerun-sdk~=0.41.0'")


def check_bind(bind: str) -> str:
    """``bind`` if it is a literal IP address (no host-name lookup ever leaves the machine)."""
    try:
        return str(ipaddress.ip_address(bind))
    except ValueError:
        raise ReplayError(
            f"replay.bind: expected a literal IP address (127.0.0.1, ::1, 0.0.0.0 for every "
            f"IPv4 interface, :: for every interface), got {bind!r}; host names are not looked up"
        ) from None


def _family(bind: str) -> socket.AddressFamily:
    return socket.AF_INET6 if ":" in bind else socket.AF_INET


def free_port(bind: str) -> int:
    """A TCP port free on ``bind`` right now (the OS picks it)."""
    with socket.socket(_family(bind), socket.SOCK_STREAM) as s:
        s.bind((bind, 0))
        return s.getsockname()[1]


def port_is_free(bind: str, port: int) -> bool:
    """Whether a server could listen on ``bind:port`` now (False: another program holds it)."""
    with socket.socket(_family(bind), socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # a closed socket's TIME_WAIT is free
        try:
            s.bind((bind, port))
            s.listen()
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                return False
            raise
    return True


def listening_ports(pid: int) -> set[int] | None:
    """The TCP ports process ``pid`` listens on (Linux, from /proc); None where there is no /proc.

    A process that has ended, or is ending, listens on none.
    """
    if not Path("/proc/self/net/tcp").exists():
        return None
    inodes = set()
    try:
        for fd in Path(f"/proc/{pid}/fd").iterdir():
            try:
                target = os.readlink(fd)
            except OSError:
                continue
            if target.startswith("socket:["):
                inodes.add(target[8:-1])
    except OSError:
        return set()
    ports = set()
    for table in ("tcp", "tcp6"):
        try:
            lines = Path(f"/proc/{pid}/net/{table}").read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            f = line.split()
            if len(f) > 9 and f[3] == "0A" and f[9] in inodes:  # 0A: LISTEN
                ports.add(int(f[1].rsplit(":", 1)[1], 16))
    return ports


def web_viewer_url(host: str, web_port: int, grpc_port: int) -> str:
    """The address that opens the web viewer already connected to the recording's server."""
    h = f"[{host}]" if ":" in host else host
    proxy = urllib.parse.quote(f"rerun+http://{h}:{grpc_port}/proxy", safe="")
    return f"http://{h}:{web_port}/?url={proxy}"


def web_viewer_command(rrd: Path, *, bind: str, web_port: int, grpc_port: int) -> list[str]:
    """``rerun --serve-web``: serves the file over gRPC and the web viewer over HTTP."""
    return [
        *rerun_cli(),
        "--serve-web",
        "--bind", bind,
        "--web-viewer-port", str(web_port),
        "--port", str(grpc_port),
        str(rrd),
    ]  # fmt: skip


def replay(
    path: str | Path, *, web: bool = False, bind: str = "127.0.0.1", port: int | None = None
) -> int:
    """Open the recording in the native Rerun viewer, or serve the web viewer until stopped.

    The viewer or server is a child that ends when mjland ends: on SIGINT, SIGTERM and
    SIGHUP mjland stops it and returns 0 (a signal already ignored, as under ``nohup``,
    stays ignored), and on Linux the kernel kills it if mjland is killed.
    """
    if web:
        bind = check_bind(bind)
        if port is not None and (isinstance(port, bool) or not isinstance(port, int)
                                 or not 0 <= port < 65536):  # fmt: skip
            raise ReplayError(f"replay.port: must be an integer in 0..65535 (0: any free), got {port!r}")
    rrd = resolve_recording(path)
    if web:
        return _serve_web(rrd, bind=bind, port=port or None)
    if sys.platform.startswith("linux") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    ):
        raise ReplayError(
            "replay: no display (DISPLAY and WAYLAND_DISPLAY unset) for the native viewer; "
            "use --web and open the printed URL in a browser"
        )
    with raising_on_signals(_StopSignal):
        proc = subprocess.Popen(tied_command([*rerun_cli(), str(rrd)]))
        try:
            return proc.wait()
        except (KeyboardInterrupt, _StopSignal):
            return 0
        finally:
            _stop(proc)


def _serve_web(rrd: Path, *, bind: str, port: int | None) -> int:
    wildcard = bind in _WILDCARD_BINDS
    host = "127.0.0.1" if wildcard else bind
    env = dict(os.environ)
    env.setdefault("RUST_LOG", "warn")  # rerun's INFO lines would bury the URL we print
    with raising_on_signals(_StopSignal):
        try:
            # Ports we picked may be taken before rerun binds them: then pick again.
            for _ in range(1 if port else _START_ATTEMPTS):
                web_port, grpc_port = _pick_ports(bind, port)
                cmd = web_viewer_command(rrd, bind=bind, web_port=web_port, grpc_port=grpc_port)
                proc = subprocess.Popen(tied_command(cmd), env=env)
                try:
                    if _wait_listening(proc, host, (web_port, grpc_port)):
                        _announce(rrd, web_viewer_url(host, web_port, grpc_port), wildcard)
                        return proc.wait()
                    timed_out = proc.poll() is None
                    # What a server that did not start in time holds, for the message.
                    held = sorted(listening_ports(proc.pid) or ()) if timed_out else []
                finally:
                    _stop(proc)
                if port and not port_is_free(bind, port):
                    raise ReplayServerError(_in_use(bind, port))
                if timed_out:
                    ports = ", ".join(map(str, held)) if held else "no port"
                    raise ReplayServerError(
                        f"replay: the rerun web viewer was not listening on {bind}:{web_port} "
                        f"after {_SERVER_START_TIMEOUT_S:g} s (still running, listening on {ports})"
                    )
            raise ReplayServerError(
                f"replay: the rerun web viewer did not start on {bind}:{web_port} "
                f"(exit status {proc.returncode})"
            )
        except (KeyboardInterrupt, _StopSignal):
            return 0


def _in_use(bind: str, port: int) -> str:
    return (f"replay.port: {port} on {bind} is in use by another program; "
            "choose another --port, or 0 for any free port")  # fmt: skip


def _pick_ports(bind: str, port: int | None) -> tuple[int, int]:
    """The web viewer's port (``port``, checked free, or one the OS picks) and a distinct gRPC port."""
    try:
        if port and not port_is_free(bind, port):
            raise ReplayServerError(_in_use(bind, port))
        web_port = port or free_port(bind)
        grpc_port = free_port(bind)
        while grpc_port == web_port:
            grpc_port = free_port(bind)
    except OSError as exc:
        if exc.errno == errno.EADDRNOTAVAIL:
            raise ReplayError(f"replay.bind: {bind} is not an address of this machine") from None
        if exc.errno == errno.EACCES:
            raise ReplayServerError(
                f"replay.port: {port} on {bind} needs privileges; use a port >= 1024"
            ) from None
        raise ReplayServerError(f"replay: cannot listen on {bind} ({exc.strerror})") from None
    return web_port, grpc_port


def _announce(rrd: Path, url: str, wildcard: bool) -> None:
    print(f"Serving {rrd} in the Rerun web viewer: {url}", flush=True)
    if wildcard:
        print(
            "Listening on every interface: from another machine, replace 127.0.0.1 "
            "with this machine's address (twice).",
            flush=True,
        )
    print("Open it in a browser with WebGL. Press Ctrl-C to stop.", flush=True)


def _wait_listening(proc: subprocess.Popen, host: str, ports: tuple[int, ...]) -> bool:
    """True once ``proc`` itself listens on every port; False if it died or timed out.

    On Linux the listening sockets are read from /proc, so a port that another program
    holds never counts; elsewhere a connection to each port while ``proc`` lives does.
    """
    deadline = time.monotonic() + _SERVER_START_TIMEOUT_S
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            return False
        owned = listening_ports(proc.pid)
        if owned is not None:
            if set(ports) <= owned:
                return True
        elif all(_accepts(host, p) for p in ports) and proc.poll() is None:
            return True
        time.sleep(0.05)
    return False


def _accepts(host: str, port: int) -> bool:
    try:
        with socket.create_connection((host, port), timeout=0.5):
            return True
    except OSError:
        return False


class _StopSignal(BaseException):
    """SIGTERM or SIGHUP (or SIGINT) asked mjland to stop: unwinds like Ctrl-C."""


def _stop(proc: subprocess.Popen) -> None:
    """Terminate ``proc`` (then kill it after 5 s) and reap it; no signal interrupts this."""
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
