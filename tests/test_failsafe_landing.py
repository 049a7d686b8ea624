"""The failsafe in real landings: the sensor dies mid-descent (held flow, black or failing frames)."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from recordings import verify_rrd

from mjland.config import Config
from mjland.config.presets import load_preset
from mjland.landing import land
from mjland.recording.entities import CONTROL_FAILSAFE, EVENT_LOG
from mjland.results.trajectory import load_trajectory
from mjland.types import FlowMeasurement

MAX_IMPACT_MPS = 0.5  # the bar: never meet the deck faster than this while blind


class DeadBetween:
    """Wraps a sensor: from ``t_from`` to ``t_to`` (sim s) it returns its last value, invalid."""

    def __init__(self, inner, t_from: float, t_to: float = math.inf):
        self.inner, self.t_from, self.t_to = inner, t_from, t_to
        self.held = FlowMeasurement(0.0, valid=False, reason="no measurement yet")
        self.invalid_frames = 0

    def reset(self):
        self.inner.reset()

    def close(self):
        self.inner.close()

    @property
    def last_frame(self):
        return getattr(self.inner, "last_frame", None)

    def measure(self, scene):
        m = self.inner.measure(scene)
        if self.t_from <= scene.time_s < self.t_to:
            self.invalid_frames += 1
            h = self.held
            return FlowMeasurement(h.divergence, h.ventral_x, h.ventral_y, valid=False, reason="test: dead")
        self.held = m
        return m


def _land_blind(config, t_from, t_to=math.inf, **kwargs):
    """``land(config, **kwargs)`` with the config's own sensor dead from ``t_from`` to ``t_to``, passed in."""
    from mjland.compose import make_scene
    from mjland.sensing.sensors import make_sensor

    scene = make_scene(config)  # the sensor's scene goes in with it
    sensor = DeadBetween(make_sensor(config, scene, config.run.seed), t_from, t_to)
    try:
        return land(config, scene=scene, sensor=sensor, **kwargs)
    finally:
        sensor.close()
        scene.close()


def _closing_speed_at_contact(traj) -> float | None:
    hits = np.flatnonzero(traj["gear_clearance_m"] <= 0.0)
    return None if not hits.size else float(-traj["hdot_rel_mps"][hits[0]])


def _read_recording(rrd: Path) -> dict:
    import rerun as rr

    chunks: dict[str, list] = {}
    for chunk in rr.chunk.RrdReader(rrd).stream():
        chunks.setdefault(str(chunk.entity_path), []).append(chunk.to_record_batch())
    return chunks


def _column(batches, name):
    return [v for b in batches if name in b.schema.names for v in b.column(name).to_pylist()]


def _recorded_failsafe(rrd: Path) -> tuple[list[float], list[str]]:
    chunks = _read_recording(rrd)
    flags = [v[0] for v in _column(chunks.get("/" + CONTROL_FAILSAFE, chunks.get(CONTROL_FAILSAFE, [])),
                                   "Scalars:scalars")]  # fmt: skip
    texts = [v[0] for v in _column(chunks.get("/" + EVENT_LOG, chunks.get(EVENT_LOG, [])), "TextLog:text")]
    return flags, texts


def test_synthetic_sensor_dead_from_mid_descent_stops_and_ends_sensor_lost(tmp_path):
    out = tmp_path / "lost"
    # The paper's start: h = 1.27 m, descending at 0.38 m/s.
    r = _land_blind(Config(), t_from=5.0, out_dir=out, record=True)
    m = r.metrics
    assert m["outcome"] == "fault" and m["fault_reason"] == "sensor lost", m
    assert m["touchdown_speed_mps"] is None
    fs = Config().failsafe
    assert m["failsafe_engagements"] == 1
    assert m["failsafe_time_s"] == pytest.approx(fs.abort_after_s - fs.hold_after_s, abs=0.011)
    assert m["longest_sensor_gap_s"] == pytest.approx(fs.abort_after_s, abs=0.011)
    traj = load_trajectory(out / "trajectory.npz")
    assert _closing_speed_at_contact(traj) is None
    assert traj["gear_clearance_m"].min() > 0.5
    assert traj["hdot_rel_mps"][-1] > 0.0, "the descent was not stopped"
    assert int(traj["failsafe_engaged"].sum()) == round(m["failsafe_time_s"] / 0.01)
    assert json.loads((out / "metrics.json").read_text()) == m
    verify_rrd(out / "recording.rrd")
    flags, texts = _recorded_failsafe(out / "recording.rrd")
    assert sum(flags) == traj["failsafe_engaged"].sum()
    assert any(t.startswith("failsafe engaged") for t in texts)
    assert any(t.startswith("sensor lost") for t in texts)


