"""A touchdown timed to the deck: hold above it, commit the descent when it is predicted quiet; pure numpy.

A layer above the vertical controller (ETAC keeps its law on the divergence ``x = hdot/h``
exactly as the paper has it, and keeps receiving every measurement): each control step
``DeckTiming.command`` is given the controller's command ``u``, the measured divergence,
and the deck-relative estimate (the relative filter's height above the deck and the deck's
heave, roll and pitch, with its ``valid`` flag), and returns the command to fly. It never
reads the simulator: only what it is given.

States, in order (never back):

- ``APPROACH``: ``u`` passes through. The deck's estimated motion feeds a
  ``DeckMotionPredictor`` (every ``sample_every_s``, while the estimate is valid; a gap
  longer than the predictor's ``max_gap_s`` starts its history afresh). When the estimate
  is valid and the height above the deck is at most ``hold_height_m``: ``HOLD``.
- ``HOLD``: the vertical command is replaced by the divergence hold, a PID on the height
  change the divergence itself integrates: with ``h_hold`` the estimated height above the
  deck when the hold began and ``L = int x dt`` (``x = d ln h / dt``), the height is
  ``h = h_hold e^L``, the relative vertical speed ``v = x h``, and

      u = u_0 + I - 3 w v - 3 w^2 (h - h_hold),    dI/dt = -w^3 (h - h_hold)

  (clipped to ``hold_u_max_mps2``): on ``hdot = v``, ``vdot = u + b`` (``b`` an unknown
  steady acceleration: the wind's, the thrust model's error) the closed loop's poles are a
  triple ``-w``, so ``x -> 0`` and ``h -> h_hold`` whatever ``b``. ``u_0`` is the
  controller's command averaged over the approach (time constant ``trim_time_s``): the
  steady command it had learned, so the integral starts near ``-b``. The height comes from
  the divergence, not the relative filter: the filter's height drifts by tens of
  centimetres within a second once the pad leaves the view. ``x`` is the measured divergence
  when valid, else the filter's relative vertical velocity over the height.
  Every ``check_every_s`` the quiescence rule (``mjland.guidance.quiescence``) is asked
  about the remaining descent, ``T = ln(h_end / h) / x_ref`` (the controller's own
  exponential descent ``h(t) = h e^{x_ref t}`` from the height now to the touchdown height
  ``h_end``); ``ok``: commit, reason "quiescent". After ``max_wait_s`` of holding: commit
  anyway, reason "timeout". A deck estimate invalid for ``lost_after_s`` in a row (the pad
  out of view; by default the predictor's own ``max_gap_s``, past which its history is
  broken anyway): commit, reason "lost" (nothing can be timed to a deck not seen; the hold
  flies on the measured divergence until then).
- ``COMMITTED``: ``u`` passes through untouched to the touchdown.

A deck estimate that is never valid (no pad pose fused) never starts the hold: the layer
passes the controller's command through for the whole landing.

Ship landing practice (docs/guidance.md, "The timing layer"): the aircraft waits in a
hover alongside or over the deck and the Landing Period Designator signals the start of a
quiescent period long enough for the descent (Ferrier et al.; Sherman 2007); CAP 437 names
what the limits bound (heave rate, roll, pitch).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from mjland.guidance.deck_motion import DeckMotionParams, DeckMotionPredictor
from mjland.guidance.quiescence import QuiescenceLimits, Verdict, commit_ok_forecast

APPROACH, HOLD, COMMITTED = "approach", "hold", "committed"
#: The reasons a descent is committed.
COMMIT_REASONS = ("quiescent", "timeout", "lost")


def _landing_predictor() -> DeckMotionParams:
    # A landing has tens of seconds, not minutes: 4 s of memory (half a wave period, two lags per
    # grid step of the 0.2 s grid) and 30 s of history, which holds 2 x (order + 1) equations
    # for every horizon up to 9 s (a descent from 1.5 m at x_ref = -0.3 takes 7.7 s).
    return DeckMotionParams(order=20, min_history_s=30.0, horizon_s=9.0)


@dataclass(frozen=True)
class TimingParams:
    """The hold's height, wait, loop and the descent it times (m, s, rad/s, m/s^2, 1/s, m)."""

    hold_height_m: float = 1.5  # a few vehicle sizes above the deck: above its heave, the pad in view
    max_wait_s: float = 30.0  # a deck never quiet: land anyway, within the run's time
    hold_omega_rad_s: float = 1.0  # the hold's triple pole: settles in seconds, far below the rotors' lag
    trim_time_s: float = 1.0  # the approach's command averaged over this long seeds the hold's trim
    hold_u_max_mps2: float = 4.0  # the hold's command limit, either way
    x_ref: float = -0.3  # the controller's divergence reference: the descent's rate
    touchdown_height_m: float = 0.15  # the camera's height above the deck at the descent's end
    sample_every_s: float = 0.1  # the predictor's sample rate (its grid is 0.2 s)
    check_every_s: float = 0.5  # how often the rule is asked while holding
    lost_after_s: float = 2.0  # an estimate invalid this long: the deck is lost (the predictor's max gap)
    limits: QuiescenceLimits = field(default_factory=QuiescenceLimits)
    predictor: DeckMotionParams = field(default_factory=_landing_predictor)

    def __post_init__(self):
        names = ("hold_height_m", "max_wait_s", "hold_omega_rad_s", "trim_time_s", "hold_u_max_mps2",
                 "touchdown_height_m", "sample_every_s", "check_every_s", "lost_after_s")  # fmt: skip
        for name in names:
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"TimingParams.{name}: must be a number > 0, got {v!r}")
        if not (math.isfinite(self.x_ref) and self.x_ref < 0):
            raise ValueError(f"TimingParams.x_ref: must be < 0 (descent), got {self.x_ref!r}")
        if self.touchdown_height_m >= self.hold_height_m:
            raise ValueError("TimingParams: touchdown_height_m must be below hold_height_m")


