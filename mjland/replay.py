"""`mjland replay`: open a run's Rerun recording in the native viewer or serve the web viewer."""

from __future__ import annotations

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

RECORDING_NAME = "recording.rrd"
RRD_MAGIC_PREFIX = b"RRF"  # every .rrd begins "RRF" + format version ("RRF2" in Rerun 0.41)
_WILDCARD_BINDS = ("0.0.0.0", "::", "")
_SERVER_START_TIMEOUT_S = 20.0


class ReplayError(InputError):
    """The recording cannot be replayed (missing, not a recording, no viewer); says why."""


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


def free_port(bind: str) -> int:
    """A TCP port free on ``bind`` right now (the OS picks it)."""
    family = socket.AF_INET6 if ":" in bind else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as s:
        s.bind((bind, 0))
        return s.getsockname()[1]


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
    """Open the recording in the native Rerun viewer, or serve the web viewer until Ctrl-C."""
    rrd = resolve_recording(path)
    if web:
        return _serve_web(rrd, bind=bind, port=port)
    if sys.platform.startswith("linux") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    ):
        raise ReplayError(
            "replay: no display (DISPLAY and WAYLAND_DISPLAY unset) for the native viewer; "
            "use --web and open the printed URL in a browser"
        )
    try:
        return subprocess.call([*rerun_cli(), str(rrd)])
    except KeyboardInterrupt:
        return 130


def _serve_web(rrd: Path, *, bind: str, port: int | None) -> int:
    if port is not None and not (isinstance(port, int) and 0 <= port < 65536):
        raise ReplayError(f"replay.port: must be an integer in 0..65535 (0: any free), got {port!r}")
    try:
        web_port = port if port else free_port(bind)
        grpc_port = free_port(bind)
        while grpc_port == web_port:
            grpc_port = free_port(bind)
    except OSError as exc:
        raise ReplayError(f"replay.bind: cannot listen on {bind!r} ({exc.strerror})") from None
    wildcard = bind in _WILDCARD_BINDS
    host = "127.0.0.1" if wildcard else bind
    env = dict(os.environ)
    env.setdefault("RUST_LOG", "warn")  # rerun's INFO lines would bury the URL we print
    proc = subprocess.Popen(
        web_viewer_command(rrd, bind=bind, web_port=web_port, grpc_port=grpc_port), env=env
    )
    try:
        if not _wait_listening(host, web_port, proc):
            code = proc.poll()
            raise ReplayError(
                f"replay: the rerun web viewer did not start on {bind}:{web_port}"
                + (f" (exit status {code})" if code is not None else "")
            )
        url = web_viewer_url(host, web_port, grpc_port)
        print(f"Serving {rrd} in the Rerun web viewer: {url}", flush=True)
        if wildcard:
            print(
                "Listening on every interface: from another machine, replace 127.0.0.1 "
                "with this machine's address (twice).",
                flush=True,
            )
        print("Press Ctrl-C to stop.", flush=True)
        return proc.wait()
    except KeyboardInterrupt:
        return 0
    finally:
        _stop(proc)


def _wait_listening(host: str, port: int, proc: subprocess.Popen) -> bool:
    """True once ``host:port`` accepts connections; False if the server died or timed out."""
    deadline = time.monotonic() + _SERVER_START_TIMEOUT_S
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            return False
        try:
            with socket.create_connection((host, port), timeout=0.5):
                return True
        except OSError:
            time.sleep(0.05)
    return False


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
