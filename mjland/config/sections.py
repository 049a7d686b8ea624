"""The sections of a landing scenario as frozen, validated dataclasses (one per TOML table).

``Config``, the whole scenario built from them, and its loading from dicts and TOML are in
``mjland.config.scenario``. The world's imperfections ([sea], [wind], [motors], [imu],
[camera]) are in ``mjland.config.disturbances``, the envelope's bounds in
``mjland.config.limits``, the field checks in ``mjland.config.checks``.

Every section validates itself in ``__post_init__`` and raises ``ConfigError``
naming the field (``section.key``) and what is allowed. No global mutable
defaults: every default is an immutable literal.
"""
from __future__ import annotations

from dataclasses import dataclass

from mjland.config.checks import (
    NOMINAL,
    ConfigError,
    check_bool,
    check_choice,
    check_finite,
    check_in_range,
    check_int,
    check_nominal_or_range,
    check_nonneg,
    check_positive,
    resolve_nominal,
)
from mjland.config.choices import (
    DECK_NORMALS,
    FLOW_ESTIMATORS,
    FLOW_METHODS,
    INPUT_COSTS,
    MARKINGS,
    PROFILES,
    SCHEMES,
    SENSORS,
    STRUCTURES,
    TEXTURES,
)
from mjland.config.limits import H0_MAX_M, IMAGE_MAX_H, IMAGE_MAX_W, MAX_TIME_CAP_S, V0_MAX_MPS, X_REF_MIN


@dataclass(frozen=True)
class SceneConfig:
    """The MuJoCo scene and the control period (docs/architecture.md, "Conventions")."""

    model_path: str = "models/scene.xml"
    control_dt_s: float = 0.01

    def __post_init__(self):
        check_in_range("scene", "control_dt_s", self.control_dt_s, 0.001, 0.1)
        if not isinstance(self.model_path, str) or not self.model_path:
            raise ConfigError(f"scene.model_path: expected a file path, got {self.model_path!r}")


@dataclass(frozen=True)
class PlatformConfig:
    """The heaving deck: profile name, its seed and shape (paper section IV)."""

    profile: str = "sum_of_sines"
    seed: int = 0
    amplitude_m: float = 0.5
    n_components: int = 10
    omega_min_rad_s: float = 0.1
    omega_max_rad_s: float = 1.0
    sine_omega_rad_s: float = 0.6
    # The deck's surface texture: a procedural family (mjland/sim/deck_texture.py, seeded by
    # texture_seed; "noise" at its default seed is models/deck_texture.png) or "file".
    texture: str = "noise"
    texture_seed: int = 20240601
    texture_file: str = ""
    # A landing pad at the deck's centre (mjland/sim/deck_marking.py): "none" is the unmarked deck.
    marking: str = "none"

    def __post_init__(self):
        check_choice("platform", "profile", self.profile, PROFILES)
        check_choice("platform", "texture", self.texture, TEXTURES)
        check_choice("platform", "marking", self.marking, MARKINGS)
        check_int("platform", "texture_seed", self.texture_seed, 0)
        if not isinstance(self.texture_file, str):
            raise ConfigError(f"platform.texture_file: expected a file path, got {self.texture_file!r}")
        if (self.texture == "file") != bool(self.texture_file):
            raise ConfigError(
                "platform.texture_file: give an image file exactly when platform.texture = 'file' "
                f"(got texture {self.texture!r}, texture_file {self.texture_file!r})"
            )
        check_int("platform", "seed", self.seed, 0)
        check_nonneg("platform", "amplitude_m", self.amplitude_m, 5.0)
        check_int("platform", "n_components", self.n_components, 1, 1000)
        check_positive("platform", "omega_min_rad_s", self.omega_min_rad_s, 10.0)
        check_positive("platform", "omega_max_rad_s", self.omega_max_rad_s, 10.0)
        if self.omega_max_rad_s < self.omega_min_rad_s:
            raise ConfigError("platform.omega_max_rad_s: must be >= platform.omega_min_rad_s")
        check_positive("platform", "sine_omega_rad_s", self.sine_omega_rad_s, 10.0)


@dataclass(frozen=True)
class GroundEffectConfig:
    """Sanchez-Cuevas ground effect applied inside the physics (docs/architecture.md, "The world")."""

    enabled: bool = True
    k_b: float = 2.0
    max_factor: float = 1.8

    def __post_init__(self):
        check_bool("ground_effect", "enabled", self.enabled)
        check_nonneg("ground_effect", "k_b", self.k_b, 10.0)
        check_in_range("ground_effect", "max_factor", self.max_factor, 1.0, 10.0)


