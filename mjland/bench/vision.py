"""`mjland bench vision`: flow accuracy (SNR, lag) and estimator cost per frame, per estimator.

The descents (docs/vision.md): the camera over the heaving deck (default
sum-of-sines profile), posed kinematically (``PosedScene``) so the true
``x = hdot / h`` is exact, and with MuJoCo's gyro and accelerometer reading that
motion (``mj_inverse`` with the posed accelerations).

- ``standard``: Table I's start, 5 m climbing at +1 m/s (x = +0.2), then x relaxes
  to -0.3 with a 0.5 s time constant (as the closed loop brakes) and stays there to
  0.2 m. The entry makes the lag well defined: on a constant x no delay can be seen.
- ``disturbed``: ``x(t) = -0.3 + 0.05 sin(2 pi 0.3 t)`` from 5 m to 0.2 m, lateral
  motion up to 0.3 m/s, a 2 deg / 1.5 deg roll/pitch wobble at 0.8 / 0.5 Hz and a
  0.05 rad/s yaw, faded in over the first second from rest (a real vehicle's
  attitude estimate starts from a known state): derotation, attitude and lag count.

Every frame from t = 0 on is scored, an invalid frame at its held value; the
estimator sees ``warmup_frames`` frames before (a sensor runs before the descent).
``flow_snr_db = 20 log10(rms(x_true) / rms(x_est - x_true))`` (the synthetic
sensor's definition); ``flow_lag_ms`` is the delay tau minimising
``rms(x_est(t) - x_true(t - tau))`` (truth interpolated between frames), a
least-squares fit of ``x_est(t) ~ x_true(t - tau)``: well defined whenever x varies,
unlike a cross-correlation peak of slowly varying, non-zero-mean signals. Each
descent is rendered once and every estimator runs on the same frames, timed
without the render.
"""

from __future__ import annotations

import math
import statistics
import time
from dataclasses import dataclass

import numpy as np

from mjland.vision.intrinsics import Intrinsics

VARIANTS = ("standard", "disturbed")
ENTRY_X0 = 0.2  # Table I's start: v0 = +1 m/s at h0 = 5 m
ENTRY_TAU_S = 0.5


def _fade_in(t: float, t0: float, t1: float) -> float:
    """C2 smoothstep from 0 at ``t0`` to 1 at ``t1``: the disturbances start from rest, unaccelerated."""
    u = min(max((t - t0) / (t1 - t0), 0.0), 1.0)
    return u * u * u * (10.0 + u * (6.0 * u - 15.0))


def _disturbance(t: float, t0: float) -> tuple[np.ndarray, np.ndarray]:
    """Disturbed variant's lateral position (m) and body rotation vector (rad) at ``t``.

    A few degrees of wobble and a slow yaw, lateral motion up to 0.3 m/s, faded in
    over the first second from ``t0`` (the vehicle hovers level and still before).
    """
    e = _fade_in(t, t0, t0 + 1.0)
    xy = np.array([0.3 / 0.7 * (1 - math.cos(0.7 * t)), 0.2 / 0.5 * math.sin(0.5 * t)])
    rot = np.array(
        [
            math.radians(2.0) * math.sin(2 * math.pi * 0.8 * t),
            math.radians(1.5) * math.sin(2 * math.pi * 0.5 * t + 1.0),
            0.05 * (t - t0),
        ]
    )
    return e * xy, e * rot


def _disturbance_motion(t: float, t0: float, eps: float = 1e-4) -> dict:
    """Pose kwargs of the disturbance: positions, rates and accelerations by central differences."""
    from mjland.vision.plane_motion import rotation_from_vector

    def omega(tt):
        r0 = rotation_from_vector(_disturbance(tt - eps, t0)[1])
        r1 = rotation_from_vector(_disturbance(tt + eps, t0)[1])
        w = r0.T @ r1
        return np.array([w[2, 1] - w[1, 2], w[0, 2] - w[2, 0], w[1, 0] - w[0, 1]]) / (4 * eps)

    xy, rot = _disturbance(t, t0)
    xm, xp = _disturbance(t - eps, t0)[0], _disturbance(t + eps, t0)[0]
    return dict(
        xy_m=tuple(xy),
        vxy_mps=tuple((xp - xm) / (2 * eps)),
        axy_mps2=tuple((xp - 2 * xy + xm) / eps**2),
        rotvec=tuple(rot),
        omega_body_radps=tuple(omega(t)),
        alpha_body_radps2=tuple((omega(t + eps) - omega(t - eps)) / (2 * eps)),
    )


