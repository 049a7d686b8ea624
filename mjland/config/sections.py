"""The sections of a landing scenario as frozen, validated dataclasses (one per TOML table).

``Config``, the whole scenario built from them, and its loading from dicts and TOML are in
``mjland.config.scenario``. The world's imperfections ([sea], [wind], [motors], [imu],
[camera]) are in ``mjland.config.disturbances``, the envelope's bounds in
``mjland.config.limits``, the field checks in ``mjland.config.checks``.

Every field is ``key(default, allowed, meaning)`` (``mjland.config.keys``): each section
checks its keys in ``__post_init__`` against what they declare, then the rules between
its own keys, and raises ``ConfigError`` naming the field (``section.key``) and what is
allowed; the rules between sections are ``mjland.config.rules``. A mode's keys are a
nested section (``[sensor.vision]``, ``[mpc.osqp]``, ``[baselines.pi]``,
``[baselines.adaptive_pi]``, ``[platform.sine]``). No global mutable defaults: every default
is an immutable literal.
"""
from __future__ import annotations

from dataclasses import dataclass

from mjland.config.checks import NOMINAL, ConfigError, check_finite, resolve_nominal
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
    TIMINGS,
    parse_dictionary,
)
from mjland.config.keys import (
    Choice,
    FilePath,
    Flag,
    Int,
    NominalOr,
    Observables,
    Real,
    check_keys,
    key,
    nonneg,
    positive,
    section,
)
from mjland.config.limits import H0_MAX_M, IMAGE_MAX_H, IMAGE_MAX_W, MAX_TIME_CAP_S, V0_MAX_MPS, X_REF_MIN


@dataclass(frozen=True)
class SceneConfig:
    """The MuJoCo scene and the control period (docs/architecture.md, "Conventions")."""

    model_path: str = key("models/scene.xml", FilePath(), "the MuJoCo scene file (models/NAME: mjland's own)")
    control_dt_s: float = key(
        0.01, Real(0.001, 0.1), "the control period (s): a whole number of physics steps"
    )

    def __post_init__(self):
        check_keys(self, "scene")


@dataclass(frozen=True)
class SineConfig:
    """The sine heave's own key (``platform.profile = "sine"``; amplitude: ``platform.amplitude_m``)."""

    omega_rad_s: float = key(0.6, positive(10.0), "the sine's frequency (rad/s)")

    def __post_init__(self):
        check_keys(self, "platform.sine")


@dataclass(frozen=True)
class PlatformConfig:
    """The heaving deck: profile name, its seed and shape (paper section IV)."""

    profile: str = key("sum_of_sines", Choice(PROFILES), "the deck's heave profile (with [sea] state 0)")
    seed: int = key(0, Int(0), "seed of the sum of sines' phases (the sweeps' deck seed)")
    amplitude_m: float = key(0.5, nonneg(5.0), "the heave's amplitude (m)")
    n_components: int = key(10, Int(1, 1000), "sines in the sum_of_sines profile")
    omega_min_rad_s: float = key(0.1, positive(10.0), "lowest frequency of the sum of sines (rad/s)")
    omega_max_rad_s: float = key(1.0, positive(10.0), "highest frequency of the sum of sines (rad/s)")
    # The deck's surface texture: a procedural family (mjland/sim/deck_texture.py, seeded by
    # texture_seed; "noise" at its default seed is models/deck_texture.png) or "file".
    texture: str = key("noise", Choice(TEXTURES), "the deck's surface: a procedural family, or 'file'")
    texture_seed: int = key(20240601, Int(0), "seed of the procedural texture")
    texture_file: str = key(
        "", FilePath(empty=True), "the texture's image file, exactly when texture = 'file'"
    )
    # A landing pad at the deck's centre (mjland/sim/deck_marking.py): "none" is the unmarked deck.
    marking: str = key(
        "none", Choice(MARKINGS), "a landing pad at the deck's centre: none, or nested ArUco markers"
    )
    sine: SineConfig = section(SineConfig, "the sine profile (platform.profile = 'sine')")

    def __post_init__(self):
        check_keys(self, "platform")
        if (self.texture == "file") != bool(self.texture_file):
            raise ConfigError(
                "platform.texture_file: give an image file exactly when platform.texture = 'file' "
                f"(got texture {self.texture!r}, texture_file {self.texture_file!r})"
            )
        if self.omega_max_rad_s < self.omega_min_rad_s:
            raise ConfigError("platform.omega_max_rad_s: must be >= platform.omega_min_rad_s")