@dataclass(frozen=True)
class VehicleConfig:
    """Inner loop gains and end-of-run limits."""

    # Attitude PD per unit inertia (1/s^2, 1/s): 12 rad/s, damping 0.8, run at 100 Hz.
    attitude_kp: float = 150.0
    attitude_kd: float = 20.0
    yaw_kp: float = 4.0
    yaw_kd: float = 1.0
    # Tilt (rad) per unit ventral flow (1/s). The lateral loop's crossover is g k / h: it must
    # stay below the attitude loop's bandwidth down to touchdown (h ~ 0.1 m), so k is small
    # (what 0.1 does: docs/tuning.md, "Inner loop and scene").
    lateral_hold_gain: float = 0.1
    # Tilt (rad) per unit integrated ventral flow: the integral holds the vehicle against a
    # steady wind the proportional term alone drifts in; in still air it stays near zero.
    lateral_hold_ki: float = 0.1
    # The rotors' time constant the inner loop inverts (s): "nominal" = the rotors' own,
    # [motors] time_constant_s (0, the paper's instant rotors, inverts nothing); a number
    # flies a vehicle whose loop assumes another one (mjland/sim/vehicle.py).
    motor_time_constant_s: float | str = NOMINAL
    lateral_hold: bool = True
    tipover_deg: float = 60.0
    # The attitude the lateral hold may ask for: room for the trim a 10 m/s wind needs.
    max_tilt_deg: float = 30.0

    def __post_init__(self):
        # Caps far above the defaults; larger gains only destabilise the 100 Hz loop.
        for n, hi in (("attitude_kp", 1e4), ("attitude_kd", 1e3), ("yaw_kp", 1e3), ("yaw_kd", 1e2),
                      ("lateral_hold_gain", 10.0), ("lateral_hold_ki", 10.0)):  # fmt: skip
            check_nonneg("vehicle", n, getattr(self, n), hi)
        check_bool("vehicle", "lateral_hold", self.lateral_hold)
        check_nominal_or_range("vehicle", "motor_time_constant_s", self.motor_time_constant_s, 0.0, 0.5)
        check_in_range("vehicle", "tipover_deg", self.tipover_deg, 0.0, 180.0, lo_open=True)
        check_in_range("vehicle", "max_tilt_deg", self.max_tilt_deg, 0.0, 45.0, lo_open=True)

    def motor_tau_s(self, rotors_tau_s: float) -> float:
        """The time constant the inner loop inverts, given the rotors' own (``[motors] time_constant_s``)."""
        return resolve_nominal(self.motor_time_constant_s, rotors_tau_s)


@dataclass(frozen=True)
class SensorConfig:
    """Which optic-flow sensor, its noise (synthetic) or camera (vision)."""

    kind: str = "synthetic"
    snr_db: float = 35.0
    width: int = 160
    height: int = 120
    frame_divisor: int = 1
    # "inertial": the camera's log-height track fused with the accelerometer (eq. 1) in an
    # EKF, current between frames; "image": the track's causal parabola slope (docs/vision.md).
    estimator: str = "inertial"
    method: str = "lk_keyframe"
    keyframe_max_frames: int = 40
    slope_window: int = 40
    slope_order: int = 2
    # The deck normal: "gravity" (world down by the attitude: a deck that only heaves) or
    # "homography" (fused from the images' plane-induced homographies: a rolling deck).
    deck_normal: str = "gravity"
    # The frame latency the estimator knows of (a camera's timestamps give it): it runs that
    # far behind on the IMU and predicts the rest. "nominal": the camera's own, [camera]
    # latency_s (0 by default); a number: an estimator that assumes another.
    latency_compensation_s: float | str = NOMINAL

    def __post_init__(self):
        check_choice("sensor", "kind", self.kind, SENSORS)
        check_choice("sensor", "deck_normal", self.deck_normal, DECK_NORMALS)
        check_nominal_or_range("sensor", "latency_compensation_s", self.latency_compensation_s, 0.0, 0.5)
        # -20 dB: noise ten times the signal; 120 dB: a millionth of it (noise-free for all uses).
        check_in_range("sensor", "snr_db", self.snr_db, -20.0, 120.0)
        check_int("sensor", "width", self.width, 16, IMAGE_MAX_W)
        check_int("sensor", "height", self.height, 16, IMAGE_MAX_H)
        check_int("sensor", "frame_divisor", self.frame_divisor, 1, 100)
        check_choice("sensor", "estimator", self.estimator, FLOW_ESTIMATORS)
        check_choice("sensor", "method", self.method, FLOW_METHODS)
        check_int("sensor", "keyframe_max_frames", self.keyframe_max_frames, 11, 10_000)
        check_int("sensor", "slope_window", self.slope_window, 5, 10_000)
        if self.slope_order not in (1, 2):
            raise ConfigError(
                f"sensor.slope_order: got {self.slope_order!r}; allowed: 1 (line), 2 (parabola)"
            )

    def latency_s(self, camera_latency_s: float) -> float:
        """The latency the estimator compensates, given the camera's own (``[camera] latency_s``)."""
        return resolve_nominal(self.latency_compensation_s, camera_latency_s)