def _flow_profile(variant: str, x_ref: float):
    """(log h - log h0, x, xdot) as functions of t for a variant (exact integrals)."""
    if variant == "standard":
        a, tau = ENTRY_X0 - x_ref, ENTRY_TAU_S

        def log_ratio(t):
            return ENTRY_X0 * t if t < 0 else x_ref * t + a * tau * (1.0 - math.exp(-t / tau))

        def x(t):
            return ENTRY_X0 if t < 0 else x_ref + a * math.exp(-t / tau)

        def xdot(t):
            return 0.0 if t < 0 else -a / tau * math.exp(-t / tau)

        return log_ratio, x, xdot
    w = 2 * math.pi * 0.3
    return (
        lambda t: x_ref * t + 0.05 * (1.0 - math.cos(w * t)) / w,
        lambda t: x_ref + 0.05 * math.sin(w * t),
        lambda t: 0.05 * w * math.cos(w * t),
    )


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
    log_ratio, x_of, xdot_of = _flow_profile(variant, x_ref)
    out = []
    k = -warmup_frames
    while True:
        t = k * dt_s
        h = h0_m * math.exp(log_ratio(t))
        if k >= 0 and h < h_end_m:
            break
        x = x_of(t)
        zp, vp, ap = profile.state(t)
        pose = dict(
            h_m=h,
            hdot_mps=x * h,
            hddot_mps2=(xdot_of(t) + x * x) * h,
            deck_z_m=float(zp - profile.z0_m),
            deck_vz_mps=float(vp),
            deck_az_mps2=float(ap),
        )
        if variant == "disturbed":
            pose.update(_disturbance_motion(t, -warmup_frames * dt_s))
        out.append((t, pose))
        k += 1
    return out


@dataclass
class RecordedDescent:
    """A descent rendered once: frames, the IMU readings at each frame, and the truth."""

    variant: str
    texture: str
    t_s: np.ndarray
    frames: list
    gyro: np.ndarray
    accel: np.ndarray
    x_true: np.ndarray
    vx_true: np.ndarray
    vy_true: np.ndarray
    render_s: np.ndarray
    intrinsics: Intrinsics
    camera_from_body: np.ndarray
    deck_normal_down: np.ndarray | None = None  # the tilted deck's true normal (scoring only)


def record_descent(
    variant: str = "standard", *, width: int = 160, height: int = 120, platform=None,
    deck_tilt_deg: tuple[float, float] | None = None, deck_motion=None,
) -> RecordedDescent:
    """Render ``variant`` over the deck ``platform`` (a PlatformConfig: heave seed, texture) once.

    ``deck_tilt_deg = (roll, pitch)`` holds the deck at that tilt (``mjland.sim.deck_tilt``'s
    hinges); the true x is then the log rate of the distance along the deck's normal.
    ``deck_motion(t) -> (roll, roll rate, pitch, pitch rate)`` (rad) moves that deck instead.
    """
    from mjland.config import PlatformConfig
    from mjland.vision.camera import Camera
    from mjland.vision.posed_scene import PosedScene
    from mjland.vision.sensors import DECK_GEOM

    platform = platform or PlatformConfig()
    if deck_motion is not None and deck_tilt_deg is None:
        deck_tilt_deg = (0.0, 0.0)
    tilt = None if deck_tilt_deg is None else tuple(math.radians(a) for a in deck_tilt_deg)
    rig = PosedScene(platform=platform, deck_tilt_rad=tilt)
    rows, frames, render_s, gyro, accel = [], [], [], [], []
    with Camera(rig.model, width, height, occluder=DECK_GEOM) as cam:  # as the sensor renders
        for t, pose in descent(variant, platform_seed=platform.seed):
            if deck_motion is not None:
                pose = {**pose, "deck_tilt": deck_motion(t)}
            rig.pose(**pose)
            t0 = time.perf_counter()
            frames.append(cam.render_gray(rig.data))
            render_s.append(time.perf_counter() - t0)
            gyro.append(rig.body_rates)
            accel.append(rig.accelerometer)
            x_true = rig.true_flow if tilt is None else rig.tilted_truth()[1]
            rows.append((t, x_true, *rig.true_ventral_flow))
        intr, cfb = cam.intrinsics, cam.camera_from_body.copy()
    a = np.array(rows)
    return RecordedDescent(
        variant, platform.texture, a[:, 0], frames, np.array(gyro), np.array(accel),
        a[:, 1], a[:, 2], a[:, 3], np.array(render_s), intr, cfb,
        None if tilt is None else -rig.deck_normal_up(),
    )