@dataclass(frozen=True)
class GroundEffectConfig:
    """Sanchez-Cuevas ground effect applied inside the physics (docs/architecture.md, "The world")."""

    enabled: bool = key(True, Flag(), "apply the ground effect to the rotors' thrust")
    k_b: float = key(2.0, nonneg(10.0), "the model's body coefficient (Sanchez-Cuevas k_b)")
    max_factor: float = key(1.8, Real(1.0, 10.0), "the most the ground effect multiplies the thrust by")

    def __post_init__(self):
        check_keys(self, "ground_effect")


@dataclass(frozen=True)
class VehicleConfig:
    """Inner loop gains and end-of-run limits."""

    # Caps far above the defaults; larger gains only destabilise the 100 Hz loop.
    # Attitude PD per unit inertia (1/s^2, 1/s): 12 rad/s, damping 0.8, run at 100 Hz.
    attitude_kp: float = key(150.0, nonneg(1e4), "attitude PD's proportional gain per unit inertia (1/s^2)")
    attitude_kd: float = key(20.0, nonneg(1e3), "attitude PD's derivative gain per unit inertia (1/s)")
    yaw_kp: float = key(4.0, nonneg(1e3), "yaw's proportional gain per unit inertia (1/s^2)")
    yaw_kd: float = key(1.0, nonneg(1e2), "yaw's derivative gain per unit inertia (1/s)")
    # The lateral loop's crossover is g k / h: it must stay below the attitude loop's bandwidth
    # down to touchdown (h ~ 0.1 m), so k is small (docs/tuning.md, "Inner loop and scene").
    lateral_hold_gain: float = key(
        0.1, nonneg(10.0), "tilt (rad) per unit ventral flow (1/s) of the lateral hold"
    )
    # The integral holds the vehicle against a steady wind the proportional term alone drifts in.
    lateral_hold_ki: float = key(
        0.1, nonneg(10.0), "tilt (rad) per unit integrated ventral flow of the lateral hold"
    )
    # A number flies a vehicle whose loop assumes other rotors than its own (mjland/sim/vehicle.py).
    motor_time_constant_s: float | str = key(
        NOMINAL, NominalOr(0.0, 0.5),
        "the rotors' time constant the inner loop inverts (s); nominal: [motors] time_constant_s",
    )  # fmt: skip
    lateral_hold: bool = key(True, Flag(), "hold the vehicle over the deck on the ventral flow")
    tipover_deg: float = key(
        60.0, Real(0.0, 180.0, lo_open=True), "a tilt past this ends the run as tipped over (deg)"
    )
    # Room for the trim a 10 m/s wind needs.
    max_tilt_deg: float = key(
        30.0, Real(0.0, 45.0, lo_open=True), "the most tilt the lateral hold may ask for (deg)"
    )

    def __post_init__(self):
        check_keys(self, "vehicle")

    def motor_tau_s(self, rotors_tau_s: float) -> float:
        """The time constant the inner loop inverts, given the rotors' own (``[motors] time_constant_s``)."""
        return resolve_nominal(self.motor_time_constant_s, rotors_tau_s)


