"""The baselines' sections: ``[baselines.pi]`` and ``[baselines.adaptive_pi]``.

How a section declares and checks its keys: ``mjland.config.sections``.
"""

from __future__ import annotations

from dataclasses import dataclass

from mjland.config.keys import Real, check_keys, key, nonneg, positive, section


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


__all__ = ["AdaptivePIConfig", "BaselinesConfig", "PIConfig"]