def run_estimator(rec: RecordedDescent, estimator: str = "inertial", method: str = "lk_keyframe",
                  **kwargs) -> dict:
    """Feed a recorded descent to a ``VisionEstimator``: per-frame estimates and cost."""
    from mjland.vision.estimators import VisionEstimator

    est = VisionEstimator(rec.intrinsics, rec.camera_from_body, estimator=estimator, method=method,
                          **kwargs)
    out, flow_s = [], []
    dt = float(rec.t_s[1] - rec.t_s[0])
    for k, frame in enumerate(rec.frames):
        t0 = time.perf_counter()
        est.imu(rec.gyro[k], rec.accel[k], dt if k else 0.0)
        m = est.frame(frame)
        flow_s.append(time.perf_counter() - t0)
        out.append((m.divergence, m.ventral_x, m.ventral_y, m.valid))
    a = np.array(out, dtype=float)
    res = {"x_est": a[:, 0], "vx_est": a[:, 1], "vy_est": a[:, 2], "valid": a[:, 3].astype(bool),
           "flow_s": np.array(flow_s)}
    if est.deck_normal is not None:
        res["deck_normal"] = est.deck_normal.normal_world
    return res


def flow_lag_ms(t_s, x_true, x_est, lo_ms: float = -100.0, hi_ms: float = 200.0) -> float | None:
    """Delay tau (ms) minimising rms(x_est(t) - x_true(t - tau)); None if x does not vary enough.

    Scored where ``t - tau`` stays inside the truth's span for every tau tried; a
    0.5 ms grid, then a parabola through the best three points. None when x_true is
    (nearly) constant or the best tau sits on the search boundary.
    """
    t = np.asarray(t_s, float)
    xt = np.asarray(x_true, float)
    xe = np.asarray(x_est, float)
    if np.std(np.diff(xt)) < 1e-9 and np.ptp(xt) < 1e-6:
        return None
    taus = np.arange(lo_ms, hi_ms + 0.25, 0.5) * 1e-3
    s = (t - taus.max() >= t[0]) & (t - taus.min() <= t[-1])
    cost = np.array([np.mean((xe[s] - np.interp(t[s] - tau, t, xt)) ** 2) for tau in taus])
    i = int(np.argmin(cost))
    if i == 0 or i == len(taus) - 1:
        return None
    c0, c1, c2 = cost[i - 1 : i + 2]
    den = c0 - 2 * c1 + c2
    shift = 0.5 * (c0 - c2) / den if den > 0 else 0.0
    return round(float(1e3 * (taus[i] + shift * (taus[1] - taus[0]))), 1)