@dataclass(frozen=True)
class VisionConfig:
    """The camera sensor: image size, frame rate, estimator (``sensor.kind = "vision"``; docs/vision.md)."""

    width: int = key(160, Int(16, IMAGE_MAX_W), "the camera image's width (px)")
    height: int = key(120, Int(16, IMAGE_MAX_H), "the camera image's height (px)")
    frame_divisor: int = key(1, Int(1, 100), "a frame every this many control steps")
    # "inertial" is current between frames; "image" a smoother (docs/vision.md).
    estimator: str = key(
        "inertial", Choice(FLOW_ESTIMATORS),
        "inertial: the log-height track fused with the accelerometer; image: the track's parabola slope",
    )  # fmt: skip
    method: str = key("lk_keyframe", Choice(FLOW_METHODS), "the image front end's correspondence method")
    keyframe_max_frames: int = key(40, Int(11, 10_000), "the most frames a keyframe is kept")
    slope_window: int = key(40, Int(5, 10_000), "frames in the image estimator's slope fit")
    slope_order: int = key(2, Choice((1, 2), "1: a line, 2: a parabola"), "the order of the slope fit")
    deck_normal: str = key(
        "gravity", Choice(DECK_NORMALS),
        "the deck normal: gravity (world down, a deck that only heaves) or homography (a rolling deck)",
    )  # fmt: skip
    # The inertial filter's consistency check (docs/guidance.md): off, it only marks the estimate;
    # off by default, since on the at-sea target's draws reporting the marked estimates invalid
    # cost more landings than it saved.
    consistency_gate: bool = key(
        False, Flag(),
        "an inertial-filter estimate the accelerometer contradicts is reported invalid (the failsafe acts)",
    )  # fmt: skip
    # A filter sure of a flow the frames keep contradicting gates them all out and coasts (docs/vision.md).
    flow_release_after: int = key(
        0, Int(0, 1000),
        "after this many frames in a row gated out, the inertial filter forgets its flow estimate; 0: never",
    )  # fmt: skip
    # A camera's timestamps give the estimator its latency: it runs that far behind on the IMU.
    latency_compensation_s: float | str = key(
        NOMINAL, NominalOr(0.0, 0.5),
        "the frame latency the estimator compensates (s); nominal: [camera] latency_s",
    )  # fmt: skip

    def __post_init__(self):
        check_keys(self, "sensor.vision")

    def latency_s(self, camera_latency_s: float) -> float:
        """The latency the estimator compensates, given the camera's own (``[camera] latency_s``)."""
        return resolve_nominal(self.latency_compensation_s, camera_latency_s)


@dataclass(frozen=True)
class SensorConfig:
    """Which optic-flow sensor: the synthetic one's noise, or the camera's ``[sensor.vision]``."""

    kind: str = key(
        "synthetic", Choice(SENSORS), "the flow sensor: synthetic (true flow plus noise) or vision (camera)"
    )
    # -20 dB: noise ten times the signal; 120 dB: a millionth of it (noise-free for all uses).
    snr_db: float = key(35.0, Real(-20.0, 120.0), "the synthetic sensor's signal-to-noise ratio (dB)")
    vision: VisionConfig = section(VisionConfig, "the camera sensor (sensor.kind = 'vision')")

    def __post_init__(self):
        check_keys(self, "sensor")


@dataclass(frozen=True)
class KoopmanConfig:
    """Offline model file and the windowed adaptation law (paper section II-C)."""

    model_file: str = key(
        "models/koopman_affine.npz", FilePath(),
        "the offline Koopman model file (fit on the koopman.observables dictionary)",
    )  # fmt: skip
    window: int = key(10, Int(1, 10_000), "samples in the adaptation window")
    forgetting: float = key(
        0.9, Real(0.0, 1.0, lo_open=True), "the adaptation's forgetting factor per sample"
    )
    rcond: float = key(1e-2, Real(0.0, 1.0), "the pseudo-inverse's cut of small singular values (relative)")
    # Dictionary phi(x) (docs/architecture.md, "Why the affine dictionary and a truncated update").
    observables: str = key("affine", Observables(), "the dictionary phi(x); must match the model file's")
    # One class each, mjland/koopman/adaptation/.
    structure: str = key(
        "input_affine", Choice(STRUCTURES),
        "which columns of [A B] adapt, and by which law (mjland/koopman/adaptation/)",
    )  # fmt: skip
    # The input gain zeta*dt/h > 0: its sign is known.
    b_min_ratio: float = key(
        0.2, nonneg(1e6), "B's flow row kept above this multiple of the offline B (0: not)"
    )
    # zeta*dt/h reaches ~100 B0 at h = 0.05 m: only the sign matters.
    b_max_ratio: float = key(200.0, positive(1e6), "B's flow row kept below this multiple of the offline B")

    def __post_init__(self):
        check_keys(self, "koopman")
        if self.b_max_ratio < self.b_min_ratio:
            raise ConfigError("koopman.b_max_ratio: must be >= koopman.b_min_ratio")
        _, has_constant = parse_dictionary(self.observables)
        if self.structure not in ("full", "paper_law") and not has_constant:
            raise ConfigError(
                f"koopman.structure: {self.structure!r} needs a dictionary with a constant (e.g. "
                f"'affine'), got observables {self.observables!r}; use structure = 'full' or 'paper_law'"
            )


