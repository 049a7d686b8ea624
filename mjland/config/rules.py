"""The rules between sections, checked in one step whenever a ``Config`` is made or overridden.

Each rule reads the whole ``Config`` and raises ``ConfigError`` in one line naming the key it
refuses; a section's rules between its own keys are in its ``__post_init__``. What needs a
file to decide (the model's physics step, the camera's height above the feet, the Koopman
model's dictionary) is checked where that file is read.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from mjland.config.checks import ConfigError


def _max_time_holds_a_step(config: Any) -> None:
    dt = config.scene.control_dt_s
    if config.run.max_time_s < dt:
        raise ConfigError(
            f"run.max_time_s: must be at least one control step (scene.control_dt_s = {dt:g} s), "
            f"got {config.run.max_time_s!r}"
        )


def _failsafe_knows_the_start(config: Any) -> None:
    if config.failsafe.max_start_height_m < config.run.h0_m:
        raise ConfigError(
            f"failsafe.max_start_height_m: must be >= run.h0_m ({config.run.h0_m:g} m), the failsafe's "
            f"stopping arithmetic needs a true bound; got {config.failsafe.max_start_height_m!r}"
        )


def _timing_sees_the_pad(config: Any) -> None:
    # The timing knows the deck only by the pad's pose: without it it would silently do nothing.
    if config.guidance.timing == "none":
        return
    if config.sensor.kind != "vision" or config.platform.marking == "none":
        raise ConfigError(
            f"guidance.timing: {config.guidance.timing!r} needs the deck's pose from its pad: sensor.kind = "
            f"'vision' and a marked deck (platform.marking), got sensor.kind = {config.sensor.kind!r}, "
            f"platform.marking = {config.platform.marking!r}"
        )


#: Every rule between sections, in the order they are checked.
RULES: tuple[Callable[[Any], None], ...] = (
    _max_time_holds_a_step,
    _failsafe_knows_the_start,
    _timing_sees_the_pad,
)


def check_rules(config: Any) -> None:
    """Every rule between sections of ``config``; the first broken one raises."""
    for rule in RULES:
        rule(config)


__all__ = ["RULES", "check_rules"]