def summarize(rec: RecordedDescent, run: dict) -> dict:
    """The figures of one estimator on one recorded descent (scored from t = 0 on)."""
    from mjland.vision.sensors import snr_db

    s = rec.t_s >= -1e-9
    err = run["x_est"][s] - rec.x_true[s]
    vent_true = np.concatenate([rec.vx_true[s], rec.vy_true[s]])
    vent_est = np.concatenate([run["vx_est"][s], run["vy_est"][s]])
    return {
        "flow_snr_db": round(snr_db(rec.x_true[s], run["x_est"][s]), 2),
        "flow_lag_ms": flow_lag_ms(rec.t_s[s], rec.x_true[s], run["x_est"][s]),
        "flow_error_rms": round(float(np.sqrt(np.mean(err**2))), 6),
        "flow_ms": round(float(1e3 * statistics.median(run["flow_s"])), 3),
        "flow_ms_p95": round(1e3 * float(np.percentile(run["flow_s"], 95)), 3),
        "ventral_error_rms": round(float(np.sqrt(np.mean((vent_est - vent_true) ** 2))), 5),
        "invalid_frames": int((~run["valid"][s]).sum()),
        "frames": int(s.sum()),
    }


def bench_vision(width: int = 160, height: int = 120, textures: bool = True,
                 disturbances: bool = True) -> dict:
    """Per estimator: SNR, lag and ms/frame on both descents and (standard) every texture family.

    ``disturbances``: also the inertial estimator under each camera effect and IMU noise
    (``disturbance_table``, at 160x120 only).
    """
    from mjland.config import PlatformConfig
    from mjland.sim.deck_texture import TEXTURE_FAMILIES
    from mjland.vision.estimators import ESTIMATORS

    recs = {v: record_descent(v, width=width, height=height) for v in VARIANTS}
    out: dict = {"resolution": f"{width}x{height}",
                 "render_ms": round(1e3 * statistics.median(recs["standard"].render_s), 3),
                 "estimators": {}}
    tex_recs = {}
    if textures:
        tex_recs = {f: record_descent("standard", width=width, height=height,
                                      platform=PlatformConfig(texture=f))
                    for f in TEXTURE_FAMILIES if f != "noise"}
    for name in ESTIMATORS:
        e = {v: summarize(r, run_estimator(r, name)) for v, r in recs.items()}
        if textures:
            e["textures"] = {"noise": e["standard"]["flow_snr_db"]}
            for f, r in tex_recs.items():
                e["textures"][f] = summarize(r, run_estimator(r, name))["flow_snr_db"]
        out["estimators"][name] = e
    d = out["estimators"]["inertial"]
    out.update(
        method="inertial",
        flow_snr_db=d["standard"]["flow_snr_db"],
        flow_lag_ms=d["standard"]["flow_lag_ms"],
        flow_ms=d["standard"]["flow_ms"],
        targets={"flow_snr_db": ">= 40", "flow_lag_ms": "<= 20", "flow_ms": "<= 2",
                 "texture_snr_db": ">= 35 on every family"},
    )
    if disturbances and (width, height) == (160, 120):
        out["disturbances"] = disturbance_table(recs=recs)
    return out


#: The disturbance table's rows: camera effects (``CameraEffectsParams`` keys, the [camera]
#: section's meaning), IMU noise (multiples of the MPU-6000, mjland.sim.imu), random or not.
DISTURBANCES: dict[str, dict] = {
    "none": {},
    "pixel noise (read 2 DN, shot 0.05 DN/e)": {"camera": {"read_noise_dn": 2.0, "shot_noise_dn": 0.05}},
    "pixel noise x4 (read 8 DN, shot 0.2)": {"camera": {"read_noise_dn": 8.0, "shot_noise_dn": 0.2}},
    "lighting drift (gain 0.05, offset 2 DN per sqrt s)": {
        "camera": {"gain_drift_per_sqrt_s": 0.05, "offset_drift_dn_per_sqrt_s": 2.0}},
    "exposure step at 1.5 s (gain 0.6, +10 DN)": {
        "camera": {"light_step_time_s": 1.5, "light_step_gain": 0.6, "light_step_offset_dn": 10.0}},
    "motion blur (10 ms exposure)": {"camera": {"blur_exposure_s": 0.01}},
    "latency 30 ms": {"camera": {"latency_frames": 3}},
    "latency 30 ms, compensated (sensor.latency_compensation_s = 0.03)": {
        "camera": {"latency_frames": 3}, "estimator": {"latency_steps": 3}},
    "dropped frames 2 %": {"camera": {"drop_probability": 0.02}},
    "dropped frames 10 %": {"camera": {"drop_probability": 0.1}},
    "IMU noise (MPU-6000)": {"imu_scale": 1.0},
    "IMU noise x10": {"imu_scale": 10.0},
    "all: noise, 30 ms, 2 % drops, MPU-6000": {
        "camera": {"read_noise_dn": 2.0, "shot_noise_dn": 0.05, "latency_frames": 3,
                   "drop_probability": 0.02},
        "imu_scale": 1.0},
    "all, latency compensated": {
        "camera": {"read_noise_dn": 2.0, "shot_noise_dn": 0.05, "latency_frames": 3,
                   "drop_probability": 0.02},
        "imu_scale": 1.0, "estimator": {"latency_steps": 3}},
    "level deck, normal from homography (sensor.deck_normal)": {"estimator": {"deck_normal": "homography"}},
}


