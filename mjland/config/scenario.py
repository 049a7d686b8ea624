"""``Config``: the whole landing scenario, one field per section; built from dicts and TOML files.

Unknown sections and keys are refused with one line naming them; old files are translated
first (``mjland.config.legacy``). ``merge_overrides`` layers ``{section: {key: value}}``
tables key by key (presets, sweeps, ``--set``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from mjland.config.checks import ConfigError
from mjland.config.disturbances import (
    CameraConfig,
    ImuConfig,
    MotorsConfig,
    SeaConfig,
    SensorLossConfig,
    WindConfig,
)
from mjland.config.files import read_toml
from mjland.config.sections import (
    BaselinesConfig,
    ExperimentalConfig,
    FailsafeConfig,
    GroundEffectConfig,
    KoopmanConfig,
    MPCConfig,
    PlatformConfig,
    RunConfig,
    SceneConfig,
    SensorConfig,
    TriggerConfig,
    VehicleConfig,
)


@dataclass(frozen=True)
class Config:
    """The complete, resolved scenario of one landing."""

    scene: SceneConfig = field(default_factory=SceneConfig)
    platform: PlatformConfig = field(default_factory=PlatformConfig)
    ground_effect: GroundEffectConfig = field(default_factory=GroundEffectConfig)
    vehicle: VehicleConfig = field(default_factory=VehicleConfig)
    sensor: SensorConfig = field(default_factory=SensorConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    koopman: KoopmanConfig = field(default_factory=KoopmanConfig)
    mpc: MPCConfig = field(default_factory=MPCConfig)
    triggers: TriggerConfig = field(default_factory=TriggerConfig)
    run: RunConfig = field(default_factory=RunConfig)
    failsafe: FailsafeConfig = field(default_factory=FailsafeConfig)
    experimental: ExperimentalConfig = field(default_factory=ExperimentalConfig)
    baselines: BaselinesConfig = field(default_factory=BaselinesConfig)
    sea: SeaConfig = field(default_factory=SeaConfig)
    wind: WindConfig = field(default_factory=WindConfig)
    motors: MotorsConfig = field(default_factory=MotorsConfig)
    imu: ImuConfig = field(default_factory=ImuConfig)
    sensor_loss: SensorLossConfig = field(default_factory=SensorLossConfig)

    def __post_init__(self):
        dt = self.scene.control_dt_s
        if self.run.max_time_s < dt:
            raise ConfigError(
                f"run.max_time_s: must be at least one control step (scene.control_dt_s = {dt:g} s), "
                f"got {self.run.max_time_s!r}"
            )
        if self.failsafe.max_start_height_m < self.run.h0_m:
            raise ConfigError(
                f"failsafe.max_start_height_m: must be >= run.h0_m ({self.run.h0_m:g} m), the failsafe's "
                f"stopping arithmetic needs a true bound; got {self.failsafe.max_start_height_m!r}"
            )

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """Plain nested dict, the shape of the TOML file."""
        return {f.name: dataclasses.asdict(getattr(self, f.name)) for f in fields(self)}

    def with_overrides(self, overrides: dict[str, dict[str, Any]]) -> Config:
        """A copy with ``{section: {key: value}}`` replaced (validated, unknown keys refused)."""
        return from_dict(merge_overrides(self.to_dict(), overrides))


_SECTIONS: dict[str, type] = {f.name: f.default_factory for f in fields(Config)}  # type: ignore[misc]


def merge_overrides(base: dict, over: dict) -> dict:
    """``{section: {key: value}}`` layers merged key by key, ``over`` winning; unknown sections refused."""
    out = {k: dict(v) for k, v in base.items()}
    for section, values in over.items():
        if section not in _SECTIONS:
            raise ConfigError(f"{section}: unknown section; allowed: {', '.join(_SECTIONS)}")
        if not isinstance(values, dict):
            raise ConfigError(f"{section}: expected a table of keys, got {values!r}")
        out.setdefault(section, {}).update(values)
    return out


def from_dict(data: dict[str, Any]) -> Config:
    """Build a Config from nested dicts, refusing unknown sections and keys (old ones translated)."""
    from mjland.config.legacy import migrate

    data = migrate(data)
    kwargs = {}
    for section, values in data.items():
        cls = _SECTIONS.get(section)
        if cls is None:
            raise ConfigError(f"{section}: unknown section; allowed: {', '.join(_SECTIONS)}")
        if not isinstance(values, dict):
            raise ConfigError(f"{section}: expected a table of keys, got {values!r}")
        known = {f.name for f in fields(cls)}
        for key in values:
            if key not in known:
                raise ConfigError(f"{section}.{key}: unknown key; allowed: {', '.join(sorted(known))}")
        kwargs[section] = cls(**values)
    return Config(**kwargs)


def load_toml(path: str | Path) -> Config:
    """Read a scenario TOML file (sections as in ``Config``); missing keys take defaults."""
    return from_dict(read_toml(path))


__all__ = ["Config", "from_dict", "load_toml", "merge_overrides"]