@dataclass(frozen=True)
class KoopmanConfig:
    """Offline model file and the windowed adaptation law (paper section II-C)."""

    model_file: str = "models/koopman_affine.npz"
    window: int = 10
    forgetting: float = 0.9
    rcond: float = 1e-2
    # Dictionary phi(x): "paper" {x, x^2}; "affine" {x, x^2, 1} (docs/architecture.md, "Why the
    # affine dictionary and a truncated update");
    # "poly<N>", "poly<N>_affine". Must match the model file's.
    observables: str = "affine"
    # Which columns of [A B] adapt, and how (one class each, mjland/koopman/adaptation/):
    # "input_affine" eq. (1)'s uncertain columns (the constant's and B); "full" every column
    # (mjland's solver); "paper_law" every column by the paper's literal law; "constant_trend"
    # and "constant_scaled" the constant column as (d + d' tau) h_0/h, B from the flow integral.
    structure: str = "input_affine"
    # Projection of B's flow row after each update, as multiples of the offline B[0]
    # (the input gain zeta*dt/h > 0: its sign is known). b_min_ratio = 0 disables it.
    b_min_ratio: float = 0.2
    b_max_ratio: float = 200.0  # zeta*dt/h reaches ~100 B0 at h = 0.05 m: only the sign matters

    def __post_init__(self):
        from mjland.koopman.observables import ALLOWED_NAMES_TEXT, make_observables

        if not isinstance(self.model_file, str) or not self.model_file:
            raise ConfigError(f"koopman.model_file: expected a file path, got {self.model_file!r}")
        try:
            make_observables(self.observables)
        except ValueError:
            raise ConfigError(
                f"koopman.observables: got {self.observables!r}; allowed: {ALLOWED_NAMES_TEXT}"
            ) from None
        check_int("koopman", "window", self.window, 1, 10_000)
        check_choice("koopman", "structure", self.structure, STRUCTURES)
        check_nonneg("koopman", "b_min_ratio", self.b_min_ratio, 1e6)
        check_positive("koopman", "b_max_ratio", self.b_max_ratio, 1e6)
        if self.b_max_ratio < self.b_min_ratio:
            raise ConfigError("koopman.b_max_ratio: must be >= koopman.b_min_ratio")
        constant = make_observables(self.observables).constant_index
        if self.structure not in ("full", "paper_law") and constant is None:
            raise ConfigError(
                f"koopman.structure: {self.structure!r} needs a dictionary with a constant (e.g. "
                f"'affine'), got observables {self.observables!r}; use structure = 'full' or 'paper_law'"
            )
        check_in_range("koopman", "forgetting", self.forgetting, 0.0, 1.0, lo_open=True)
        check_in_range("koopman", "rcond", self.rcond, 0.0, 1.0)


