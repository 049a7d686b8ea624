"""The shipped variants, one named TOML file of config overrides each: ``mjland land --preset NAME``.

- ``default``: mjland's default ETAC (no overrides);
- ``paper_law``: the paper's adaptation law, literally, on its dictionary {x, x^2};
- ``vision_lag_tolerant``: an ETAC tolerant of a lagging flow estimate.

Each file's first line is its one-line summary (``mjland land --help`` lists them), the
comment below it says why it exists and what it measured.
"""

from __future__ import annotations

from pathlib import Path

from mjland.config.checks import ConfigError
from mjland.config.files import read_toml

_DIR = Path(__file__).resolve().parent


def preset_names() -> list[str]:
    """Names of the shipped presets (file stems)."""
    return sorted(p.stem for p in _DIR.glob("*.toml"))


def _check(name: str) -> Path:
    if name not in preset_names():
        raise ConfigError(f"preset: got {name!r}; allowed: {', '.join(preset_names())}")
    return _DIR / f"{name}.toml"


def load_preset(name: str) -> dict:
    """A preset's ``{section: {key: value}}`` overrides."""
    return read_toml(_check(name))


def preset_summary(name: str) -> str:
    """A preset's one-line summary (the file's first comment line)."""
    first = _check(name).read_text().splitlines()[0]
    return first.lstrip("#").strip()


def preset_config(name: str, base=None):
    """The whole ``Config`` of a preset, over ``base`` (default: the defaults)."""
    from mjland.config.scenario import Config

    return (base or Config()).with_overrides(load_preset(name))


__all__ = ["load_preset", "preset_config", "preset_names", "preset_summary"]
