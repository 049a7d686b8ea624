"""Every class of user-facing failure through the CLI: its exit status, exactly one line on
stderr, no traceback, and nothing left behind that looks like a complete run.

Classes: extreme numbers, paths, corrupt files, a renderer that cannot start, memory,
a full disk (injected OSError, and a real 100 kB tmpfs where a private mount namespace
is allowed), signals (SIGTERM, SIGINT), existing run folders and --force, --debug.
Most cases run ``main()`` in-process (an interpreter per case would cost the fast lane
a minute); the ones that need a fresh process (MUJOCO_GL, signals) run one.
"""

import errno
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from recordings import verify_rrd

from mjland.cli import main
from mjland.results.rundir import RUN_FILES

LONG_NAME = "a" * 300


def _partials(root: Path) -> list[Path]:
    return [p for p in root.rglob("*") if p.name.endswith((".part", ".tmp"))]


def _complete_runs(root: Path) -> list[Path]:
    return [p.parent for p in root.rglob("metrics.json")]


def _one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert lines[0].startswith("mjland: ")
    return lines[0]


@pytest.fixture
def cli(tmp_path, monkeypatch, capsys):
    """cli(*args) -> (status, the one stderr line); run in tmp_path (MUJOCO_LOG.TXT would land here)."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a_file").write_text("x")

    def run(*args):
        status = main([str(a) for a in args])
        return status, capsys.readouterr().err

    return run


# -- extreme numbers, paths, corrupt files: refused before any work, nothing written --------------

def _corrupt_files(tmp_path: Path) -> dict[str, Path]:
    models = Path(__file__).resolve().parents[2] / "models"
    trunc = tmp_path / "trunc.npz"
    trunc.write_bytes((models / "koopman_affine.npz").read_bytes()[:300])
    shutil.copy(models / "koopman_affine.json", tmp_path / "trunc.json")
    badjson = tmp_path / "badjson.npz"
    shutil.copy(models / "koopman_affine.npz", badjson)
    (tmp_path / "badjson.json").write_text('{"format": "mjland-koopman-1", "observ')
    toml = tmp_path / "bad.toml"
    toml.write_text("[run\nh0_m = ")
    xml = tmp_path / "bad.xml"
    xml.write_text("<mujoco><worldbody><body>")
    return {"{trunc}": trunc, "{badjson}": badjson, "{toml}": toml, "{xml}": xml}


BEFORE_WORK = [
    # extreme numbers
    (["land", "--snr-db", "1e6"], "sensor.snr_db"),
    (["land", "--snr-db", "-1e6"], "sensor.snr_db"),
    (["land", "--set", "run.max_time_s=1e-9"], "run.max_time_s"),
    (["land", "--set", "run.max_time_s=1e300"], "run.max_time_s"),
    (["land", "--set", "koopman.window=10000000000"], "koopman.window"),
    (["land", "--sensor", "vision", "--set", "sensor.vision.width=100000"], "sensor.vision.width"),
    (["land", "--h0", "1e308"], "run.h0_m"),
    (["land", "--h0", "1e6"], "run.h0_m"),
    (["land", "--h0", "0.05"], "run.h0_m"),  # below the camera's height above the feet
    (["land", "--v0", "1e308"], "run.v0_mps"),
    (["land", "--v0", "-1e308"], "run.v0_mps"),
    (["land", "--x-ref", "-5"], "run.x_ref"),
    (["land", "--seed", str(10**40)], ".seed: must be an integer"),
    (["land", "--set", "mpc.horizon=1000000"], "mpc.horizon"),
    (["land", "--set", "platform.amplitude_m=1e300"], "platform.amplitude_m"),
    (["land", "--set", "failsafe.abort_after_s=0.1"], "failsafe.abort_after_s"),
    # paths
    (["land", "--out", LONG_NAME], "out"),
    (["land", "--out", "a_file/run"], "out"),
    (["land", "--out", "a_file"], "out"),
    (["train", "--out", "a_file/model.npz"], "out"),
    (["train", "--out", f"{LONG_NAME}.npz"], "out"),
    (["compare", "--out", "a_file/compare"], "out"),
    (["compare", "--out", LONG_NAME], "out"),
    # corrupt files
    (["land", "--set", "koopman.model_file={trunc}"], "koopman model file"),
    (["land", "--set", "koopman.model_file={badjson}"], "koopman model file"),
    (["land", "--config", "{toml}"], "config"),
    (["land", "--set", "scene.model_path={xml}"], "scene.model_path"),
]


class HeavyWorkStarted(BaseException):  # BaseException: nothing may swallow it
    """Raised by the stand-ins of the heavy work: the command got past its checks."""


@pytest.fixture
def no_heavy_work(monkeypatch):
    """Physics steps, training data and compare's landings all fail the test if they start."""
    import mjland.campaigns.compare
    import mjland.training
    from mjland.sim.scene import Scene

    def started(*a, **k):
        raise HeavyWorkStarted

    monkeypatch.setattr(Scene, "step", started)
    monkeypatch.setattr(mjland.training, "generate_data", started)
    monkeypatch.setattr(mjland.campaigns.compare, "run_all", started)