@dataclass(frozen=True)
class MPCConfig:
    """The OSQP MPC of paper eq. (MPC controller); the paper leaves these open.

    Horizon b = 10, P = P_b = 100, R = 0.05: tuned on the 1-D plant of eq. (1) and on
    synthetic-sensor MuJoCo landings on tuning seeds 0-9 (docs/tuning.md, with the figures).
    Bounds: |u| <= 5 m/s^2 keeps the collective thrust within about 0.5 g to 1.5 g;
    |x| <= 2 1/s is the flow range the shipped model was trained on.
    OSQP eps 1e-6 (abs and rel), no polishing: the first input within 1e-3 m/s^2 of a 1e-9
    solution of the same QP over the landing's envelope (tests/test_mpc_accuracy.py; 1e-4
    and polishing compared in docs/tuning.md); the iteration cap leaves room for horizon 40.
    2 scaling passes, not OSQP's 10: each adaptation refactorises (docs/tuning.md).
    """

    horizon: int = 10
    # "paper": R u^2; "steady_gain_scaled": R (C B / C B_offline)^2 (u - u_ss)^2, u_ss the model's
    # steady input at x_ref (not in the paper; mjland/control/cost_shaping.py).
    input_cost: str = "paper"
    p_weight: float = 100.0
    p_terminal: float = 100.0
    r_weight: float = 0.05
    u_min_mps2: float = -5.0
    u_max_mps2: float = 5.0
    x_min: float = -2.0
    x_max: float = 2.0
    osqp_eps_abs: float = 1e-6
    osqp_eps_rel: float = 1e-6
    osqp_max_iter: int = 4000
    osqp_polishing: bool = False
    osqp_scaling: int = 2

    def __post_init__(self):
        check_int("mpc", "horizon", self.horizon, 1, 1000)
        check_choice("mpc", "input_cost", self.input_cost, INPUT_COSTS)
        check_positive("mpc", "osqp_eps_abs", self.osqp_eps_abs, 1.0)
        check_nonneg("mpc", "osqp_eps_rel", self.osqp_eps_rel, 1.0)
        check_int("mpc", "osqp_max_iter", self.osqp_max_iter, 1, 1_000_000)
        check_bool("mpc", "osqp_polishing", self.osqp_polishing)
        check_int("mpc", "osqp_scaling", self.osqp_scaling, 0, 100)
        for n in ("p_weight", "p_terminal"):
            check_nonneg("mpc", n, getattr(self, n), 1e6)
        check_positive("mpc", "r_weight", self.r_weight, 1e6)
        # The shipped vehicle's thrust spans u = -g (rotors off) to about +30 m/s^2 (4 x 13 N).
        for n in ("u_min_mps2", "u_max_mps2"):
            check_in_range("mpc", n, getattr(self, n), -10.0, 30.0)
        for n in ("x_min", "x_max"):
            check_in_range("mpc", n, getattr(self, n), -10.0, 10.0)
        if self.u_min_mps2 >= self.u_max_mps2:
            raise ConfigError("mpc.u_min_mps2: must be < mpc.u_max_mps2")
        if self.x_min >= self.x_max:
            raise ConfigError("mpc.x_min: must be < mpc.x_max")


@dataclass(frozen=True)
class TriggerConfig:
    """Adaptation trigger (sigma, beta) and control trigger (gamma, alpha, Q = q I)."""

    sigma: float = 5e-8
    beta: float = 0.09
    gamma: float = 1e-4
    alpha: float = 0.09
    q_weight: float = 100.0

    def __post_init__(self):
        check_positive("triggers", "sigma", self.sigma, 1e6)
        check_in_range("triggers", "beta", self.beta, 0.0, 1.0, lo_open=True)
        check_positive("triggers", "gamma", self.gamma, 1e6)
        check_in_range("triggers", "alpha", self.alpha, 0.0, 1.0, lo_open=True)
        check_positive("triggers", "q_weight", self.q_weight, 1e6)


@dataclass(frozen=True)
class RunConfig:
    """Scheme, initial condition, reference and limits of one landing."""

    scheme: str = "etac"
    h0_m: float = 5.0
    v0_mps: float = 1.0
    x_ref: float = -0.3
    seed: int = 0
    max_time_s: float = 40.0
    terminal_clearance_m: float = 0.05
    # A touchdown faster than this (relative to the deck) is outcome "crash", not "touchdown".
    crash_speed_mps: float = 0.5
    # The hover the vehicle holds on its own sensors before the landing starts, where the world
    # can push it off a level rest (wind, IMU errors, a varied vehicle): it settles its own wind
    # trim (mjland/control/preroll.py). Not counted in any metric; 0: start level at rest.
    settle_s: float = 6.0

    def __post_init__(self):
        check_choice("run", "scheme", self.scheme, SCHEMES)
        # The lower bound on h0 is the model's camera height above the feet (Scene.reset checks).
        check_positive("run", "h0_m", self.h0_m, H0_MAX_M)
        check_in_range("run", "v0_mps", self.v0_mps, -V0_MAX_MPS, V0_MAX_MPS)
        if check_finite("run", "x_ref", self.x_ref) >= 0:
            raise ConfigError(f"run.x_ref: must be < 0 (descent), got {self.x_ref!r}")
        check_in_range("run", "x_ref", self.x_ref, X_REF_MIN, 0.0, hi_open=True)
        check_int("run", "seed", self.seed, 0)
        check_positive("run", "max_time_s", self.max_time_s, MAX_TIME_CAP_S)
        check_nonneg("run", "terminal_clearance_m", self.terminal_clearance_m, 1.0)
        check_positive("run", "crash_speed_mps", self.crash_speed_mps, 20.0)
        check_nonneg("run", "settle_s", self.settle_s, 60.0)


