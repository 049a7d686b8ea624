"""`mjland bench vision`: render and flow-estimator cost per frame, and flow accuracy as SNR.

The standard descent (issue 3): camera height above the heaving deck
``h(t) = 5 exp(-0.3 t)`` from 5 m to 0.2 m, the deck on the default sum-of-sines
profile, the vehicle level, posed kinematically (``PosedScene``) so the true
``x = hdot / h = -0.3`` is exact. Every frame from 5 m on counts, an invalid
frame at its held value; the estimator sees ``warmup_frames`` frames of the same
descent before 5 m (a sensor is running before the descent starts).
``flow_snr_db = 20 log10(rms(x_true) / rms(x_est - x_true))``, the synthetic sensor's
definition. The "disturbed" variant adds a varying x, lateral motion and a body
wobble (roll, pitch, yaw), so the gyro derotation and the estimator's lag count too.
"""

from __future__ import annotations

import math
import statistics
import time

import numpy as np

VARIANTS = ("standard", "disturbed")


def _attitude(t: float) -> np.ndarray:
    """Disturbed variant's body rotation vector (rad): a few degrees of wobble and a slow yaw."""
    return np.array(
        [
            math.radians(2.0) * math.sin(2 * math.pi * 0.8 * t),
            math.radians(1.5) * math.sin(2 * math.pi * 0.5 * t + 1.0),
            0.05 * t,
        ]
    )


def _omega_body(t: float, eps: float = 1e-5) -> np.ndarray:
    """Body angular velocity of ``_attitude`` by central differences of the rotation."""
    from mjland.vision.plane_motion import rotation_from_vector

    r0 = rotation_from_vector(_attitude(t - eps))
    r1 = rotation_from_vector(_attitude(t + eps))
    w = r0.T @ r1
    return np.array([w[2, 1] - w[1, 2], w[0, 2] - w[2, 0], w[1, 0] - w[0, 1]]) / (4 * eps)


def descent(
    variant: str = "standard",
    *,
    h0_m: float = 5.0,
    h_end_m: float = 0.2,
    x_ref: float = -0.3,
    dt_s: float = 0.01,
    warmup_frames: int = 20,
    platform_seed: int = 0,
):
    """Per-frame poses of the descent: list of (t_s, pose kwargs for ``PosedScene.pose``)."""
    from mjland.config import PlatformConfig
    from mjland.sim.platform import heave_profile

    if variant not in VARIANTS:
        raise ValueError(f"variant: got {variant!r}; allowed: {', '.join(VARIANTS)}")
    profile = heave_profile(PlatformConfig(seed=platform_seed))
    out = []
    log_h = math.log(h0_m) + x_ref * (-warmup_frames * dt_s)  # x constant before t = 0
    k = -warmup_frames
    while True:
        t = k * dt_s
        if variant == "disturbed":
            x = x_ref + 0.05 * math.sin(2 * math.pi * 0.3 * t)
        else:
            x = x_ref
        h = math.exp(log_h)
        if k >= 0 and h < h_end_m:
            break
        pose = dict(
            h_m=h,
            hdot_mps=x * h,
            deck_z_m=float(profile.position(t) - profile.z0_m),
            deck_vz_mps=float(profile.velocity(t)),
        )
        if variant == "disturbed":
            pose.update(
                xy_m=(0.3 / 0.7 * (1 - math.cos(0.7 * t)), 0.2 / 0.5 * math.sin(0.5 * t)),
                vxy_mps=(0.3 * math.sin(0.7 * t), 0.2 * math.cos(0.5 * t)),
                rotvec=tuple(_attitude(t)),
                omega_body_radps=tuple(_omega_body(t)),
            )
        out.append((t, pose))
        # Exact integral of x over the next frame (x varies slowly: midpoint rule).
        t_mid = t + 0.5 * dt_s
        x_mid = x_ref + (0.05 * math.sin(2 * math.pi * 0.3 * t_mid) if variant == "disturbed" else 0.0)
        log_h += x_mid * dt_s
        k += 1
    return out


def run_descent(
    method: str = "lk_keyframe",
    *,
    width: int = 160,
    height: int = 120,
    variant: str = "standard",
    params=None,
    use_gyro: bool = True,
    frames_out: list | None = None,
) -> dict:
    """Fly the kinematic descent past the camera; per-frame truth, estimates and timings."""
    from mjland.vision.camera import Camera
    from mjland.vision.flow import FlowEstimator
    from mjland.vision.posed_scene import PosedScene

    rig = PosedScene()
    poses = descent(variant)
    with Camera(rig.model, width, height) as cam:
        est = FlowEstimator(cam.intrinsics, method, params)
        rows = []
        render_s, flow_s = [], []
        prev_t = None
        for t, pose in poses:
            rig.pose(**pose)
            t0 = time.perf_counter()
            frame = cam.render_gray(rig.data)
            t1 = time.perf_counter()
            gyro = cam.gyro_in_camera(rig.body_rates) if use_gyro else None
            normal = cam.down_in_camera(rig.data)
            dt = 0.01 if prev_t is None else t - prev_t
            prev_t = t
            m = est.update(frame, dt, gyro, normal)
            t2 = time.perf_counter()
            render_s.append(t1 - t0)
            flow_s.append(t2 - t1)
            if frames_out is not None:
                frames_out.append(frame)
            vx, vy = rig.true_ventral_flow
            rows.append(
                (t, rig.true_flow, m.divergence, vx, m.ventral_x, vy, m.ventral_y, m.valid, m.inliers)
            )
    a = np.array(rows, dtype=float)
    return {
        "t_s": a[:, 0], "x_true": a[:, 1], "x_est": a[:, 2],
        "vx_true": a[:, 3], "vx_est": a[:, 4], "vy_true": a[:, 5], "vy_est": a[:, 6],
        "valid": a[:, 7].astype(bool), "inliers": a[:, 8],
        "render_s": np.array(render_s), "flow_s": np.array(flow_s),
    }