@dataclass(frozen=True)
class OSQPConfig:
    """The OSQP settings of the MPC's QP (``mjland.control.osqp_solver.OSQPSettings.of`` reads them).

    eps 1e-6 (abs and rel), no polishing: the first input within 1e-3 m/s^2 of a 1e-9
    solution of the same QP over the landing's envelope (tests/control/test_mpc_accuracy.py); the
    iteration cap leaves room for horizon 40. 2 scaling passes, not OSQP's 10: each
    adaptation refactorises (docs/tuning.md).
    """

    eps_abs: float = key(1e-6, positive(1.0), "OSQP's absolute tolerance")
    eps_rel: float = key(1e-6, nonneg(1.0), "OSQP's relative tolerance")
    max_iter: int = key(4000, Int(1, 1_000_000), "OSQP's iteration cap per solve")
    polishing: bool = key(False, Flag(), "OSQP's solution polishing")
    scaling: int = key(2, Int(0, 100), "OSQP's scaling passes")

    def __post_init__(self):
        check_keys(self, "mpc.osqp")


@dataclass(frozen=True)
class MPCConfig:
    """The OSQP MPC of paper eq. (MPC controller); the paper leaves these open.

    Horizon b = 10, P = P_b = 100, R = 0.05: tuned on the 1-D plant of eq. (1) and on
    synthetic-sensor MuJoCo landings (docs/tuning.md, with the figures).
    Bounds: |u| <= 5 m/s^2 keeps the collective thrust within about 0.5 g to 1.5 g;
    |x| <= 2 1/s is the flow range the shipped model was trained on.
    """

    horizon: int = key(10, Int(1, 1000), "the MPC's horizon b (steps)")
    # R (C B / C B_offline)^2 (u - u_ss)^2 is not in the paper (mjland/control/cost_shaping.py).
    input_cost: str = key(
        "paper", Choice(INPUT_COSTS),
        "paper: R u^2; steady_gain_scaled: R scaled by the input gain, about the steady input",
    )  # fmt: skip
    p_weight: float = key(100.0, nonneg(1e6), "the flow error's weight P per step")
    p_terminal: float = key(100.0, nonneg(1e6), "the flow error's weight P_b at the horizon's end")
    r_weight: float = key(0.05, positive(1e6), "the input's weight R")
    # The shipped vehicle's thrust spans u = -g (rotors off) to about +30 m/s^2 (4 x 13 N).
    u_min_mps2: float = key(-5.0, Real(-10.0, 30.0), "the lowest input u (m/s^2 of vertical acceleration)")
    u_max_mps2: float = key(5.0, Real(-10.0, 30.0), "the highest input u (m/s^2)")
    x_min: float = key(-2.0, Real(-10.0, 10.0), "the lowest flow x the MPC plans (1/s)")
    x_max: float = key(2.0, Real(-10.0, 10.0), "the highest flow x the MPC plans (1/s)")
    osqp: OSQPConfig = section(OSQPConfig, "the QP solver's settings")

    def __post_init__(self):
        check_keys(self, "mpc")
        if self.u_min_mps2 >= self.u_max_mps2:
            raise ConfigError("mpc.u_min_mps2: must be < mpc.u_max_mps2")
        if self.x_min >= self.x_max:
            raise ConfigError("mpc.x_min: must be < mpc.x_max")


