"""`mjland bench sim`: microseconds per 0.01 s control step of the simulated world, beside bare MuJoCo.

One control step = the inner loop (u -> 4 thrusts) + 5 physics substeps, each
mj_step1 -> the world parts' substep hooks (ground effect: 4 rays and zeta;
the deck servo's set-point; first contact) -> mj_step2. Timed in batches of steps
while the vehicle hovers in ground effect over the heaving deck (at sea: 3 m up, clear of
the sea's heave), each batch followed
by a batch of bare ``mj_step`` calls on the same model (the same substeps with no
hook), so the two see the same machine load; the median over batches is reported (the
machine is shared, so the median, not the mean, is the honest figure) and the ratio of
the medians. The same for the at-sea world (sea state 4, wind with moderate
turbulence, IMU errors, rotor lag: every part on), so the off path's cost can be read
beside the on path's.
"""

from __future__ import annotations

import statistics
import time


def _interleaved(config, h0_m: float, repeats: int, steps: int) -> tuple[list[float], list[float], int]:
    """(us per Scene control step, us per n_substeps bare mj_step calls, n_substeps), batch by batch."""
    import mujoco

    from mjland.compose import make_scene

    with make_scene(config) as scene:
        m, d = scene.model, scene.data
        n = scene.n_substeps
        per_step, bare = [], []
        for _ in range(repeats):
            scene.reset(h0_m, 0.0)
            t0 = time.perf_counter()
            for _ in range(steps):
                scene.step(0.0)
            per_step.append((time.perf_counter() - t0) / steps * 1e6)
            scene.reset(h0_m, 0.0)
            t0 = time.perf_counter()
            for _ in range(steps):
                mujoco.mj_step(m, d, n)
            bare.append((time.perf_counter() - t0) / steps * 1e6)
    return per_step, bare, n


def bench_sim(repeats: int = 30, steps_per_repeat: int = 200) -> dict:
    """{"physics_step_us": median us per control step, its spread, bare MuJoCo's, the ratio; at sea alike}."""
    from mjland.campaigns.sweep.conditions import CONDITIONS
    from mjland.config import Config

    per_step, bare, substeps = _interleaved(Config(), 0.6, repeats, steps_per_repeat)
    sea = Config().with_overrides(CONDITIONS["ss4_wind5_moderate"])
    sea_step, sea_bare, _ = _interleaved(sea, 3.0, repeats, steps_per_repeat)  # clear of the sea's heave
    step_us, bare_us = statistics.median(per_step), statistics.median(bare)
    sea_us, sea_bare_us = statistics.median(sea_step), statistics.median(sea_bare)
    return {
        "physics_step_us": round(step_us, 2),
        "physics_step_us_min": round(min(per_step), 2),
        "physics_step_us_max": round(max(per_step), 2),
        "mujoco_only_step_us": round(bare_us, 2),
        "physics_step_x_mujoco": round(step_us / bare_us, 2),
        "at_sea_step_us": round(sea_us, 2),
        "at_sea_mujoco_only_step_us": round(sea_bare_us, 2),
        "at_sea_step_x_mujoco": round(sea_us / sea_bare_us, 2),
        "substeps_per_step": substeps,
        "steps_timed": repeats * steps_per_repeat,
        "target_physics_step_us": 100.0,
        "target_physics_step_x_mujoco": 3.0,
    }


if __name__ == "__main__":
    import json

    print(json.dumps(bench_sim()))
