"""Whole-landing figures for ``mjland bench sim``: real-time factors, recording size, memory.

Each landing runs in a fresh subprocess so its peak resident memory is its own
(``ru_maxrss`` of the child) and nothing warmed up by another run is shared.
The synthetic landing is short and the machine may be shared, so its real-time factor
is the median of five such cold landings (their spread is reported beside it); the
vision landing, many times longer, runs once. The ``*_at_sea`` figures fly the
same landings with every at-sea disturbance on (``_at_sea_bench``: the at-sea target condition,
sea state 4, 5 m/s wind with moderate turbulence, IMU noise, 30 ms rotor lag; docs/at_sea.md);
``rtf_vision_at_sea_camera`` adds every camera imperfection (``ss4_wind5_moderate_camera``:
noise, lighting, blur, drops, latency), so on the vision sensor every disturbance is on.

A real-time factor is every simulated second over the wall seconds that simulated it: at sea
the vehicle first settles its wind trim in a hover (``mjland.control.preroll``, rendered and
estimated like the landing), so its seconds count beside the landing's (``*_landing_only``:
the landing's seconds alone, over the same wall time). The calm vision landing flies twice,
with the recording (``rtf_vision``, its size and memory) and without (``rtf_vision_no_record``,
the at-sea vision landings' reference: they fly without one).
"""

from __future__ import annotations

import json
import resource
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

_CHILD = r"""
import json, sys, time
import mjland
from mjland.config import Config, merge_overrides
from mjland.control.preroll import settle_steps
from mjland.landing import land
sensor, record, out = sys.argv[1], sys.argv[2] == "1", sys.argv[3]
extra = json.loads(sys.argv[4]) if len(sys.argv) > 4 else {}
# Key by key: a condition's own [sensor] table must not drop the sensor's kind.
cfg = Config().with_overrides(merge_overrides({"sensor": {"kind": sensor}}, extra))  # no preset
r = land(cfg, out_dir=out, record=record)
m = r.metrics
settle_s = settle_steps(cfg) * cfg.scene.control_dt_s  # simulated too, before the landing's t = 0
print(json.dumps({"sim_time_s": m["sim_time_s"], "settle_s": settle_s, "wall_time_s": m["wall_time_s"],
                  "sensor": cfg.sensor.kind,
                  "outcome": m["outcome"], "touchdown_speed_mps": m["touchdown_speed_mps"]}))
"""


def _at_sea_bench(camera: bool = False) -> dict:
    """The overrides of the at-sea ladder's target condition (with the camera's imperfections)."""
    from mjland.campaigns.sweep.conditions import CONDITIONS

    return CONDITIONS["ss4_wind5_moderate_camera" if camera else "ss4_wind5_moderate"]


def cold_landing(sensor: str, record: bool, overrides: dict | None = None) -> dict:
    """One default landing (plus ``overrides``) in a fresh process: times, outcome, recording, memory."""
    with tempfile.TemporaryDirectory(prefix="mjland-bench-") as tmp:
        out = Path(tmp) / "run"
        before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        proc = subprocess.run(
            [sys.executable, "-c", _CHILD, sensor, "1" if record else "0", str(out),
             json.dumps(overrides or {})],
            capture_output=True, text=True, check=True,
        )
        peak_kb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        res = json.loads(proc.stdout.strip().splitlines()[-1])
        if res["sensor"] != sensor:  # a figure for one sensor must never come from the other
            raise RuntimeError(f"bench landing asked for the {sensor} sensor but flew {res['sensor']}")
        rrd = out / "recording.rrd"
        res["recording_mb"] = rrd.stat().st_size / 1e6 if rrd.exists() else None
        # RUSAGE_CHILDREN reports the largest child so far; only trust a new maximum.
        res["peak_memory_mb"] = peak_kb / 1024 if peak_kb > before else None
    return res


def _rtf(res: dict) -> float:
    """Simulated seconds (the settling hover's too) per wall second of one cold landing."""
    return (res["sim_time_s"] + res.get("settle_s", 0.0)) / res["wall_time_s"]


def bench_landing(quick: bool = False, synthetic_repeats: int | None = None) -> dict:
    """Real-time factors of a full default landing: synthetic without recording, vision with."""
    repeats = synthetic_repeats if synthetic_repeats is not None else (1 if quick else 5)
    if repeats < 1:
        raise ValueError(f"synthetic_repeats: must be >= 1, got {repeats}")
    vis = cold_landing("vision", record=True)  # first, so RUSAGE_CHILDREN's maximum is its own
    syn = [cold_landing("synthetic", record=False) for _ in range(repeats)]
    rtf = [_rtf(r) for r in syn]
    vis_bare = cold_landing("vision", record=False)
    sea = _at_sea_bench()
    vis_sea = cold_landing("vision", record=False, overrides=sea)
    vis_cam = cold_landing("vision", record=False, overrides=_at_sea_bench(camera=True))
    syn_sea = [cold_landing("synthetic", record=False, overrides=sea) for _ in range(repeats)]
    rtf_sea = [_rtf(r) for r in syn_sea]
    return {
        "rtf_synthetic": statistics.median(rtf),
        "rtf_synthetic_min": min(rtf),
        "rtf_synthetic_max": max(rtf),
        "rtf_synthetic_runs": repeats,
        "rtf_vision": _rtf(vis),
        "rtf_vision_no_record": _rtf(vis_bare),
        # Cold landings from one config are bit-for-bit repeats: same outcome and speed.
        "synthetic_runs_identical": len({(r["outcome"], r["touchdown_speed_mps"]) for r in syn}) == 1,
        "synthetic_outcome": syn[-1]["outcome"],
        "synthetic_touchdown_speed_mps": syn[-1]["touchdown_speed_mps"],
        "vision_outcome": vis["outcome"],
        "vision_touchdown_speed_mps": vis["touchdown_speed_mps"],
        "vision_recording_mb": vis["recording_mb"],
        "vision_peak_memory_mb": vis["peak_memory_mb"],
        # Every at-sea disturbance on (targets: rtf_synthetic >= 40, rtf_vision >= 2).
        "rtf_synthetic_at_sea": statistics.median(rtf_sea),
        "rtf_vision_at_sea": _rtf(vis_sea),
        "rtf_vision_at_sea_landing_only": vis_sea["sim_time_s"] / vis_sea["wall_time_s"],
        "rtf_vision_at_sea_camera": _rtf(vis_cam),
        "vision_at_sea_camera_outcome": vis_cam["outcome"],
        "synthetic_at_sea_outcome": syn_sea[-1]["outcome"],
        "vision_at_sea_outcome": vis_sea["outcome"],
    }