@dataclass(frozen=True)
class TriggerConfig:
    """Adaptation trigger (sigma, beta) and control trigger (gamma, alpha, Q = q I)."""

    sigma: float = key(5e-8, positive(1e6), "the adaptation trigger's threshold sigma")
    beta: float = key(0.09, Real(0.0, 1.0, lo_open=True), "the adaptation trigger's decay beta")
    gamma: float = key(1e-4, positive(1e6), "the control trigger's threshold gamma")
    alpha: float = key(0.09, Real(0.0, 1.0, lo_open=True), "the control trigger's decay alpha")
    q_weight: float = key(100.0, positive(1e6), "the control trigger's weight Q = q I")

    def __post_init__(self):
        check_keys(self, "triggers")


@dataclass(frozen=True)
class RunConfig:
    """Scheme, initial condition, reference and limits of one landing."""

    scheme: str = key(
        "etac", Choice(SCHEMES), "the controller: a paper scheme or a baseline (docs/baselines.md)"
    )
    # The lower bound on h0 is the model's camera height above the feet (Scene.reset checks).
    h0_m: float = key(5.0, positive(H0_MAX_M), "the camera's start height above the deck (m)")
    v0_mps: float = key(
        1.0, Real(-V0_MAX_MPS, V0_MAX_MPS), "the start vertical speed relative to the deck (m/s, + up)"
    )
    x_ref: float = key(
        -0.3, Real(X_REF_MIN, 0.0, hi_open=True), "the flow reference x = hdot/h (1/s, < 0: descent)"
    )
    seed: int = key(0, Int(0), "seed of the sensor noise and the world's draws")
    max_time_s: float = key(40.0, positive(MAX_TIME_CAP_S), "the run ends as a timeout after this long (s)")
    terminal_clearance_m: float = key(
        0.05, nonneg(1.0), "the height above the deck that ends the descent (m)"
    )
    crash_speed_mps: float = key(
        0.5, positive(20.0), "a touchdown faster than this (relative) is a crash (m/s)"
    )
    # The world can push the vehicle off a level rest (wind, IMU errors, a varied vehicle):
    # the hover settles its own wind trim (mjland/control/preroll.py); not counted in any metric.
    settle_s: float = key(
        6.0, nonneg(60.0), "the hover on the vehicle's own sensors before the landing (s; 0: none)"
    )

    def __post_init__(self):
        if check_finite("run", "x_ref", self.x_ref) >= 0:
            raise ConfigError(f"run.x_ref: must be < 0 (descent), got {self.x_ref!r}")
        check_keys(self, "run")


