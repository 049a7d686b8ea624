"""`mjland bench sim`'s landing figures: a real cold child landing, and the median over repeats."""

import pytest

from mjland.bench import landing


def test_a_cold_synthetic_child_landing_reports_its_times():
    res = landing.cold_landing("synthetic", record=False)
    assert res["outcome"] == "touchdown" and res["touchdown_speed_mps"] <= 0.1
    assert res["settle_s"] == 0.0  # nothing pushes the vehicle in the paper's world: no hover
    assert res["sim_time_s"] > 5.0 and 0.0 < res["wall_time_s"] < res["sim_time_s"]
    assert res["recording_mb"] is None  # no recording asked for


def test_a_condition_with_its_own_sensor_table_still_flies_the_sensor_asked_for():
    # The camera rungs carry [sensor.vision] latency_compensation_s; a shallow merge once dropped
    # kind = "vision" and timed a synthetic landing as rtf_vision_at_sea_camera.
    over = {"sensor": {"vision": {"latency_compensation_s": 0.03}}, "run": {"max_time_s": 0.5}}
    res = landing.cold_landing("vision", record=False, overrides=over)
    assert res["sensor"] == "vision" and res["sim_time_s"] == pytest.approx(0.5, abs=0.02)


def test_rtf_is_the_median_of_the_synthetic_repeats(monkeypatch):
    # Vision first, then five synthetic and vision without a recording; then the same at sea
    # (every disturbance on, a 2 s settling hover simulated first), the vision one twice:
    # without and with the camera's imperfections.
    walls = iter([2.0, 0.5, 0.25, 0.2, 1.0, 0.1, 1.6, 4.8, 6.0, 1.2, 0.6, 0.48, 2.4, 0.24])
    seen = []

    def fake(sensor, record, overrides=None):
        seen.append(overrides or {})
        return {"sim_time_s": 10.0, "settle_s": 2.0 if overrides else 0.0, "wall_time_s": next(walls),
                "outcome": "touchdown", "touchdown_speed_mps": 0.03, "recording_mb": 1.0 if record else None,
                "peak_memory_mb": 100.0}

    monkeypatch.setattr(landing, "cold_landing", fake)
    out = landing.bench_landing()
    assert out["rtf_vision"] == 5.0
    assert out["rtf_synthetic"] == 40.0  # median of 20, 40, 50, 10, 100
    assert (out["rtf_synthetic_min"], out["rtf_synthetic_max"], out["rtf_synthetic_runs"]) == (10.0, 100.0, 5)
    assert out["synthetic_runs_identical"]
    assert out["rtf_vision_no_record"] == 6.25  # 10 s in 1.6 s
    # Every simulated second counts, the hover's too: 12 s in 4.8 s; the landing's alone 10 / 4.8.
    assert out["rtf_vision_at_sea"] == 2.5
    assert out["rtf_vision_at_sea_landing_only"] == pytest.approx(10 / 4.8)
    assert out["rtf_synthetic_at_sea"] == 20.0  # median of 12 / (1.2, 0.6, 0.48, 2.4, 0.24)
    assert out["rtf_vision_at_sea_camera"] == 2.0
    assert seen[:7] == [{}] * 7 and all(o["sea"]["state"] == 4 and o["imu"]["enabled"] for o in seen[7:])
    assert "camera" not in seen[7] and seen[8]["camera"]["read_noise_dn"] > 0.0
    assert all("camera" not in o for o in seen[9:])
    with pytest.raises(ValueError, match="synthetic_repeats"):
        landing.bench_landing(synthetic_repeats=0)
