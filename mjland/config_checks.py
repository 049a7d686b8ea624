"""Field checks for the configuration dataclasses: one-line errors naming ``section.key``."""

from __future__ import annotations

import math
from typing import Any

from mjland.errors import InputError


class ConfigError(InputError):
    """A configuration value that is not allowed; the message names the field."""


def check_finite(section: str, name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{section}.{name}: expected a number, got {value!r}")
    if not math.isfinite(value):
        raise ConfigError(f"{section}.{name}: must be a finite number, got {value!r}")
    return float(value)


def check_positive(section: str, name: str, value: Any) -> None:
    if check_finite(section, name, value) <= 0:
        raise ConfigError(f"{section}.{name}: must be > 0, got {value!r}")


def check_nonneg(section: str, name: str, value: Any) -> None:
    if check_finite(section, name, value) < 0:
        raise ConfigError(f"{section}.{name}: must be >= 0, got {value!r}")


def check_in_range(section: str, name: str, value: Any, lo: float, hi: float, *, lo_open=False) -> None:
    v = check_finite(section, name, value)
    ok = (v > lo if lo_open else v >= lo) and v <= hi
    if not ok:
        left = "(" if lo_open else "["
        raise ConfigError(f"{section}.{name}: must be in {left}{lo}, {hi}], got {value!r}")


def check_choice(section: str, name: str, value: Any, allowed: tuple[str, ...]) -> None:
    if value not in allowed:
        raise ConfigError(
            f"{section}.{name}: got {value!r}; allowed: {', '.join(repr(a) for a in allowed)}"
        )


def check_int(section: str, name: str, value: Any, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ConfigError(f"{section}.{name}: must be an integer >= {minimum}, got {value!r}")