@pytest.mark.parametrize("args, field", BEFORE_WORK, ids=[" ".join(a)[:50] for a, _ in BEFORE_WORK])
def test_refused_in_one_line_before_any_work(cli, tmp_path, no_heavy_work, args, field):
    for key, path in _corrupt_files(tmp_path).items():
        args = [a.replace(key, str(path)) for a in args]
    if args[0] == "land" and "--out" not in args:
        args += ["--out", "run"]
    before = set(tmp_path.iterdir())
    status, err = cli(*args)
    assert status == 2, err
    line = _one_error_line(err)
    assert field in line, line
    assert set(tmp_path.iterdir()) == before, "a refused command must not leave a file or folder"
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_the_heavy_work_guard_can_fail(cli, no_heavy_work):
    with pytest.raises(HeavyWorkStarted):
        cli("land", "--out", "run", "--no-record")


def test_an_existing_run_is_refused_and_kept(cli, tmp_path):
    status, _ = cli("land", "--out", "run", "--no-record")
    assert status == 0
    before = {p.name: p.read_bytes() for p in (tmp_path / "run").iterdir()}
    status, err = cli("land", "--out", "run", "--h0", "3")
    assert status == 2
    assert "already holds a run" in _one_error_line(err) and "--force" in err
    assert {p.name: p.read_bytes() for p in (tmp_path / "run").iterdir()} == before


def test_force_replaces_the_old_run_and_keeps_other_files(cli, tmp_path):
    assert cli("land", "--out", "run")[0] == 0
    (tmp_path / "run" / "notes.txt").write_text("mine")
    status, err = cli("land", "--out", "run", "--no-record", "--force", "--h0", "3")
    assert status == 0, err
    names = {p.name for p in (tmp_path / "run").iterdir()}
    assert names == {"config.toml", "metrics.json", "trajectory.npz", "notes.txt"}  # the old .rrd is gone
    assert json.loads((tmp_path / "run" / "metrics.json").read_text())["h0_m"] == 3.0


def test_every_file_of_a_run_folder_has_the_same_mode(cli, tmp_path):
    old = os.umask(0o027)
    try:
        assert cli("land", "--out", "run")[0] == 0
    finally:
        os.umask(old)
    modes = {p.name: p.stat().st_mode & 0o777 for p in (tmp_path / "run").iterdir()}
    assert set(modes) == set(RUN_FILES)
    assert set(modes.values()) == {0o640}, modes


# -- the machine: renderer, memory, full or read-only disk ------------------------------------------

