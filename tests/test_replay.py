"""`mjland replay`: clear errors on bad input; `--web` really serves on loopback."""

import math
import queue
import signal
import socket
import subprocess
import sys
import textwrap
import threading
import urllib.request

import numpy as np
import pytest

import mjland  # noqa: F401  (first: sets MUJOCO_GL before anything imports mujoco)
from mjland import replay as rp
from mjland.interfaces import StepRecord
from mjland.record import RerunRecorder

URL_WAIT_S = 30.0  # bounded wait for the server to print its URL (rerun starts in < 1 s here)


def _step(i: int) -> StepRecord:
    t = 0.01 * i
    return StepRecord(
        t_s=t, x_measured=-0.3, x_true=-0.3, x_ref=-0.3, x_predicted=-0.3,
        h_m=2.0 - 0.01 * i, hdot_rel_mps=-0.6, u_mps2=0.0, ground_effect_factor=1.0,
        deck_z_m=0.0, vehicle_z_m=2.0 - 0.01 * i, vehicle_pos=np.array([0.0, 0.0, 2.0]),
        vehicle_quat=np.array([1.0, 0.0, 0.0, 0.0]), deck_pos=np.zeros(3),
        adapted=i % 2 == 0, solved=True, measurement_valid=True,
        frame=np.full((24, 32), 100 + i, dtype=np.uint8),
        flow_points=np.array([[10.0, 10.0]]), flow_vectors=np.array([[math.cos(t), 1.0]]),
    )  # fmt: skip


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("run")
    with RerunRecorder(d / rp.RECORDING_NAME, run_name="replay-test") as rec:
        for i in range(20):
            rec.log_step(_step(i))
    return d


def test_run_folder_and_file_both_resolve(run_dir):
    assert rp.resolve_recording(run_dir) == run_dir / "recording.rrd"
    assert rp.resolve_recording(run_dir / "recording.rrd") == run_dir / "recording.rrd"


def test_missing_path_is_a_clear_error(tmp_path):
    with pytest.raises(rp.ReplayError, match="not found"):
        rp.replay(tmp_path / "no-such-run")


def test_folder_without_recording_is_a_clear_error(tmp_path):
    with pytest.raises(rp.ReplayError, match="no recording.rrd.*--no-record"):
        rp.replay(tmp_path)


def test_non_rrd_file_is_refused(tmp_path):
    f = tmp_path / "metrics.json"
    f.write_text('{"outcome": "touchdown"}\n')
    with pytest.raises(rp.ReplayError, match="not a Rerun recording") as exc:
        rp.replay(f)
    assert "\n" not in str(exc.value)


def test_corrupt_rrd_is_refused(tmp_path, run_dir):
    f = tmp_path / "cut.rrd"
    f.write_bytes((run_dir / "recording.rrd").read_bytes()[:200])  # header only, body cut
    with pytest.raises(rp.ReplayError, match="not a readable Rerun recording") as exc:
        rp.replay(f, web=True)
    assert "\n" not in str(exc.value)
    assert isinstance(exc.value, ValueError)


def test_native_viewer_without_display_says_use_web(run_dir, monkeypatch):
    monkeypatch.setattr(sys, "platform", "linux")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(rp.ReplayError, match="--web"):
        rp.replay(run_dir)


def test_bad_port_is_refused(run_dir):
    with pytest.raises(rp.ReplayError, match="replay.port"):
        rp.replay(run_dir, web=True, port=70000)


def test_web_viewer_url_points_at_the_grpc_proxy():
    url = rp.web_viewer_url("127.0.0.1", 9090, 9877)
    assert url == "http://127.0.0.1:9090/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A9877%2Fproxy"
    assert rp.web_viewer_url("::1", 1, 2).startswith("http://[::1]:1/")


def test_rerun_cli_is_the_installed_sdk_version():
    out = subprocess.run([*rp.rerun_cli(), "--version"], capture_output=True, text=True, timeout=30)
    import rerun

    assert out.returncode == 0
    assert rerun.__version__ in out.stdout


def _read_lines(stream, q):
    for line in stream:
        q.put(line)
    q.put(None)


def test_web_serves_on_loopback_until_interrupted(run_dir):
    code = textwrap.dedent(
        f"""
        from mjland.replay import replay
        raise SystemExit(replay({str(run_dir)!r}, web=True, bind="127.0.0.1"))
        """
    )
    proc = subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    lines: queue.Queue = queue.Queue()
    threading.Thread(target=_read_lines, args=(proc.stdout, lines), daemon=True).start()
    try:
        url = None
        while url is None:
            line = lines.get(timeout=URL_WAIT_S)
            assert line is not None, f"replay exited early: {proc.wait()} {proc.stderr.read()}"
            if "http://" in line:
                url = line[line.index("http://") :].split()[0]
        assert url.startswith("http://127.0.0.1:")
        with urllib.request.urlopen(url, timeout=10) as resp:
            body = resp.read().decode("utf-8", "replace")
        assert resp.status == 200
        assert "Rerun" in body and "<html" in body.lower()
        grpc_port = int(url.rsplit("%3A", 1)[1].split("%2F")[0])
        with socket.create_connection(("127.0.0.1", grpc_port), timeout=5):
            pass  # the recording's gRPC server listens too
        web_port = int(url.split(":")[2].split("/")[0])
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=15) == 0
        with pytest.raises(OSError):  # the rerun server was stopped with it
            socket.create_connection(("127.0.0.1", web_port), timeout=2).close()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
