"""The world's sections: the scene, the deck's platform, ground effect, the vehicle.

How a section declares and checks its keys: ``mjland.config.sections``.
"""

from __future__ import annotations

from dataclasses import dataclass

from mjland.config.checks import NOMINAL, ConfigError, resolve_nominal
from mjland.config.choices import MARKINGS, PROFILES, TEXTURES
from mjland.config.keys import (
    Choice,
    FilePath,
    Flag,
    Int,
    NominalOr,
    Real,
    check_keys,
    key,
    nonneg,
    positive,
    section,
)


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
    # Near the deck the ventral flow v/h of a given drift grows like 1/h, and with it the tilt the hold
    # asks for: at sea the vehicle met the deck tilted past its wind's demand (docs/at_sea_results.md).
    lateral_hold_min_height_m: float = key(
        0.0, Real(0.0, 10.0),
        "below this estimated height the lateral hold acts on v / this height, not v / h (m; 0: off)",
    )
    # The accelerometer feels a gust before the flow shows the drift it causes (mjland/sim/vehicle.py).
    drag_feedforward: bool = key(
        True, Flag(), "add the tilt that balances the drag the accelerometer measures to the lateral hold"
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


__all__ = ["GroundEffectConfig", "PlatformConfig", "SceneConfig", "SineConfig", "VehicleConfig"]