def test_renderer_that_cannot_start_is_one_line_exit_1(cli, tmp_path, monkeypatch):
    import mujoco

    def no_gl(*a, **k):
        raise mujoco.FatalError("gladLoadGL error")

    monkeypatch.setattr(mujoco, "Renderer", no_gl)
    status, err = cli("land", "--sensor", "vision", "--out", "run")
    assert status == 1
    assert "cannot start off-screen rendering" in _one_error_line(err)
    assert not (tmp_path / "run").exists()


def test_memory_error_is_one_line_exit_1(cli, tmp_path, monkeypatch):
    import mjland.episode

    def no_memory(capacity):
        raise MemoryError("Unable to allocate 74.5 GiB for an array")

    monkeypatch.setattr(mjland.episode, "Trajectory", no_memory)
    status, err = cli("land", "--out", "run")
    assert status == 1
    assert "out of memory" in _one_error_line(err)
    assert not (tmp_path / "run").exists()


class _FullDisk:
    """A binary file whose writes fail with ENOSPC once ``budget`` bytes are written."""

    def __init__(self, f, budget=0):
        self._f, self._left = f, budget

    def write(self, data):
        if len(data) > self._left:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        self._left -= len(data)
        return self._f.write(data)

    def __getattr__(self, name):
        return getattr(self._f, name)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self._f.close()


def _fill_disk(monkeypatch, *, recording: bool, names: tuple[str, ...] = ()):
    """Full disk for the recording's writes and/or the atomic writes of files in ``names``."""
    import builtins

    import mjland.recording.sink
    import mjland.results.rundir

    if recording:
        monkeypatch.setattr(mjland.recording.sink, "open",
                            lambda *a, **k: _FullDisk(builtins.open(*a, **k)), raising=False)  # fmt: skip
    real_open_new = mjland.results.rundir.open_new

    def open_new(path):
        tmp, f = real_open_new(path)
        return tmp, (_FullDisk(f) if Path(path).name in names else f)

    monkeypatch.setattr(mjland.results.rundir, "open_new", open_new)


def test_full_disk_for_the_recording_still_writes_the_metrics(cli, tmp_path, monkeypatch):
    _fill_disk(monkeypatch, recording=True)
    status, err = cli("land", "--out", "run")
    assert status == 1
    line = _one_error_line(err)
    assert "recording not written" in line and "No space left on device" in line
    run = tmp_path / "run"
    assert {p.name for p in run.iterdir()} == {"config.toml", "metrics.json", "trajectory.npz"}
    m = json.loads((run / "metrics.json").read_text())
    assert m["outcome"] == "touchdown" and "No space left on device" in m["recording_error"]


def test_full_disk_for_every_file_leaves_nothing(cli, tmp_path, monkeypatch):
    _fill_disk(monkeypatch, recording=True, names=RUN_FILES)
    status, err = cli("land", "--out", "run")
    assert status == 1
    assert "No space left on device" in _one_error_line(err)
    assert not (tmp_path / "run").exists()
    assert not _partials(tmp_path)


def test_full_disk_at_the_metrics_keeps_the_finished_recording(cli, tmp_path, monkeypatch):
    _fill_disk(monkeypatch, recording=False, names=("metrics.json",))
    status, err = cli("land", "--out", "run")
    assert status == 1
    assert "metrics.json: No space left on device" in _one_error_line(err)
    run = tmp_path / "run"
    assert not _complete_runs(tmp_path) and not _partials(tmp_path)
    assert {p.name for p in run.iterdir()} == {"config.toml", "recording.rrd", "trajectory.npz"}
    verify_rrd(run / "recording.rrd")


def test_read_only_disk_is_one_line_exit_1(cli, tmp_path, monkeypatch):
    import mjland.results.rundir

    def read_only(path):
        raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(path))

    monkeypatch.setattr(mjland.results.rundir, "open_new", read_only)
    status, err = cli("land", "--out", "run")
    assert status == 1
    assert "Read-only file system" in _one_error_line(err)
    assert not (tmp_path / "run").exists()