@dataclass(frozen=True)
class FailsafeConfig:
    """The sensor-loss failsafe of the landing loop (mjland/control/failsafe.py: the rule and its arithmetic).

    After ``hold_after_s`` of consecutive invalid measurements it overrides the controller
    and stops the descent (at most ``max_accel_mps2`` upward); it hands back at the first
    valid measurement; after ``abort_after_s`` without one the run ends as a "fault".
    """

    enabled: bool = True
    hold_after_s: float = 0.2
    abort_after_s: float = 3.0
    # 15 m/s^2: 1.3 kg x (g + 15) = 32 N of the rotors' 52 N, leaving attitude authority.
    max_accel_mps2: float = 15.0
    # What the vehicle knows of its start: at most this high above the deck (m). The
    # envelope's top by default; a lower known bound makes the recovery climb gentler.
    max_start_height_m: float = H0_MAX_M

    def __post_init__(self):
        check_bool("failsafe", "enabled", self.enabled)
        check_in_range("failsafe", "hold_after_s", self.hold_after_s, 0.0, 2.0)
        check_in_range("failsafe", "abort_after_s", self.abort_after_s, 0.0, 60.0, lo_open=True)
        if self.abort_after_s <= self.hold_after_s:
            raise ConfigError(
                f"failsafe.abort_after_s: must be > failsafe.hold_after_s ({self.hold_after_s}), "
                f"got {self.abort_after_s!r}"
            )
        check_in_range("failsafe", "max_accel_mps2", self.max_accel_mps2, 2.0, 30.0)
        check_positive("failsafe", "max_start_height_m", self.max_start_height_m, H0_MAX_M)


@dataclass(frozen=True)
class ExperimentalConfig:
    """Options no shipped configuration uses, kept to reproduce what docs/tuning.md measured."""

    # Also re-solve the MPC at every step whose adaptation was applied (the stored sequence
    # was planned on the old model); not in the paper (off: the paper's control-event rule).
    resolve_on_adaptation: bool = False

    def __post_init__(self):
        check_bool("experimental", "resolve_on_adaptation", self.resolve_on_adaptation)


@dataclass(frozen=True)
class BaselinesConfig:
    """Gains of the baselines' PI laws (``mjland.control.baselines``; docs/baselines.md: tuned on seeds 0-9).

    ``pi_*``: the fixed-gain constant-divergence PI (``run.scheme = "pi"``), tuned from Table I's
    start height. ``adaptive_*``: Ho et al.'s adaptive-gain landing (``"adaptive_pi"``): the start
    gain and its growth in the hover probe, the oscillation cue (a variance of x over the window,
    low-passed, held ``transition_s``, or the command outside its bounds on ``saturation_fraction``
    of the window), the cut after it, the settle time and the gain floor;
    ``adaptive_critical_gain_per_m`` turns the oscillation gain into a height estimate (reported).
    """

    pi_kp: float = 40.0
    pi_ki: float = 50.0
    adaptive_gain_start: float = 10.0
    adaptive_ki_over_kp: float = 1.25
    adaptive_growth_per_s: float = 1.0
    adaptive_osc_variance: float = 5e-5
    adaptive_window_s: float = 0.5
    adaptive_lowpass_s: float = 0.2
    adaptive_transition_s: float = 0.5
    adaptive_reduction: float = 0.5
    adaptive_settle_s: float = 2.0
    adaptive_gain_min: float = 0.5
    adaptive_saturation_fraction: float = 0.2
    adaptive_critical_gain_per_m: float = 120.0

    def __post_init__(self):
        for n in ("pi_kp", "adaptive_gain_start", "adaptive_growth_per_s", "adaptive_osc_variance",
                  "adaptive_window_s", "adaptive_lowpass_s", "adaptive_gain_min"):  # fmt: skip
            check_positive("baselines", n, getattr(self, n), 1e4)
        for n in ("pi_ki", "adaptive_ki_over_kp", "adaptive_transition_s", "adaptive_settle_s",
                  "adaptive_critical_gain_per_m"):  # fmt: skip
            check_nonneg("baselines", n, getattr(self, n), 1e4)
        for n in ("adaptive_reduction", "adaptive_saturation_fraction"):
            check_in_range("baselines", n, getattr(self, n), 0.0, 1.0, lo_open=True)


__all__ = [
    "BaselinesConfig",
    "ExperimentalConfig",
    "FailsafeConfig",
    "GroundEffectConfig",
    "KoopmanConfig",
    "MPCConfig",
    "PlatformConfig",
    "RunConfig",
    "SceneConfig",
    "SensorConfig",
    "TriggerConfig",
    "VehicleConfig",
]
