"""Optic flow x = hdot/h from the camera's log-height ratios and the accelerometer: an EKF; pure numpy.

Process model, the paper's eq. (1) written with the measured acceleration:
``xdot = -x^2 + rho (a_z - a_p)``, ``rho = 1/h = exp(s)``, ``sdot = -x``, where
``a_z`` is the vehicle's world-vertical acceleration (accelerometer rotated by the
attitude estimate, minus g: ground effect and every thrust change are in it) and
the deck's acceleration ``a_p`` is a random-walk state. State
``[x, s, a_p, c_1 .. c_k]``: each ``c_i`` is a clone of ``s`` taken at the frame a
log-height reference starts (stochastic cloning): a keyframe, or a chained track
of keyframes. A frame's plane-induced homography measures ``ln(h / h_ref) = c_i - s``,
an exact function of the state, and the reference's uncertainty is carried, not
forgotten; a new reference (a lost track) is a new clone, never a jump in ``s``.

``s`` (the absolute log inverse height) is observable only while the vehicle
accelerates relative to the deck; elsewhere the filter keeps its prior (a wide
initial spread about ``h0_guess_m``), and ``s`` is clipped to ``[h_min_m, h_max_m]``.
x itself is observed by the log-height track whatever ``s`` is.

Consistency: the frames' innovations, normalised by their predicted spread, are what a
consistent filter makes white with unit variance. Over the last ``consistency_window``
frames (gated out or not) the filter checks their mean square (capped per frame at the
gate, so one outlier does not decide) and their mean; either too large means the
camera and the accelerometer-driven prediction disagree for longer than a gust or a bad
frame would: ``consistent`` turns False (with ``inconsistency``, why) until both fall back
under half their limits. It only marks the estimate; nothing in the filter's arithmetic
depends on it. ``mjland.estimation.modes.InertialFlow`` reports a marked estimate invalid
(``sensor.vision.consistency_gate``), so the failsafe acts on it.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

X, S, AP = 0, 1, 2
BASE = 3


@dataclass(frozen=True)
class FlowFilterParams:
    """Noise densities, priors and bounds of the flow filter (SI units; docs/tuning.md)."""

    accel_noise_mps2: float = 0.005  # white accelerometer/attitude error, per sqrt(Hz)
    flow_process_noise: float = 0.005  # unmodelled xdot (1/s^2 per sqrt(Hz))
    deck_jerk_mps3: float = 0.3  # random walk of the deck acceleration, per sqrt(Hz)
    log_ratio_noise: float = 1e-3  # homography ln(h / h_key) per frame (errors are correlated)
    min_keyframe_age: int = 5  # frames: a younger keyframe's ratio is biased (sub-pixel LK) ...
    young_noise_factor: float = 3.0  # ... so its noise is this many times larger
    x0_sigma: float = 1.0
    h0_guess_m: float = 3.0
    s0_sigma: float = 1.5  # ln-height prior spread: a factor 4.5
    deck_accel0_sigma_mps2: float = 0.3
    h_min_m: float = 0.03
    h_max_m: float = 100.0
    gate_sigma: float = 6.0  # innovations beyond this many sigmas are rejected ...
    reclone_after: int = 5  # ... until this many in a row: then the keyframe's clone restarts
    # ... and when this many frames in a row disagree, the flow itself is released: its spread
    # back to x0_sigma, so the camera can pull a state the prediction carried away (0: never).
    release_after: int = 0
    x_max: float = 5.0  # |x| bound (1/s): 5 m/s at 1 m
    consistency_window: int = 20  # frames the consistency check looks back over
    consistency_nis_max: float = 9.0  # mean normalised innovation squared: a sustained 3 sigma
    consistency_bias_max: float = 6.0  # |mean normalised innovation| x sqrt(window): a one-sided drift

    def __post_init__(self):
        for name in ("accel_noise_mps2", "flow_process_noise", "deck_jerk_mps3", "log_ratio_noise",
                     "young_noise_factor", "x0_sigma", "h0_guess_m", "s0_sigma", "deck_accel0_sigma_mps2",
                     "h_min_m", "h_max_m", "gate_sigma", "x_max", "consistency_nis_max",
                     "consistency_bias_max"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"FlowFilterParams.{name}: must be finite and >= 0, got {v!r}")
        if self.log_ratio_noise <= 0 or self.h0_guess_m <= 0 or self.h_min_m <= 0:
            raise ValueError("FlowFilterParams: log_ratio_noise, h0_guess_m and h_min_m must be > 0")
        if not self.h_min_m < self.h0_guess_m < self.h_max_m:
            raise ValueError("FlowFilterParams: need h_min_m < h0_guess_m < h_max_m")
        if self.min_keyframe_age < 1 or self.reclone_after < 1 or self.consistency_window < 2:
            raise ValueError("FlowFilterParams: min_keyframe_age and reclone_after must be >= 1, "
                             "consistency_window >= 2")
        if self.release_after and self.release_after < self.reclone_after:
            raise ValueError("FlowFilterParams: release_after must be 0 (never) or >= reclone_after")


class FlowFilter:
    """EKF on [x, ln(1/h), a_p] plus keyframe clones; ``predict`` per IMU sample, ``update`` per frame."""

    def __init__(self, params: FlowFilterParams | None = None):
        self.params = params or FlowFilterParams()
        p = self.params
        self._s_lo, self._s_hi = -math.log(p.h_max_m), -math.log(p.h_min_m)
        self.reset()

    def reset(self) -> None:
        """Back to the prior: x = 0, h = h0_guess, a_p = 0, no keyframes."""
        p = self.params
        self.state = np.array([0.0, -math.log(p.h0_guess_m), 0.0])
        self.cov = np.diag([p.x0_sigma**2, p.s0_sigma**2, p.deck_accel0_sigma_mps2**2])
        self._clones: list[int] = []  # keyframe serials, in state order after BASE
        self._misses: dict[int, int] = {}  # consecutive gated-out innovations per keyframe
        self._gated_run = 0  # consecutive gated-out innovations, any keyframe
        self.rejected = 0
        self.released = 0  # times the flow was released (a run of release_after gated frames)
        self._normalised: deque[float] = deque(maxlen=self.params.consistency_window)
        self.consistent = True
        self.inconsistency = ""

    @property
    def x(self) -> float:
        """Estimated optic flow hdot/h (1/s)."""
        return float(self.state[X])

    @property
    def height_m(self) -> float:
        """Estimated height above the deck (m); weakly observable (module docstring)."""
        return math.exp(-self.state[S])

    @property
    def deck_acceleration_mps2(self) -> float:
        """Estimated vertical deck acceleration (m/s^2)."""
        return float(self.state[AP])

    @property
    def x_sigma(self) -> float:
        """Standard deviation of the x estimate (1/s)."""
        return math.sqrt(max(self.cov[X, X], 0.0))

    def predict(self, accel_z_mps2: float, dt_s: float) -> None:
        """Advance by ``dt_s`` with the vehicle's vertical acceleration held over the interval."""
        p = self.params
        if dt_s <= 0:
            return
        x, s, ap = self.state[X], self.state[S], self.state[AP]
        a = float(accel_z_mps2) - ap
        rho = math.exp(s)
        lo, hi, xm = self._s_lo, self._s_hi, p.x_max

        def f(x_, s_):
            return -x_ * x_ + math.exp(min(max(s_, lo), hi)) * a, -x_

        # Midpoint rule for the mean (x varies by ~1e-3 over a 10 ms step).
        k1x, k1s = f(x, s)
        k2x, k2s = f(x + 0.5 * dt_s * k1x, s + 0.5 * dt_s * k1s)
        # Bounded: without measurements xdot = -x^2 + ... runs away in finite time.
        self.state[X] = min(max(x + dt_s * k2x, -xm), xm)
        self.state[S] = min(max(s + dt_s * k2s, lo), hi)
        n = len(self.state)
        F = np.eye(n)
        F[X, X] += -2.0 * x * dt_s
        F[X, S] = rho * a * dt_s
        F[X, AP] = -rho * dt_s
        F[S, X] = -dt_s
        P = self.cov
        P = F @ P @ F.T
        P[X, X] += ((rho * p.accel_noise_mps2) ** 2 + p.flow_process_noise**2) * dt_s
        P[AP, AP] += p.deck_jerk_mps3**2 * dt_s
        self.cov = P

    def keep_keyframes(self, serials) -> None:
        """Drop the clones of keyframes not in ``serials`` (marginalised out)."""
        alive = set(serials)
        drop = [BASE + i for i, k in enumerate(self._clones) if k not in alive]
        if drop:
            keep = [i for i in range(len(self.state)) if i not in drop]
            self.state = self.state[keep]
            self.cov = self.cov[np.ix_(keep, keep)]
            self._clones = [k for k in self._clones if k in alive]
            self._misses = {k: v for k, v in self._misses.items() if k in alive}

    def add_keyframe(self, serial: int) -> None:
        """Clone ``s`` now: keyframe ``serial``'s frame is this instant."""
        if serial in self._clones:
            return
        n = len(self.state)
        st = np.empty(n + 1)
        st[:n] = self.state
        st[n] = self.state[S]
        P = np.empty((n + 1, n + 1))
        P[:n, :n] = self.cov
        P[n, :n] = self.cov[S, :]
        P[:n, n] = self.cov[:, S]
        P[n, n] = self.cov[S, S]
        self.state, self.cov = st, P
        self._clones.append(serial)

    def _check_consistency(self, nu: float) -> None:
        """Add one normalised innovation; set ``consistent`` from the window (module docstring)."""
        p = self.params
        w = self._normalised
        w.append(nu)
        if len(w) < p.consistency_window:
            return
        cap = p.gate_sigma**2
        nis = sum(min(v * v, cap) for v in w) / len(w)
        bias = abs(sum(max(min(v, p.gate_sigma), -p.gate_sigma) for v in w)) / math.sqrt(len(w))
        if self.consistent:
            if nis > p.consistency_nis_max:
                self.consistent = False
                self.inconsistency = f"innovations {math.sqrt(nis):.1f} sigma rms over {len(w)} frames"
            elif bias > p.consistency_bias_max:
                self.consistent = False
                self.inconsistency = f"innovations one-sided ({bias:.1f} sigma) over {len(w)} frames"
        elif nis < 0.5 * p.consistency_nis_max and bias < 0.5 * p.consistency_bias_max:
            self.consistent = True
            self.inconsistency = ""

    def update(self, serial: int, log_ratio: float, sigma: float | None = None) -> bool:
        """Fuse ``ln(h / h_key)`` of keyframe ``serial``; False when gated out or unknown keyframe."""
        if serial not in self._clones:
            return False
        p = self.params
        c = BASE + self._clones.index(serial)
        r = (p.log_ratio_noise if sigma is None else sigma) ** 2
        P = self.cov
        innov = float(log_ratio) - (self.state[c] - self.state[S])
        # H = e_c - e_s.
        Ph = P[:, c] - P[:, S]
        var = Ph[c] - Ph[S] + r
        self._check_consistency(innov / math.sqrt(var))
        if innov * innov > p.gate_sigma**2 * var:
            self.rejected += 1
            self._gated_run += 1
            if p.release_after and self._gated_run >= p.release_after:
                # Recloning did not make the frames fit: the flow estimate, not the anchor, is
                # wrong and too sure of itself. Forget what it knows of x; the clones stay.
                self._gated_run = 0
                self.released += 1
                self.cov[X, :] = 0.0
                self.cov[:, X] = 0.0
                self.cov[X, X] = p.x0_sigma**2
            self._misses[serial] = self._misses.get(serial, 0) + 1
            if self._misses[serial] >= p.reclone_after:
                # This keyframe disagrees with the state for good (a bad anchor, or the
                # state drifted in a gap): restart its clone so that it fits now.
                self._misses[serial] = 0
                self.cov[c, :] = self.cov[S, :]
                self.cov[:, c] = self.cov[:, S]
                self.cov[c, c] = self.cov[S, S] + r
                self.state[c] = self.state[S] + float(log_ratio)
            return False
        self._misses[serial] = 0
        self._gated_run = 0
        k = Ph / var
        self.state = self.state + k * innov
        self.state[S] = min(max(self.state[S], self._s_lo), self._s_hi)
        # Joseph form keeps P symmetric positive definite.
        n = len(self.state)
        IKH = np.eye(n)
        IKH[:, c] -= k
        IKH[:, S] += k
        self.cov = IKH @ P @ IKH.T + r * np.outer(k, k)
        return True