def rolling_deck(t: float) -> tuple[float, float, float, float]:
    """A deck rolling 1.9 deg and pitching 1.3 deg in amplitude, periods 10 s and 8.8 s.

    About sea state 4's RMS roll and pitch (docs/at_sea.md: 1.35 and 0.92 deg) times sqrt(2),
    at the frigate's roll period and the wave period: (roll, rate, pitch, rate) in rad, rad/s.
    """
    ar, ap = math.radians(1.9), math.radians(1.3)
    wr, wp = 2 * math.pi / 10.0, 2 * math.pi / 8.8
    return (ar * math.sin(wr * t), ar * wr * math.cos(wr * t),
            ap * math.sin(wp * t + 1.0), ap * wp * math.cos(wp * t + 1.0))


def run_disturbed(rec: RecordedDescent, camera: dict | None = None, imu_scale: float = 0.0,
                  seed: int = 0, **kwargs) -> dict:
    """``run_estimator`` with the frames through ``CameraEffects`` and the IMU through ``ImuNoise``.

    A dropped or delayed frame reaches the estimator as a missing one (``update(None, ...)``);
    the blur's image motion is the recorded truth (the camera's physics, not the estimator's).
    """
    from mjland.sim.imu import MPU6000, ImuNoise
    from mjland.vision.camera_effects import CameraEffects, CameraEffectsParams, image_velocity_at_centre
    from mjland.vision.estimators import VisionEstimator

    est = VisionEstimator(rec.intrinsics, rec.camera_from_body, **kwargs)
    fx = CameraEffects(CameraEffectsParams(**(camera or {})), seed)
    imu = ImuNoise(MPU6000.scaled(imu_scale), 0.01, np.random.default_rng(seed)) if imu_scale else None
    dt = float(rec.t_s[1] - rec.t_s[0])
    out = []
    for k, frame in enumerate(rec.frames):
        g, a = rec.gyro[k], rec.accel[k]
        if imu is not None:
            g, a = imu.corrupt(g, a)
        motion = None
        if fx.params.blur_exposure_s > 0:
            vel = (rec.vx_true[k], rec.vy_true[k])
            motion = image_velocity_at_centre(vel, rec.x_true[k], rec.camera_from_body @ rec.gyro[k],
                                              rec.intrinsics)
        f = fx.apply(frame, float(rec.t_s[k] - rec.t_s[0]), motion)
        m = est.update(f, dt if k else 0.0, g, a)
        out.append((m.divergence, m.ventral_x, m.ventral_y, m.valid))
    arr = np.array(out, dtype=float)
    return {"x_est": arr[:, 0], "vx_est": arr[:, 1], "vy_est": arr[:, 2], "valid": arr[:, 3].astype(bool),
            "flow_s": np.zeros(len(arr)), "dropped": fx.dropped}