def descent_time_s(height_m: float, params: TimingParams) -> float:
    """The controller's descent from ``height_m`` to the touchdown height at ``x_ref`` (s; >= one check)."""
    h = max(float(height_m), params.touchdown_height_m)
    return max(math.log(params.touchdown_height_m / h) / params.x_ref, params.check_every_s)


class DivergenceHold:
    """The hold law of the module docstring: ``step(x, dt)`` -> ``u`` (m/s^2), the height ``h_hold e^L``."""

    def __init__(self, hold_height_m: float, trim_mps2: float, params: TimingParams):
        self.hold_height_m = float(hold_height_m)
        self.params = params
        self.log_change = 0.0  # L = int x dt
        self.integral = float(trim_mps2)  # u_0 + I

    @property
    def height_m(self) -> float:
        """The height above the deck by the divergence's integral (m)."""
        return self.hold_height_m * math.exp(self.log_change)

    def step(self, x: float, dt_s: float) -> float:
        """The command for the divergence ``x`` (1/s) measured now; then integrates over ``dt_s``."""
        p = self.params
        w = p.hold_omega_rad_s
        h = self.height_m
        e = h - self.hold_height_m
        u = self.integral - 3.0 * w * x * h - 3.0 * w * w * e
        lim = p.hold_u_max_mps2
        if -lim < u < lim:  # no wind-up against the limit
            self.integral -= w**3 * e * dt_s
        self.log_change += x * dt_s
        return min(max(u, -lim), lim)


