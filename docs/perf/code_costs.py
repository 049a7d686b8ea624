"""The costs behind choices the code makes for speed, measured side by side in one process.

Usage: ``python docs/perf/code_costs.py`` (a few seconds; prints one line per choice, the
median of repeated batches). docs/architecture.md, "Costs behind the code", quotes its
output and names the host; the code itself says only why it does what it does.

- ``mjland.control.osqp_solver``: the OSQP extension object called directly against the
  public ``osqp.OSQP`` wrapper, per MPC solve of the shipped model;
- ``mjland.sim.scene.physics``: the inner loop's command on plain floats against numpy
  views;
- ``mjland.sim.ground_effect``: the four rotors' factors by the scalar function against one
  numpy call on a 4-element array;
- ``mjland.sim.world.ground_effect``: the four rotors' rays over the level deck written out
  against four ``mj_ray`` calls, per substep;
- ``mjland.recording.recorder``: one ``rr.log`` per scalar against one ``send_columns`` per
  100 steps, per scalar and step;
- ``mjland.estimation.plane_motion``: the weighted normal equations against a least-squares
  (SVD) solve of the same 6-unknown, 400-row system;
- ``import rerun`` in a fresh interpreter (what ``--no-record`` runs never pay).
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time

import numpy as np


def per_call_us(fn, n: int, batches: int = 7) -> float:
    """Median over ``batches`` of the mean time of ``n`` calls of ``fn`` (microseconds)."""
    out = []
    for _ in range(batches):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        out.append((time.perf_counter() - t0) / n * 1e6)
    return statistics.median(out)


def osqp() -> str:
    from dataclasses import replace

    from mjland.config import Config
    from mjland.control.mpc import KoopmanMPC
    from mjland.landing import load_model

    cfg = Config()
    model = load_model(cfg)
    obs = model.make_observables()
    zs = [obs.lift(x) for x in -0.3 + 0.02 * np.sin(np.arange(500) * 0.1)]
    solvers = {}
    for public in (False, True):
        mpc = KoopmanMPC.from_config(cfg.mpc, model.A, model.B, model.C, cfg.run.x_ref,
                                     constant_index=obs.constant_index)  # fmt: skip
        mpc.settings = replace(mpc.settings, use_public_api=public)
        mpc.reset_warm_start()
        solvers[public] = mpc
    times: dict[bool, list[float]] = {False: [], True: []}
    for _ in range(7):  # alternating batches: both see the same host
        for public, mpc in solvers.items():
            t0 = time.perf_counter()
            for z in zs:
                mpc.solve(z)
            times[public].append((time.perf_counter() - t0) / len(zs) * 1e6)
    raw, pub = statistics.median(times[False]), statistics.median(times[True])
    return (
        f"osqp_solver: MPC solve {raw:.1f} us on the extension object, {pub:.1f} us through the "
        f"public wrapper (+{pub - raw:.1f} us)"
    )


def inner_loop() -> str:
    from mjland.config import Config
    from mjland.sim.scene import Scene

    scene = Scene(Config(), textures=False)
    loop = scene.inner_loop
    quat, gyro = scene.vehicle_quat, scene.body_rates
    ql, gl = quat.tolist(), gyro.tolist()
    u = 0.1
    plain = per_call_us(lambda: loop.command(u, ql, gl, (0.01, -0.02)), 20000)
    arrays = per_call_us(lambda: loop.command(np.float64(u), quat, gyro, np.array([0.01, -0.02])), 20000)
    scene.close()
    ratio = arrays / plain
    return f"physics: inner-loop command {plain:.1f} us on floats, {arrays:.1f} us on numpy ({ratio:.1f}x)"


def ground_effect() -> str:
    from mjland.config import Config
    from mjland.sim.ground_effect import ground_effect_factor, make_factor_function
    from mjland.sim.scene import Scene

    scene = Scene(Config(), textures=False)
    geo = scene.geometry  # the shipped vehicle's R, d, b
    scene.close()
    f = make_factor_function(geo, 2.0, 1.8)
    z = [0.3, 0.31, 0.29, 0.305]
    za = np.array(z)
    scalar = per_call_us(lambda: [f(z[0]), f(z[1]), f(z[2]), f(z[3])], 20000)
    vector = per_call_us(lambda: ground_effect_factor(za, geo, 2.0, 1.8), 20000)
    return (f"ground_effect: four rotors' factors {scalar:.1f} us by the scalar function, {vector:.1f} us "
            f"by one numpy call ({vector / scalar:.1f}x), per substep")  # fmt: skip


def rotor_rays() -> str:
    import mujoco

    from mjland.config import Config
    from mjland.sim.scene import Scene
    from mjland.sim.world.ground_effect import rotor_rays as make_rays

    with Scene(Config(), textures=False) as scene:
        scene.reset(0.6, 0.0)
        m, d = scene.model, scene.data
        cast, quad, down = make_rays(scene), scene.vehicle_body, np.array([0.0, 0.0, -1.0])
        p = [d.site_xpos[s] for s in scene.rotor_sites]
        assert cast(m, d) == [mujoco.mj_ray(m, d, q, down, None, 1, quad, None) for q in p]
        written = per_call_us(lambda: cast(m, d), 20000)
        calls = per_call_us(lambda: [mujoco.mj_ray(m, d, q, down, None, 1, quad, None) for q in p], 20000)
    return (f"ground_effect: four rotors' rays over the level deck {written:.1f} us written out, "
            f"{calls:.1f} us by four mj_ray calls ({calls / written:.1f}x), per substep")  # fmt: skip


def recorder() -> str:
    import rerun as rr

    rec = rr.RecordingStream("code_costs")
    memory = rec.memory_recording()
    k = [0]

    def one_log():
        k[0] += 1
        rec.set_time("sim_time", duration=k[0] * 0.01)
        rec.log("flow/measured", rr.Scalars(0.1))

    per_log = per_call_us(one_log, 2000)
    values = np.linspace(0.0, 1.0, 100)
    times = [rr.TimeColumn("sim_time", duration=np.arange(100) * 0.01)]

    def one_batch():
        rec.send_columns("flow/true", times, rr.Scalars.columns(scalars=values))

    per_column = per_call_us(one_batch, 200) / 100
    memory.drain_as_bytes()  # (taken, so the sink drops nothing at exit)
    return f"recorder: {per_log:.1f} us per rr.log of one scalar, {per_column:.2f} us per scalar in columns"


def normal_equations() -> str:
    rng = np.random.default_rng(0)
    a = rng.standard_normal((400, 6))
    b = rng.standard_normal(400)
    w = rng.uniform(0.5, 1.0, 400)
    aw = a.T * w
    normal = per_call_us(lambda: np.linalg.solve(aw @ a, aw @ b), 5000)
    sw = np.sqrt(w)
    svd = per_call_us(lambda: np.linalg.lstsq(a * sw[:, None], b * sw, rcond=None), 5000)
    return (
        f"plane_motion: 6 unknowns, 400 rows: {normal:.1f} us normal equations, {svd:.1f} us lstsq "
        f"({svd / normal:.1f}x)"
    )


def rerun_import() -> str:
    code = "import time; t = time.perf_counter(); import rerun; print(time.perf_counter() - t)"
    cmd = [sys.executable, "-c", code]
    runs = [float(subprocess.run(cmd, capture_output=True, text=True, check=True).stdout) for _ in range(3)]
    return f"import rerun: {statistics.median(runs):.2f} s in a fresh interpreter (median of 3)"


if __name__ == "__main__":
    for measure in (osqp, inner_loop, ground_effect, rotor_rays, recorder, normal_equations, rerun_import):
        print(measure(), flush=True)
