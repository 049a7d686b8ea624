"""Self-induced oscillation of a landing, measured from its trajectory: where it starts and how large.

de Croon (2016) predicts that a fixed-gain constant-divergence loop starts to oscillate
below a height proportional to its gain. To see it in a run: the true flow ``x`` minus its
moving average over ``window_s`` is the fast part; its moving RMS over the same window
is the oscillation's size. The onset is the first instant (after ``skip_s``, past the
start's transient) where that RMS exceeds ``threshold`` (1/s); the amplitude is half the
peak-to-peak of ``x`` and of ``h`` over the run's last ``tail_s``.

Pure numerics (numpy).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Oscillation:
    """The onset (None if it never starts) and the amplitude at the end of a run."""

    onset_time_s: float | None
    onset_height_m: float | None
    flow_amplitude: float  # half peak-to-peak of x over the tail (1/s)
    height_amplitude_m: float  # half peak-to-peak of h over the tail (m)
    tail_mean_height_m: float


def moving_rms_of_fast_part(x: np.ndarray, n: int) -> np.ndarray:
    """RMS over ``n`` samples of ``x`` minus its ``n``-sample moving average (same length)."""
    k = np.ones(n) / n
    fast = x - np.convolve(x, k, mode="same")
    return np.sqrt(np.convolve(fast * fast, k, mode="same"))


def measure_oscillation(
    t_s: np.ndarray, x: np.ndarray, h_m: np.ndarray, *, threshold: float = 0.05,
    window_s: float = 0.5, skip_s: float = 2.0, tail_s: float = 5.0,
) -> Oscillation:  # fmt: skip
    """Onset and amplitude of the oscillation of ``x`` (module docstring); samples at a fixed step."""
    t_s, x, h_m = (np.asarray(a, dtype=float) for a in (t_s, x, h_m))
    if len(t_s) < 2:
        raise ValueError("measure_oscillation: need at least two samples")
    dt = float(t_s[1] - t_s[0])
    n = max(2, int(round(window_s / dt)))
    rms = moving_rms_of_fast_part(x, n)
    valid = (t_s >= t_s[0] + skip_s) & (np.arange(len(x)) < len(x) - n)  # the last window is one-sided
    above = np.flatnonzero(valid & (rms > threshold))
    tail = t_s >= t_s[-1] - tail_s
    on = int(above[0]) if above.size else None
    return Oscillation(
        onset_time_s=None if on is None else float(t_s[on]),
        onset_height_m=None if on is None else float(h_m[on]),
        flow_amplitude=float(np.ptp(x[tail]) / 2),
        height_amplitude_m=float(np.ptp(h_m[tail]) / 2),
        tail_mean_height_m=float(h_m[tail].mean()),
    )


__all__ = ["Oscillation", "measure_oscillation", "moving_rms_of_fast_part"]
