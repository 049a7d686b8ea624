"""The paper's sensor: true flow plus white Gaussian noise at an SNR, seeded; the SNR's arithmetic.

``sigma = rms(x_ref) / 10^(SNR/20)`` (docs/architecture.md, "The world"); an injected loss
(``[sensor_loss]``) gives the last value, invalid.
"""

from __future__ import annotations

import math

import numpy as np

from mjland.config import SensorLossConfig
from mjland.interfaces import SensedScene
from mjland.sensing.sensor_loss import LossWindow
from mjland.types import FlowMeasurement

#: The reason an injected loss gives (``[sensor_loss]``).
INJECTED_LOSS = "sensor loss (injected)"


def noise_sigma(snr_db: float, x_ref_rms: float) -> float:
    """White-noise standard deviation for an SNR in dB: ``rms(x_ref) / 10^(SNR/20)``."""
    return float(x_ref_rms) / 10.0 ** (float(snr_db) / 20.0)


def snr_db(x_true: np.ndarray, x_est: np.ndarray) -> float:
    """``20 log10(rms(x_true) / rms(x_est - x_true))``: the benchmark's and the sensor's SNR."""
    t = np.asarray(x_true, dtype=float)
    e = np.asarray(x_est, dtype=float) - t
    return float(20.0 * np.log10(np.sqrt(np.mean(t**2)) / np.sqrt(np.mean(e**2))))


class SyntheticSensor:
    """True flow and ventral flows plus white Gaussian noise of ``sigma`` (paper section IV).

    ``loss``: an injected loss (``[sensor_loss]``), during which it gives its last value, invalid.
    """

    #: No camera: no frame to draw.
    last_frame = None

    def __init__(self, snr_db: float, x_ref_rms: float, rng: np.random.Generator,
                 loss: SensorLossConfig | None = None):
        if not math.isfinite(snr_db):
            raise ValueError(f"sensor.snr_db: must be finite, got {snr_db!r}")
        self.snr_db = float(snr_db)
        self.sigma = noise_sigma(snr_db, x_ref_rms)
        self.rng = rng
        self.loss = LossWindow(loss or SensorLossConfig())
        self.invalid_frames = 0  # only an injected loss gives an invalid measurement
        self._held = FlowMeasurement(0.0, valid=False, reason=INJECTED_LOSS)

    def reset(self) -> None:
        """Nothing to forget: the noise stream continues (``reseed`` repeats one)."""
        self.invalid_frames = 0
        self.loss.reset()
        self._held = FlowMeasurement(0.0, valid=False, reason=INJECTED_LOSS)

    def reseed(self, seed: int) -> None:
        """Start the noise stream of ``seed`` afresh (as a new sensor built with that seed)."""
        self.rng = np.random.default_rng(seed)

    def set_reference(self, x_ref_rms: float) -> None:
        """The noise of the same SNR relative to a new reference's RMS (a new ``x_ref``)."""
        self.sigma = noise_sigma(self.snr_db, x_ref_rms)

    def close(self) -> None:
        """Nothing to free."""

    def measure(self, scene: SensedScene) -> FlowMeasurement:
        """``scene.true_flow`` and ``scene.true_ventral_flow`` plus independent noise."""
        n = self.rng.standard_normal(3) * self.sigma
        vx, vy = scene.true_ventral_flow
        m = FlowMeasurement(
            divergence=float(scene.true_flow + n[0]),
            ventral_x=float(vx + n[1]),
            ventral_y=float(vy + n[2]),
        )
        if self.loss.on(scene):
            self.invalid_frames += 1
            h = self._held
            return FlowMeasurement(h.divergence, h.ventral_x, h.ventral_y, valid=False, reason=INJECTED_LOSS)
        self._held = m
        return m


__all__ = ["INJECTED_LOSS", "SyntheticSensor", "noise_sigma", "snr_db"]
