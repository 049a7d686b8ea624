"""Bad input through the CLI: exit status 2, one line naming the field, no run folder."""

import subprocess
import sys

import pytest


def _run(args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "mjland", *args], cwd=cwd, capture_output=True, text=True, timeout=120
    )


@pytest.fixture
def bad_toml(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[run]\nh0_m = 5.0\nwobble = 1\n")
    return p


@pytest.mark.parametrize(
    "args, field",
    [
        (["land", "--h0", "-1"], "run.h0_m"),
        (["land", "--snr-db", "nan"], "--snr-db"),
        (["land", "--scheme", "pid"], "--scheme"),
        (["land", "--sensor", "lidar"], "--sensor"),
        (["land", "--config", "{bad_toml}"], "run.wobble"),
        (["land", "--config", "{missing}"], "config"),
        (["land", "--out", "{a_file}"], "out"),
        (["land", "--set", "run.h0_m"], "--set"),
        (["land", "--set", "mpc.horizon=0"], "mpc.horizon"),
        (["land", "--set", "sea.state=7"], "sea.state"),
        (["land", "--set", "sea.state=1"], "sea.state"),
        (["land", "--set", "wind.mean_speed_mps=25"], "wind.mean_speed_mps"),
        (["land", "--set", "wind.mean_speed_mps=-1"], "wind.mean_speed_mps"),
        (["land", "--set", "wind.turbulence='gale'"], "wind.turbulence"),
        (["land", "--set", "imu.noise_scale=1000"], "imu.noise_scale"),
        (["land", "--set", "motors.time_constant_s=2"], "motors.time_constant_s"),
        (["land", "--sensor", "vision", "--set", "camera.drop_probability=0.95"], "camera.drop_probability"),
        (["land", "--set", "camera.latency_s=1.0"], "camera.latency_s"),
        (["land", "--scheme", "pi", "--set", "baselines.pi.kp=-1"], "baselines.pi.kp"),
        (["land", "--set", "baselines.adaptive_pi.reduction=1.5"], "baselines.adaptive_pi.reduction"),
        (["land", "--set", "run.settle_s=-1"], "run.settle_s"),
        (["land", "--set", "vehicle.max_tilt_deg=90"], "vehicle.max_tilt_deg"),
        (["land", "--set", "vehicle.tipover_deg=0"], "vehicle.tipover_deg"),
        (["land", "--set", "sensor.vision.latency_compensation_s='auto'"],
         "sensor.vision.latency_compensation_s"),
        (["land", "--set", "vehicle.motor_time_constant_s='auto'"], "vehicle.motor_time_constant_s"),
        (["land", "--set", "sensor_loss.duration_s=-1"], "sensor_loss.duration_s"),
        (["land", "--set", "sensor_loss.below_m=0"], "sensor_loss.below_m"),
        (["sweep", "--n", "1000000000"], "sweep.n"),
        (["bench", "gpu"], "gpu"),
        (["replay", "{missing}"], "replay"),
        (["replay", "{a_file}"], "replay"),
    ],
)
def test_bad_input_exits_2_with_one_line(args, field, tmp_path, bad_toml):
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    subs = {"{bad_toml}": str(bad_toml), "{missing}": str(tmp_path / "none.toml"), "{a_file}": str(a_file)}
    args = [subs.get(a, a) for a in args]
    before = set(tmp_path.iterdir())
    r = _run([*args, "--out", str(tmp_path / "run")] if "--out" not in args and args[0] == "land" else args,
             cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert "Traceback" not in r.stderr
    assert field in lines[0]
    assert set(tmp_path.iterdir()) == before, "a bad command must not leave a run folder"
