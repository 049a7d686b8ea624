"""The controller's and the run's sections: model, MPC, triggers, run, failsafe, experimental.

The Koopman model, the MPC and its OSQP settings, the triggers, the run, the sensor-loss
failsafe, the options no shipped configuration uses.

How a section declares and checks its keys: ``mjland.config.sections``.
"""

from __future__ import annotations

from dataclasses import dataclass

from mjland.config.checks import ConfigError, check_finite
from mjland.config.choices import INPUT_COSTS, SCHEMES, STRUCTURES, parse_dictionary
from mjland.config.keys import (
    Choice,
    FilePath,
    Flag,
    Int,
    Observables,
    Real,
    check_keys,
    key,
    nonneg,
    positive,
    section,
)
from mjland.config.limits import H0_MAX_M, MAX_TIME_CAP_S, V0_MAX_MPS, X_REF_MIN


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
class FailsafeConfig:
    """The sensor-loss failsafe of the landing loop (mjland/control/failsafe.py: the rule and its arithmetic).

    After ``hold_after_s`` of consecutive invalid measurements it overrides the controller
    and stops the descent (at most ``max_accel_mps2`` upward); it hands back after
    ``release_after_s`` of valid measurements in a row; after ``abort_after_s`` without
    control handed back the run ends as a "fault".
    """

    enabled: bool = key(True, Flag(), "the failsafe watches the measurements")
    hold_after_s: float = key(0.2, Real(0.0, 2.0), "invalid measurements this long stop the descent (s)")
    abort_after_s: float = key(
        3.0, Real(0.0, 60.0, lo_open=True), "this long without handing back ends the run as a fault (s)"
    )
    # One valid frame among invalid ones is often the camera seeing something else (the
    # ground past the deck's edge); a run of them is the sensor back.
    release_after_s: float = key(
        0.2, Real(0.0, 2.0), "valid measurements this long in a row hand control back (s; 0: the first)"
    )
    # 1.3 kg x (g + 15) = 32 N of the rotors' 52 N, leaving attitude authority.
    max_accel_mps2: float = key(15.0, Real(2.0, 30.0), "the most upward acceleration of the stop (m/s^2)")
    # A lower known bound than the envelope's top makes the recovery climb gentler.
    max_start_height_m: float = key(
        H0_MAX_M, positive(H0_MAX_M), "the highest start the vehicle knows of (m; >= run.h0_m)"
    )

    def __post_init__(self):
        check_keys(self, "failsafe")
        if self.abort_after_s <= self.hold_after_s + self.release_after_s:
            raise ConfigError(
                f"failsafe.abort_after_s: must be > failsafe.hold_after_s + failsafe.release_after_s "
                f"({self.hold_after_s + self.release_after_s:g}), "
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


__all__ = [
    "ExperimentalConfig",
    "FailsafeConfig",
    "KoopmanConfig",
    "MPCConfig",
    "OSQPConfig",
    "RunConfig",
    "TriggerConfig",
]