def disturbance_table(repeats: int = 3, recs: dict | None = None) -> list[dict]:
    """Per disturbance: the inertial estimator's SNR and lag on both descents, medians over seeds.

    Deterministic rows run once; random ones ``repeats`` times (seeds 0..repeats-1). Two more
    rows: a deck held at roll 4 deg, pitch 3 deg, with the normal from gravity and from the
    homography (``sensor.deck_normal``).
    """
    recs = recs or {v: record_descent(v) for v in VARIANTS}
    rows = []

    def score(name, runs_by_variant):
        row: dict = {"disturbance": name}
        for v, runs in runs_by_variant.items():
            sums = [summarize(recs_used[v], r) for r in runs]
            row[f"{v}_snr_db"] = round(statistics.median(s["flow_snr_db"] for s in sums), 1)
            lags = [s["flow_lag_ms"] for s in sums if s["flow_lag_ms"] is not None]
            row[f"{v}_lag_ms"] = round(statistics.median(lags), 1) if lags else None
        rows.append(row)

    recs_used = recs
    for name, d in DISTURBANCES.items():
        cam = d.get("camera", {})
        random = bool(d.get("imu_scale")) or any(
            k in cam for k in ("read_noise_dn", "shot_noise_dn", "gain_drift_per_sqrt_s",
                               "offset_drift_dn_per_sqrt_s", "drop_probability"))
        seeds = range(repeats if random else 1)
        kw = d.get("estimator", {})
        score(name, {v: [run_disturbed(r, cam, d.get("imu_scale", 0.0), seed=s, **kw) for s in seeds]
                     for v, r in recs.items()})
    for label, kw in (("deck tilted 4 / 3 deg", {"deck_tilt_deg": (4.0, 3.0)}),
                      ("deck rolling 1.9 / 1.3 deg, 10 / 8.8 s", {"deck_motion": rolling_deck})):
        recs_used = {v: record_descent(v, **kw) for v in VARIANTS}
        for source in ("gravity", "homography"):
            score(f"{label}, normal from {source}",
                  {v: [run_estimator(r, deck_normal=source)] for v, r in recs_used.items()})
    return rows


def compare_methods(figure_path=None) -> list[dict]:
    """The docs/vision.md comparison: each correspondence method under each estimator, 160x120."""
    from mjland.vision.estimators import ESTIMATORS
    from mjland.vision.flow import METHODS

    recs = {v: record_descent(v) for v in VARIANTS}
    rows, traces = [], {}
    for est in ESTIMATORS:
        for method in METHODS:
            runs = {v: run_estimator(r, est, method) for v, r in recs.items()}
            s, d = (summarize(recs[v], runs[v]) for v in VARIANTS)
            rows.append({"estimator": est, "method": method, "flow_snr_db": s["flow_snr_db"],
                         "flow_lag_ms": s["flow_lag_ms"], "disturbed_snr_db": d["flow_snr_db"],
                         "disturbed_lag_ms": d["flow_lag_ms"], "flow_ms": s["flow_ms"],
                         "invalid_frames": s["invalid_frames"] + d["invalid_frames"],
                         "ventral_error_rms": d["ventral_error_rms"]})
            traces[f"{est} {method}"] = runs["standard"]
    if figure_path is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        r = recs["standard"]
        fig, ax = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
        ax[0].plot(r.t_s, r.x_true, "k", lw=2, label="true x")
        for name, run in traces.items():
            if "lk_pair" in name:
                continue
            ax[0].plot(r.t_s, run["x_est"], lw=0.8, label=name)
            ax[1].plot(r.t_s, run["x_est"] - r.x_true, lw=0.8, label=name)
        ax[0].set_ylabel("x = hdot/h (1/s)")
        ax[0].set_xlim(-0.2, 3.0)
        ax[0].legend(fontsize=7)
        ax[1].axhline(0.0053, color="r", ls=":", label="35 dB rms")
        ax[1].axhline(-0.0053, color="r", ls=":")
        ax[1].set_ylim(-0.05, 0.05)
        ax[1].set_ylabel("error (1/s)")
        ax[1].set_xlabel("t (s): standard descent, entry from +0.2 to -0.3")
        fig.tight_layout()
        fig.savefig(figure_path, dpi=80)
    return rows


if __name__ == "__main__":
    import json

    print(json.dumps(bench_vision()))