class DeckTiming:
    """``command(t, u, x, x_valid, ...)`` each control step -> the command to fly (module docstring)."""

    def __init__(self, params: TimingParams | None = None, dt_s: float = 0.01):
        """``dt_s``: the control period, the step ``command`` is called at."""
        p = self.params = params or TimingParams()
        self.dt_s = float(dt_s)
        # The forecast must reach the end of a descent from the hold height (a slow x_ref: a long
        # one, whose fit then needs a longer history).
        pred = p.predictor
        need = float(math.ceil(descent_time_s(p.hold_height_m, p) + 1.0))
        if pred.horizon_s < need:
            steps = int(math.ceil(need / pred.step_s)) + 1
            history = pred.step_s * (2 * (pred.order + 1) + pred.order + steps)
            pred = replace(pred, horizon_s=need, min_history_s=max(pred.min_history_s, history),
                           window_s=max(pred.window_s, history))  # fmt: skip
        self.predictor = DeckMotionPredictor(pred)
        self.reset()

    def reset(self) -> None:
        """A new landing: APPROACH, no history."""
        self.predictor.reset()
        self.state = APPROACH
        self.commit_reason: str | None = None
        self.hold_started_s: float | None = None
        self.committed_s: float | None = None
        self.last_verdict: Verdict | None = None
        self.law: DivergenceHold | None = None
        self._trim: float | None = None  # the controller's command averaged over the approach
        self.event: str | None = None  # this step's change of state ("hold", "committed"), else None
        self._last_sample_s = -math.inf
        self._last_valid_s: float | None = None
        self._next_check_s = -math.inf
        self._now = 0.0

    @property
    def hold_height_m(self) -> float | None:
        """The height held above the deck (m): the estimate's when the hold began; None before."""
        return self.law.hold_height_m if self.law is not None else None

    @property
    def hold_s(self) -> float:
        """Time spent holding (s): until the commit, or until now while holding."""
        if self.hold_started_s is None:
            return 0.0
        end = self.committed_s if self.committed_s is not None else self._now
        return max(0.0, end - self.hold_started_s)

    def command(self, t_s: float, u: float, x: float, x_valid: bool, *, height_m: float, heave_m: float,
                roll_rad: float, pitch_rad: float, valid: bool, vz_rel_mps: float = math.nan) -> float:
        """The command to fly at ``t_s`` given the controller's ``u`` (m/s^2) and the deck-relative estimate.

        ``x``: the measured divergence (1/s), ``x_valid`` its flag; ``height_m``: the camera's
        height above the deck; ``heave_m``, ``roll_rad``, ``pitch_rad``: the deck's estimated
        motion; ``valid``: the estimate is known; ``vz_rel_mps``: the estimated vertical velocity
        relative to the deck (used for ``x`` when the measurement is invalid).
        """
        p = self.params
        self._now = t_s = float(t_s)
        self.event = None
        ok = bool(valid) and math.isfinite(height_m)
        if ok:
            gap = self._last_valid_s is not None and t_s - self._last_valid_s > p.predictor.max_gap_s
            if gap:  # the predictor's history would hold the hole: start it afresh
                self.predictor.reset()
                self._last_sample_s = -math.inf
            self._last_valid_s = t_s
            if t_s - self._last_sample_s >= p.sample_every_s - 1e-9:
                self.predictor.add(t_s, heave_m, roll_rad, pitch_rad)
                self._last_sample_s = t_s
        if self.state == APPROACH:
            if math.isfinite(u):
                a = min(1.0, self.dt_s / p.trim_time_s)
                self._trim = float(u) if self._trim is None else self._trim + a * (float(u) - self._trim)
            if ok and height_m <= p.hold_height_m:
                self.state, self.event = HOLD, HOLD
                self.hold_started_s = t_s
                self.law = DivergenceHold(float(height_m), self._trim or 0.0, p)
                self._next_check_s = t_s
            else:
                return u
        if self.state == COMMITTED:
            return u
        # HOLD: commit, or hold this step.
        assert self.hold_started_s is not None and self.law is not None
        reason = None
        if not ok and self._last_valid_s is not None and t_s - self._last_valid_s >= p.lost_after_s - 1e-9:
            reason = "lost"
        elif t_s - self.hold_started_s >= p.max_wait_s - 1e-9:
            reason = "timeout"
        elif ok and t_s >= self._next_check_s - 1e-9:
            self._next_check_s = t_s + p.check_every_s
            v = commit_ok_forecast(self.predictor.forecast, t_s, descent_time_s(height_m, p), p.limits)
            self.last_verdict = v
            if v.ok:
                reason = "quiescent"
        if reason is not None:
            self.state, self.event = COMMITTED, COMMITTED
            self.commit_reason, self.committed_s = reason, t_s
            return u
        if x_valid and math.isfinite(x):
            xr = float(x)
        elif math.isfinite(vz_rel_mps):
            xr = float(vz_rel_mps) / self.law.height_m
        else:
            xr = 0.0
        return self.law.step(xr, self.dt_s)


__all__ = ["APPROACH", "COMMITTED", "COMMIT_REASONS", "DeckTiming", "DivergenceHold", "HOLD", "TimingParams",
           "descent_time_s"]