def _private_tmpfs_works() -> bool:
    if shutil.which("unshare") is None or sys.platform != "linux":
        return False
    r = subprocess.run(["unshare", "-rm", "sh", "-c", "mount -t tmpfs -o size=64k tmpfs /mnt"],
                       capture_output=True)  # fmt: skip
    return r.returncode == 0


@pytest.mark.slow
@pytest.mark.parametrize(
    "size_kb, left", [(600, {"config.toml", "metrics.json", "trajectory.npz"}), (100, None)]
)
def test_a_real_full_disk_small_tmpfs(tmp_path, size_kb, left):
    # A tmpfs in a private mount namespace: the recording (~800 kB) cannot fit in either.
    if not _private_tmpfs_works():
        pytest.skip("no private mount namespace (unshare -rm) here; the injected ENOSPC tests cover it")
    disk = tmp_path / "disk"
    disk.mkdir()
    script = (f"mount -t tmpfs -o size={size_kb}k tmpfs {disk} && "
              f"{sys.executable} -m mjland land --out {disk}/run; echo \"rc=$?\"; "
              f"ls -A {disk} {disk}/run 2>&1")
    r = subprocess.run(["unshare", "-rm", "sh", "-c", script], capture_output=True, text=True, timeout=120)
    assert "rc=1" in r.stdout, r.stdout + r.stderr
    assert "No space left on device" in _one_error_line(r.stderr)  # and nothing from Rerun
    assert ".part" not in r.stdout and ".tmp" not in r.stdout
    if left is None:
        assert "run" not in r.stdout.split("rc=1")[1].split(), r.stdout
    else:
        for name in left:
            assert name in r.stdout
        assert "recording.rrd" not in r.stdout


# -- fresh processes: MUJOCO_GL, signals, --debug ---------------------------------------------------

def _mjland(args, cwd, env=None, **kw):
    return subprocess.run([sys.executable, "-m", "mjland", *map(str, args)], cwd=cwd, capture_output=True,
                          text=True, timeout=120, env={**os.environ, **(env or {})}, **kw)  # fmt: skip


def test_unknown_mujoco_gl_is_one_line_exit_1(tmp_path):
    r = _mjland(["land", "--out", "run"], tmp_path, env={"MUJOCO_GL": "nosuchgl"})
    assert r.returncode == 1, r.stderr
    assert "MUJOCO_GL" in _one_error_line(r.stderr)
    assert list(tmp_path.iterdir()) == []


def test_debug_shows_the_traceback(cli):
    from mjland.config import ConfigError

    with pytest.raises(ConfigError, match="run.h0_m"):
        main(["--debug", "land", "--h0", "-1"])


@pytest.mark.slow
@pytest.mark.parametrize("sig, status", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_signal_mid_run_ends_interrupted_with_a_valid_run_folder(tmp_path, sig, status):
    out = tmp_path / "run"
    # x_ref = -0.01: a descent that would take minutes, so the signal surely lands mid-flight.
    proc = subprocess.Popen(
        [sys.executable, "-m", "mjland", "land", "--x-ref", "-0.01", "--set", "run.max_time_s=600",
         "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not (out / ".recording.rrd.part").exists():
            time.sleep(0.02)
        time.sleep(0.5)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == status, err
    assert signal.Signals(sig).name in _one_error_line(err)
    m = json.loads((out / "metrics.json").read_text())
    assert m["outcome"] == "interrupted" and 0 < m["iterations"] < 60000
    assert not _partials(tmp_path)
    verify_rrd(out / "recording.rrd")


def test_previous_signal_handlers_are_restored(tmp_path):
    from mjland.config import Config
    from mjland.landing import land

    def mine(signum, frame):
        pass

    old = signal.signal(signal.SIGTERM, mine)
    try:
        land(Config().with_overrides({"run": {"max_time_s": 0.1}}), out_dir=tmp_path / "r", record=False)
        assert signal.getsignal(signal.SIGTERM) is mine
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGTERM, old)
