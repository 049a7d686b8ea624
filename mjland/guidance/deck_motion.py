"""Short-term prediction of the deck's heave, roll and pitch from their estimated history; pure numpy.

Ship-motion prediction over a few seconds from the motion's own recent record is
classically done with autoregressive models (the "first approaches, based on
analysing recent ship motion records" of quiescent-period prediction; docs/guidance.md).
Here each axis gets its own direct multi-horizon AR predictor, fitted by least squares:

1. the samples of the last ``window_s`` are put on a regular grid of ``step_s`` ending at
   the newest sample, by linear interpolation (the samples are the relative filter's
   estimates, already smoothed; averaging them into bins would distort the newest value,
   the one the forecast starts from);
2. for every horizon ``j = 1 .. horizon_s / step_s`` its own coefficients,
   ``y[k+j] = sum_i b_ji y[k-i] + c_j`` over ``order`` lags: with noisy estimates this is
   the least-squares best linear predictor at each horizon, where iterating a one-step
   model would compound the noise it was fitted on;
3. ``predict`` / ``forecast`` interpolate between the horizons; the rates are the central
   differences of the forecast;
4. each horizon's fit residual (corrected for the fitted unknowns) is the predictor's own
   error there, ``sigma``: the quiescence rule keeps that margin from its limits.

Nothing of the sea model is known to it: no frequencies, no spectrum, only samples
``(t, heave, roll, pitch)``, as the relative filter estimates them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

AXES = ("heave", "roll", "pitch")


@dataclass(frozen=True)
class DeckMotionParams:
    """History length, bin width, model order and the refit interval (s, s, steps, s)."""

    window_s: float = 120.0  # several peak periods (7-10 s at sea states 3-5) for a stable fit
    step_s: float = 0.2  # grid step: many per wave period, few enough AR terms for 6 s memory
    order: int = 30  # AR memory order * step_s = 6 s: most of one wave period
    ridge: float = 1e-12  # relative ridge: keeps a near-deterministic series solvable, biases nothing else
    refit_every_s: float = 1.0  # the fit follows a slowly changing sea; per-sample refits are waste
    min_history_s: float = 40.0  # below this the fit has too few equations per unknown
    max_gap_s: float = 2.0  # a longer hole in the history (pad out of view) makes the fit invalid
    horizon_s: float = 10.0  # the farthest forecast: a final descent from a few metres

    def __post_init__(self):
        for name in ("window_s", "step_s", "refit_every_s", "min_history_s", "max_gap_s",
                     "horizon_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"DeckMotionParams.{name}: must be a number > 0, got {v!r}")
        if isinstance(self.order, bool) or not isinstance(self.order, int) or self.order < 1:
            raise ValueError(f"DeckMotionParams.order: must be an integer >= 1, got {self.order!r}")
        if not (math.isfinite(self.ridge) and self.ridge >= 0):
            raise ValueError(f"DeckMotionParams.ridge: must be >= 0, got {self.ridge!r}")
        if self.min_history_s > self.window_s:
            raise ValueError("DeckMotionParams: min_history_s must be <= window_s")
        if self.min_history_s < 3 * self.order * self.step_s:
            raise ValueError("DeckMotionParams: min_history_s must hold at least 3 x order steps")
        # The shortest history's fit has one equation per (grid point - order - horizon steps).
        rows = int(self.min_history_s / self.step_s) + 1 - self.order - _horizon_steps(self) + 1
        if rows < 2 * (self.order + 1):
            raise ValueError(
                "DeckMotionParams: min_history_s too short for the order and horizon_s (the fit needs "
                f"min_history_s / step_s + 2 - order - horizon_s / step_s >= 2 (order + 1); got {rows} rows)"
            )


def _horizon_steps(params: DeckMotionParams) -> int:
    return max(2, int(math.ceil(params.horizon_s / params.step_s)) + 1)


@dataclass(frozen=True)
class DeckPrediction:
    """The deck's predicted motion at ``t_s`` (absolute time): values, rates and 1-sigma errors.

    ``heave_m`` is relative to the history's mean (the deck's rest height is not known here).
    ``sigma`` are the fit's RMS errors of (heave, roll, pitch) at this horizon.
    """

    t_s: float
    heave_m: float
    roll_rad: float
    pitch_rad: float
    heave_rate_mps: float
    roll_rate_rad_s: float
    pitch_rate_rad_s: float
    sigma: tuple[float, float, float]


@dataclass(frozen=True)
class DeckForecast:
    """Predicted motion on a time grid (arrays of one length), for the quiescence rule."""

    t_s: np.ndarray
    heave_m: np.ndarray
    roll_rad: np.ndarray
    pitch_rad: np.ndarray
    heave_rate_mps: np.ndarray
    roll_rate_rad_s: np.ndarray
    pitch_rate_rad_s: np.ndarray
    sigma: np.ndarray  # (n, 3): the fit's RMS error of heave, roll, pitch at each time
    rate_sigma: np.ndarray  # (n, 3): the same for their rates


class DeckMotionPredictor:
    """Per-axis AR prediction of heave, roll, pitch; ``add`` samples, then ``predict`` or ``forecast``."""

    def __init__(self, params: DeckMotionParams | None = None):
        self.params = params or DeckMotionParams()
        self.reset()

    def reset(self) -> None:
        """Forget the history and the fit."""
        self._t: list[float] = []
        self._y: list[tuple[float, float, float]] = []
        self._fit_t: float | None = None
        self._coef: np.ndarray | None = None  # (3, order + 1, horizons): lags newest first, then 1
        self._mean = np.zeros(3)
        self._tail: np.ndarray | None = None  # (3, order): the newest grid values, oldest first
        self._t_tail = 0.0  # time of the newest grid value (the newest sample's)
        self._sigma: np.ndarray | None = None  # (horizons + 1, 3): RMS error by horizon step
        self._rate_sigma = np.zeros((0, 3))  # the same for the rates

    def add(self, t_s: float, heave_m: float, roll_rad: float, pitch_rad: float) -> None:
        """One estimated deck pose at time ``t_s`` (s; non-decreasing). Non-finite samples are skipped."""
        vals = (float(heave_m), float(roll_rad), float(pitch_rad))
        if not (math.isfinite(t_s) and all(math.isfinite(v) for v in vals)):
            return
        if self._t and t_s < self._t[-1]:
            raise ValueError(f"DeckMotionPredictor.add: time went back ({t_s} < {self._t[-1]})")
        self._t.append(float(t_s))
        self._y.append(vals)
        # Keep a little more than the window: the grid's oldest point needs a sample before it.
        cut = t_s - self.params.window_s - 2.0 * self.params.step_s
        if self._t[0] < cut:
            k = int(np.searchsorted(np.asarray(self._t), cut))
            del self._t[:k], self._y[:k]

    @property
    def ready(self) -> bool:
        """Whether a fit exists (or can be made now) from a long and gap-free enough history."""
        return self._ensure_fit()

    def _series(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The history on a regular grid of ``step_s`` ending at the newest sample: (times, (3, n))."""
        p = self.params
        t = np.asarray(self._t)
        if t.size < 2 or t[-1] - t[0] < p.min_history_s:
            return None
        if np.max(np.diff(t)) > p.max_gap_s:
            return None
        y = np.asarray(self._y)
        n = int(min(p.window_s, t[-1] - t[0]) / p.step_s) + 1
        # The grid ends exactly at the newest sample: the forecast starts from it, undistorted.
        grid = t[-1] - p.step_s * np.arange(n - 1, -1, -1)
        return grid, np.array([np.interp(grid, t, y[:, a]) for a in range(3)])

    def _ensure_fit(self) -> bool:
        p = self.params
        if not self._t:
            return False
        if self._fit_t is not None and self._t[-1] - self._fit_t < p.refit_every_s:
            return self._coef is not None
        self._fit_t = self._t[-1]
        binned = self._series()
        if binned is None:
            self._coef = None
            return False
        grid, series = binned
        m = p.order
        h = self._horizon_steps
        self._mean = series.mean(axis=1)
        z = series - self._mean[:, None]
        n = z.shape[1]
        rows = n - m - h + 1
        coef = np.empty((3, m + 1, h))
        sigma = np.empty((h + 1, 3))
        rate_sigma = np.empty((h + 1, 3))
        for a in range(3):
            # Rows: [y[k] .. y[k-m+1], 1] -> y[k+1] .. y[k+h], one column of coefficients per horizon.
            lags = np.lib.stride_tricks.sliding_window_view(z[a], m)[:rows, ::-1]
            x = np.hstack([lags, np.ones((rows, 1))])
            y = np.lib.stride_tricks.sliding_window_view(z[a, m:], h)[:rows]
            # Ridge as extra rows, solved by SVD: the normal equations would square a smooth
            # series' condition number past double precision.
            lam = math.sqrt(p.ridge * float(np.mean(x * x)) * rows)
            xa = np.vstack([x, lam * np.eye(m + 1)])
            ya = np.vstack([y, np.zeros((m + 1, h))])
            coef[a] = np.linalg.lstsq(xa, ya, rcond=None)[0]
            # In-sample error by horizon, scaled by rows / (rows - unknowns) to undo the fit's optimism.
            res = np.hstack([np.zeros((rows, 1)), x @ coef[a] - y])
            scale = rows / (rows - m - 1)
            sigma[:, a] = np.sqrt(np.mean(res**2, axis=0) * scale)
            rate_sigma[:, a] = np.sqrt(np.mean(np.gradient(res, p.step_s, axis=1) ** 2, axis=0) * scale)
        self._rate_sigma = rate_sigma
        self._coef = coef
        self._tail = z[:, -m:].copy()
        self._t_tail = float(grid[-1])
        self._sigma = sigma
        return True

    @property
    def _horizon_steps(self) -> int:
        return _horizon_steps(self.params)

    def forecast(self, t_s) -> DeckForecast | None:
        """Predicted motion at the absolute times ``t_s`` (array); None if not ready.

        Times before the newest sample read the history's last value; past ``horizon_s`` the
        forecast is not extrapolated: it holds the horizon's value with an infinite sigma.
        """
        if not self._ensure_fit():
            return None
        assert self._tail is not None and self._sigma is not None and self._coef is not None
        p = self.params
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        ahead = np.maximum(t - self._t_tail, 0.0)
        regress = np.concatenate([self._tail[:, ::-1], np.ones((3, 1))], axis=1)  # newest first, 1
        path = np.einsum("am,amh->ah", regress, self._coef)  # (3, h): 1 .. h steps ahead
        grid = np.concatenate([self._tail[:, -1:], path], axis=1) + self._mean[:, None]
        hs = np.arange(grid.shape[1]) * p.step_s
        rate = np.gradient(grid, p.step_s, axis=1)
        val = np.array([np.interp(ahead, hs, grid[a]) for a in range(3)])
        dval = np.array([np.interp(ahead, hs, rate[a]) for a in range(3)])
        sig = np.array([np.interp(ahead, hs, self._sigma[:, a], right=np.inf) for a in range(3)]).T
        rsig = np.array([np.interp(ahead, hs, self._rate_sigma[:, a], right=np.inf) for a in range(3)]).T
        return DeckForecast(t, val[0], val[1], val[2], dval[0], dval[1], dval[2], sig, rsig)

    def predict(self, t_ahead_s: float) -> DeckPrediction | None:
        """The motion ``t_ahead_s`` after the newest sample; None until the history is long enough."""
        if not self._t:
            return None
        f = self.forecast(self._t[-1] + float(t_ahead_s))
        if f is None:
            return None
        return DeckPrediction(
            float(f.t_s[0]), float(f.heave_m[0]), float(f.roll_rad[0]), float(f.pitch_rad[0]),
            float(f.heave_rate_mps[0]), float(f.roll_rate_rad_s[0]), float(f.pitch_rate_rad_s[0]),
            (float(f.sigma[0, 0]), float(f.sigma[0, 1]), float(f.sigma[0, 2])),
        )

    @property
    def newest_time_s(self) -> float | None:
        """Time of the newest sample, or None."""
        return self._t[-1] if self._t else None


__all__ = ["AXES", "DeckForecast", "DeckMotionParams", "DeckMotionPredictor", "DeckPrediction"]