def test_synthetic_sensor_back_after_half_a_second_lands(tmp_path):
    r = _land_blind(Config(), t_from=5.0, t_to=5.5, out_dir=tmp_path / "back", record=True)
    m, traj, fs = r.metrics, r.trajectory, Config().failsafe
    assert m["outcome"] == "touchdown", m
    assert m["touchdown_speed_mps"] <= 0.1
    assert m["failsafe_engagements"] == 1
    # Engaged from the hold on, and on through release_after_s of valid measurements.
    assert m["failsafe_time_s"] == pytest.approx(0.5 - fs.hold_after_s + fs.release_after_s, abs=0.011)
    engaged = traj["failsafe_engaged"].astype(bool)
    confirming = engaged & traj["measurement_valid"].astype(bool)
    assert round(confirming.sum() * 0.01, 2) == pytest.approx(fs.release_after_s - 0.01)
    # The controller was shown those steps as invalid: no adaptation, no solve on them.
    assert not traj["adapted"][confirming].any() and not traj["solved"][confirming].any()
    assert traj["solved"][~engaged & traj["measurement_valid"].astype(bool)].any()
    _, texts = _recorded_failsafe(tmp_path / "back" / "recording.rrd")
    assert any(t.startswith("failsafe released: sensor valid again for 0.20 s") for t in texts)


def test_failsafe_off_keeps_the_old_behaviour():
    cfg = Config().with_overrides({"failsafe": {"enabled": False}})
    m = _land_blind(cfg, t_from=5.0, record=False).metrics
    assert m["failsafe_engagements"] == 0 and m["outcome"] != "fault"


@pytest.mark.parametrize("x_ref", [-0.6, -1.0])
def test_steep_descent_from_20_m_lost_high_up_stops(x_ref):
    # The envelope's corner: 20 m, the steepest references; dead 2 s into the descent.
    cfg = Config().with_overrides({"run": {"h0_m": 20.0, "v0_mps": 0.0, "x_ref": x_ref}})
    r = _land_blind(cfg, t_from=2.0, record=False)
    assert r.metrics["fault_reason"] == "sensor lost", r.metrics
    assert _closing_speed_at_contact(r.trajectory) is None
    assert r.trajectory["hdot_rel_mps"][-1] > -0.05


def _vision_config(h0=2.0):
    over = load_preset("vision_lag_tolerant")
    over["sensor"]["kind"] = "vision"
    return Config().with_overrides(over | {"run": {"h0_m": h0, "v0_mps": 0.0, "max_time_s": 20.0}})


@pytest.fixture
def frames_fail_from(monkeypatch):
    """frames_fail_from(t, how, until=inf): camera frames black (or the render raising) in [t, until)."""
    from mjland.sensing.camera import Camera

    real = Camera.render_gray

    def install(t_from, how="black", t_to=math.inf):
        def render_gray(self, data):
            frame = real(self, data)
            if t_from <= data.time < t_to:
                if how == "raise":
                    raise RuntimeError("test: the renderer died")
                return np.zeros_like(frame)
            return frame

        monkeypatch.setattr(Camera, "render_gray", render_gray)

    return install


@pytest.mark.render
@pytest.mark.slow
@pytest.mark.parametrize("how", ["black", "raise"])
def test_vision_frames_lost_mid_descent_never_hit_the_deck(frames_fail_from, tmp_path, how):
    frames_fail_from(3.0, how)
    out = tmp_path / how
    m = land(_vision_config(), out_dir=out, record=True).metrics
    assert m["outcome"] == "fault" and m["fault_reason"] == "sensor lost", m
    traj = load_trajectory(out / "trajectory.npz")
    speed = _closing_speed_at_contact(traj)
    assert speed is None or speed <= MAX_IMPACT_MPS, speed
    assert m["invalid_frames"] >= 0.9 * m["longest_sensor_gap_s"] / 0.01
    assert m["failsafe_engagements"] == 1
    verify_rrd(out / "recording.rrd")


@pytest.mark.render
@pytest.mark.slow
def test_vision_frames_back_after_a_gap_land(frames_fail_from, tmp_path):
    frames_fail_from(3.0, "black", t_to=3.6)
    m = land(_vision_config(), out_dir=tmp_path / "back", record=True).metrics
    assert m["failsafe_engagements"] >= 1
    assert m["outcome"] == "touchdown", m
    assert m["touchdown_speed_mps"] <= 0.1
