"""The sections of a landing scenario as frozen, validated dataclasses (one per TOML table).

One module per part of the system: ``world`` (scene, platform, ground effect, vehicle),
``sensing`` (sensor, vision), ``control`` (Koopman model, MPC, triggers, run, failsafe,
experimental), ``guidance``, ``baselines``.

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

from mjland.config.sections.baselines import AdaptivePIConfig, BaselinesConfig, PIConfig
from mjland.config.sections.control import (
    ExperimentalConfig,
    FailsafeConfig,
    KoopmanConfig,
    MPCConfig,
    OSQPConfig,
    RunConfig,
    TriggerConfig,
)
from mjland.config.sections.guidance import GuidanceConfig
from mjland.config.sections.sensing import SensorConfig, VisionConfig
from mjland.config.sections.world import (
    GroundEffectConfig,
    PlatformConfig,
    SceneConfig,
    SineConfig,
    VehicleConfig,
)

__all__ = [
    "AdaptivePIConfig",
    "BaselinesConfig",
    "ExperimentalConfig",
    "FailsafeConfig",
    "GroundEffectConfig",
    "GuidanceConfig",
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