@dataclass(frozen=True)
class GuidanceConfig:
    """The lateral position hold over the pad centre (mjland/guidance/lateral.py) and the touchdown's timing.

    The hold acts only on a marked deck (``platform.marking``) with the vision sensor: the pad's
    pose in the frames keeps the vehicle's position relative to the pad centre; without a
    known position, the inner loop's velocity-only hold flies as on an unmarked deck. The
    timing (mjland/guidance/timing.py) holds a height above the deck until the deck is predicted
    quiet over the descent; it needs the same pad (a rule between sections says so).
    """

    # Off by default: on the at-sea target's marked-deck draws the hold, losing the pad from view in
    # the wind's trim, landed fewer soft than the velocity hold alone (docs/guidance.md).
    position_hold: bool = key(False, Flag(), "hold the vehicle over the pad centre when the pad is seen")
    # The body-fixed camera looks downwind of a vehicle trimmed into the wind: aimed, the pad stays in view
    # (off until a campaign says it pays: docs/guidance.md).
    aim_camera: bool = key(
        False, Flag(), "hold upwind of the pad by h tan(trim), where the trimmed camera looks at it"
    )
    # Stiffer than the point-mass default: gusts near the deck must be caught within the slow final descent.
    omega_rad_s: float = key(1.5, Real(0.1, 5.0), "the position loop's natural frequency (rad/s)")
    damping_ratio: float = key(0.8, Real(0.2, 3.0), "the position loop's damping ratio")
    trim_time_s: float = key(2.0, Real(0.5, 60.0), "the wind trim integral's time constant (s)")
    tilt_far_deg: float = key(20.0, Real(0.5, 30.0), "the correction's tilt limit at 3 m and above (deg)")
    # Turbulence near the deck needs authority: a tighter limit lets a gust carry the vehicle off the pad.
    tilt_near_deg: float = key(15.0, Real(0.5, 30.0), "the correction's tilt limit at 0.5 m and below (deg)")
    # A pose costs about as much as the flow's own frame; the filter coasts between poses on the IMU.
    pad_frame_divisor: int = key(5, Int(1, 100), "the pad's pose is measured in every this many frames")
    # The translation of a small marker is good, its rotation not: it gives the position only.
    pad_min_side_px: float = key(
        10.0, Real(4.0, 100.0), "a marker of fewer pixels per side is not used for the pad's pose (px)"
    )
    # A pose's deck normal is used only from a marker this large.
    normal_min_side_px: float = key(
        18.0, Real(4.0, 200.0), "a pose's deck normal is fused only from a marker this large (px)"
    )
    position_sigma_per_m: float = key(
        0.03, Real(0.001, 1.0), "a pad position's sigma per metre of height (m/m; attitude error included)"
    )
    # Past this the position is unknown: the velocity-only hold takes over.
    position_sigma_max_m: float = key(
        0.5, Real(0.01, 10.0), "the horizontal position sigma past which the pad position is unknown (m)"
    )
    # Off by default: every result is reported with and without it (docs/guidance.md, "The timing layer").
    timing: str = key(
        "none",
        Choice(TIMINGS), "the touchdown's timing: none, or hold above the deck until it is predicted quiet"
    )
    # A few vehicle sizes above the deck: clear of its heave, the pad's medium marker in view.
    timing_hold_height_m: float = key(
        1.5, Real(0.3, 10.0), "the height above the deck the timing holds at until it commits (m)"
    )
    # The predictor needs 30 s of history; the hold's time comes on top of run.max_time_s (Episode.max_steps),
    # and a deck never quiet is landed on anyway after this.
    timing_max_wait_s: float = key(
        30.0, Real(1.0, 600.0), "the longest hold: the descent is committed after it (s; reason 'timeout')"
    )
    timing_margin_sigmas: float = key(
        2.0, Real(0.0, 5.0), "the forecast's sigmas kept from each deck limit by the quiescence rule"
    )

    def __post_init__(self):
        check_keys(self, "guidance")
        if self.tilt_near_deg > self.tilt_far_deg:
            raise ConfigError(
                f"guidance.tilt_near_deg: must be <= guidance.tilt_far_deg ({self.tilt_far_deg}), "
                f"got {self.tilt_near_deg!r}"
            )


@dataclass(frozen=True)
class FailsafeConfig:
    """The sensor-loss failsafe of the landing loop (mjland/control/failsafe.py: the rule and its arithmetic).

    After ``hold_after_s`` of consecutive invalid measurements it overrides the controller
    and stops the descent (at most ``max_accel_mps2`` upward); it hands back at the first
    valid measurement; after ``abort_after_s`` without one the run ends as a "fault".
    """

    enabled: bool = key(True, Flag(), "the failsafe watches the measurements")
    hold_after_s: float = key(0.2, Real(0.0, 2.0), "invalid measurements this long stop the descent (s)")
    abort_after_s: float = key(
        3.0, Real(0.0, 60.0, lo_open=True), "no valid measurement this long ends the run as a fault (s)"
    )
    # 1.3 kg x (g + 15) = 32 N of the rotors' 52 N, leaving attitude authority.
    max_accel_mps2: float = key(15.0, Real(2.0, 30.0), "the most upward acceleration of the stop (m/s^2)")
    # A lower known bound than the envelope's top makes the recovery climb gentler.
    max_start_height_m: float = key(
        H0_MAX_M, positive(H0_MAX_M), "the highest start the vehicle knows of (m; >= run.h0_m)"
    )

    def __post_init__(self):
        check_keys(self, "failsafe")
        if self.abort_after_s <= self.hold_after_s:
            raise ConfigError(
                f"failsafe.abort_after_s: must be > failsafe.hold_after_s ({self.hold_after_s}), "
                f"got {self.abort_after_s!r}"
            )