def summarize(run: dict, width: int, height: int) -> dict:
    """The benchmark figures of one ``run_descent`` result (scored from t = 0, i.e. 5 m, on)."""
    from mjland.vision.sensors import snr_db

    s = run["t_s"] >= -1e-9
    vent_true = np.concatenate([run["vx_true"][s], run["vy_true"][s]])
    vent_est = np.concatenate([run["vx_est"][s], run["vy_est"][s]])
    vent_err = float(np.sqrt(np.mean((vent_est - vent_true) ** 2)))
    return {
        "render_ms": round(1e3 * statistics.median(run["render_s"]), 3),
        "flow_ms": round(1e3 * statistics.median(run["flow_s"]), 3),
        "flow_ms_p95": round(1e3 * float(np.percentile(run["flow_s"], 95)), 3),
        "flow_snr_db": round(snr_db(run["x_true"][s], run["x_est"][s]), 2),
        "flow_error_rms": round(float(np.sqrt(np.mean((run["x_est"][s] - run["x_true"][s]) ** 2))), 6),
        "ventral_error_rms": round(vent_err, 5),
        "invalid_frames": int((~run["valid"][s]).sum()),
        "frames": int(s.sum()),
        "resolution": f"{width}x{height}",
    }


def bench_vision(
    method: str = "lk_keyframe", width: int = 160, height: int = 120, with_disturbed: bool = True
) -> dict:
    """{"render_ms", "flow_ms", "flow_snr_db", "resolution", ...} on the standard descent."""
    out = summarize(run_descent(method, width=width, height=height), width, height)
    out["method"] = method
    out["targets"] = {"flow_snr_db": ">= 35 (aim 40)", "flow_ms": "<= 2"}
    if with_disturbed:
        d = summarize(run_descent(method, width=width, height=height, variant="disturbed"), width, height)
        out["disturbed"] = {k: d[k] for k in ("flow_snr_db", "flow_error_rms", "ventral_error_rms",
                                             "invalid_frames", "flow_ms")}
    return out


if __name__ == "__main__":
    import json
    import sys

    print(json.dumps(bench_vision(*(sys.argv[1:2] or ["lk_keyframe"]))))


def compare_methods(figure_path=None) -> list[dict]:
    """The docs/vision.md comparison: every method at 160x120 (+ lk_keyframe at 320x240)."""
    from mjland.vision.flow import METHODS

    rows, traces = [], {}
    for method, (w, h) in [(m, (160, 120)) for m in METHODS] + [("lk_keyframe", (320, 240))]:
        std = run_descent(method, width=w, height=h)
        dis = run_descent(method, width=w, height=h, variant="disturbed")
        s, d = summarize(std, w, h), summarize(dis, w, h)
        rows.append({"method": method, "resolution": s["resolution"], "flow_snr_db": s["flow_snr_db"],
                     "disturbed_snr_db": d["flow_snr_db"], "flow_ms": s["flow_ms"],
                     "render_ms": s["render_ms"], "invalid_frames": s["invalid_frames"] + d["invalid_frames"],
                     "ventral_error_rms": d["ventral_error_rms"]})
        traces[f"{method} {s['resolution']}"] = dis
    if figure_path is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
        first = next(iter(traces.values()))
        ax[0].plot(first["t_s"], first["x_true"], "k", lw=2, label="true x")
        for name, r in traces.items():
            if "lk_pair" in name:
                continue
            ax[0].plot(r["t_s"], r["x_est"], lw=0.8, label=name)
            ax[1].plot(r["t_s"], r["x_est"] - r["x_true"], lw=0.8, label=name)
        ax[0].set_ylabel("x = hdot/h (1/s)")
        ax[0].set_ylim(-0.4, -0.2)
        ax[0].legend(fontsize=8)
        ax[1].axhline(0.0053, color="r", ls=":", label="35 dB rms")
        ax[1].axhline(-0.0053, color="r", ls=":")
        ax[1].set_ylim(-0.03, 0.03)
        ax[1].set_ylabel("error (1/s)")
        ax[1].set_xlabel("t (s): disturbed descent 5 m -> 0.2 m")
        ax[1].legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(figure_path, dpi=80)
    return rows