@dataclass(frozen=True)
class ExperimentalConfig:
    """Options no shipped configuration uses, kept to reproduce what docs/tuning.md measured."""

    # Not in the paper (off: the paper's control-event rule).
    resolve_on_adaptation: bool = key(
        False, Flag(), "also re-solve the MPC at every step whose adaptation was applied"
    )

    def __post_init__(self):
        check_keys(self, "experimental")


@dataclass(frozen=True)
class PIConfig:
    """The fixed-gain constant-divergence PI (``run.scheme = "pi"``; docs/baselines.md)."""

    kp: float = key(40.0, positive(1e4), "the PI's proportional gain (m/s^2 per 1/s of flow error)")
    ki: float = key(50.0, nonneg(1e4), "the PI's integral gain")

    def __post_init__(self):
        check_keys(self, "baselines.pi")


@dataclass(frozen=True)
class AdaptivePIConfig:
    """Ho et al.'s adaptive-gain landing (``run.scheme = "adaptive_pi"``; docs/baselines.md).

    The start gain and its growth in the hover probe, the oscillation cue (a variance of x
    over the window, low-passed, held ``transition_s``, or the command outside its bounds on
    ``saturation_fraction`` of the window), the cut after it, the settle time and the gain
    floor; ``critical_gain_per_m`` turns the oscillation gain into a height estimate (reported).
    """

    gain_start: float = key(10.0, positive(1e4), "the probe's start gain")
    ki_over_kp: float = key(1.25, nonneg(1e4), "the integral gain as a multiple of the proportional")
    growth_per_s: float = key(1.0, positive(1e4), "the gain's growth rate in the probe (1/s, exponential)")
    osc_variance: float = key(
        5e-5, positive(1e4), "the oscillation cue's threshold on -cov(u, x) / gain, a variance of x (1/s^2)"
    )
    window_s: float = key(0.5, positive(1e4), "the window of the oscillation cue (s)")
    lowpass_s: float = key(0.2, positive(1e4), "the cue's low-pass time constant (s)")
    transition_s: float = key(0.5, nonneg(1e4), "how long the cue must hold (s)")
    reduction: float = key(
        0.5, Real(0.0, 1.0, lo_open=True), "the gains after the oscillation, a fraction of the gain found"
    )
    settle_s: float = key(2.0, nonneg(1e4), "the hold at the start gain before the probe, after the cut (s)")
    gain_min: float = key(0.5, positive(1e4), "the gain's floor")
    saturation_fraction: float = key(
        0.2, Real(0.0, 1.0, lo_open=True), "the window's share of saturated commands that also cues"
    )
    critical_gain_per_m: float = key(
        120.0, nonneg(1e4), "the oscillation gain per metre of height (for the reported height estimate)"
    )

    def __post_init__(self):
        check_keys(self, "baselines.adaptive_pi")


@dataclass(frozen=True)
class BaselinesConfig:
    """Gains of the baselines' PI laws (``mjland.control.baselines``; docs/baselines.md), one section each."""

    pi: PIConfig = section(PIConfig, "the fixed-gain divergence PI (run.scheme = 'pi')")
    adaptive_pi: AdaptivePIConfig = section(
        AdaptivePIConfig, "the adaptive-gain landing (run.scheme = 'adaptive_pi')"
    )

    def __post_init__(self):
        check_keys(self, "baselines")


__all__ = [
    "AdaptivePIConfig",
    "BaselinesConfig",
    "ExperimentalConfig",
    "FailsafeConfig",
    "GroundEffectConfig",
    "KoopmanConfig",
    "MPCConfig",
    "OSQPConfig",
    "PIConfig",
    "PlatformConfig",
    "RunConfig",
    "SceneConfig",
    "SensorConfig",
    "SineConfig",
    "TriggerConfig",
    "VehicleConfig",
    "VisionConfig",
]
