"""The sensor-loss failsafe: a supervisor between whatever controller flies and the vehicle.

It sees only what a real vehicle has: each measurement's ``valid`` flag and flow ``x``
(1/s), the controller's command ``u`` (m/s^2 over hover) and the vertical specific force
(m/s^2, +g at hover): the accelerometer's reading turned to the world's vertical by the
vehicle's attitude estimate, so a vehicle tilted against the wind does not read its
thrust's tilt as a climb. Never the simulator's truth.

The rule, per control step:

- **Valid measurement**: pass the controller's ``u`` through. Remember ``x`` and ``u``
  and move an upper bound on the camera's height along the flow:
  ``H <- H exp(x dt)`` (x = d ln h / dt), starting from ``failsafe.max_start_height_m``
  (default the envelope's highest start, ``H0_MAX_M`` = 20 m; the run's own h0 is not
  used). Reset the velocity change ``dv``.
- **Invalid, for less than** ``hold_after_s``: the controller still flies on its held
  value (or its stored plan), but never with a command below the last one it gave on
  a valid measurement: stale data may not push the vehicle down faster.
  ``dv`` integrates the accelerometer, ``dv += (f_z - g) dt``: the vertical velocity
  change since the last valid measurement.
- **Invalid for** ``hold_after_s``: engage. The worst descent consistent with the last
  flow is ``v_w = -x H`` (x < 0: at the true height h <= H the speed is -x h <= v_w;
  before any valid measurement ``v_w = V0_MAX_MPS``). The command drives ``dv`` to
  ``v_w + CLIMB_MPS`` (cancelling the worst-case descent and climbing away at
  ``CLIMB_MPS`` at least, faster than a deck heaves at sea state 5, so a deck rising
  under a vehicle lost near it does not catch it): ``u = clip(K_V (v_w + CLIMB_MPS - dv), -a, a)``
  with the deceleration
  ``a = min(max_accel_mps2, max(A_FLOOR, SAFETY a_req, a_time))``: ``a_req`` from the
  stopping arithmetic below, ``a_time`` the one that cancels the worst case within half
  the time left before the abort (so a run that ends "sensor lost" ends climbing). The
  lateral hold gets no flow (its ventral flows are stale too) and holds its wind trim.
- **Valid again, while engaged**: a valid measurement is not yet trusted. Until
  ``release_after_s`` (0.2 s) of them have come in a row the failsafe keeps flying as if
  blind (``dv``, the height bound and the abort clock go on as above), and
  ``holds_back(valid)`` tells the loop to show the controller the step as invalid (its
  command is not flown, so it must not adapt on it). Why: a camera that drifted past the
  deck's edge sees the ground below it and the flow filter may call one frame of it valid;
  a descent handed back on that frame reads a height the vehicle is not at.
- **Then**: hand control back to the controller as it is (no reset: a controller
  that reads the measurement's ``valid`` flag skipped the invalid steps, so its state is
  from before the gap and its next pair of valid steps re-enters its adaptation window). The height bound
  carries the gap: while blind it grew by the fastest climb consistent with what is
  known, ``H += dt max(0, v_up + dv)`` with ``v_up = max(0, x) H``.
- **No trusted measurement for** ``abort_after_s`` (invalid, or valid but not yet
  released): ``lost`` is set; the loop ends the run with outcome
  "fault", fault_reason "sensor lost".

Why it is safe (stopping distance). At engagement the worst case is the true height
``h = H`` descending at ``v_w``; it has fallen at most ``d = sum (v_w - dv) dt`` since
the last valid measurement, so ``h_rem = H - d - c`` is left above the feet (``c``: the
camera's height above the feet). Stopping ``v = v_w - dv`` at ``a`` takes ``v^2 / (2 a)``,
so ``a_req = v^2 / (2 h_rem)``. A lower true height h < H means a proportionally lower
speed (v = -x h) and a lower a_req (for h >> c), so H is the worst case, and for
h of a few c the speed left is a few tenths of a m/s at most (-x c <= 0.1 m/s at
x = -1, c = 0.1 m). For the envelope's worst start, a descent at x = -1 from 20 m:
``v_w = 20 m/s``; 0.2 s of detection delay eat at most 4 m, so
``a_req = 400 / (2 (20 - 4 - 0.1)) = 12.6 m/s^2 <= 15`` (the cap); at x = -0.6:
``v_w = 12 m/s``, ``a_req = 144 / (2 x 17.5) = 4.1``, with ``SAFETY = 2`` the vehicle
brakes at 8.2 m/s^2 and its feet stop 8.7 m above the deck (higher in fact: a descent at
constant x already decelerates at x^2 h, which the floor on the command keeps).
``SAFETY`` covers the deck rising toward the vehicle (heave acceleration <= 0.5 m/s^2
for the default deck), ground effect and the velocity hold's tail (``a / K_V^2`` <=
0.15 m). The descent speed never grows while engaged. tests/control/test_failsafe.py flies this
arithmetic over the envelope on a 1-D plant.

What it cannot know: the deck's motion. A deck heaving up faster than ``CLIMB_MPS`` could
still meet a vehicle lost just above it; the sea states modelled heave at 0.6 m/s at most
(the paper's deck: 0.5 m/s). And the price
of not knowing h: after stopping, the vehicle climbs at up to ``-x (H - h)``, the descent
speed times ``H / h - 1`` (2.4 m/s after a loss at 0.8 m in a descent started at 2 m,
with H from 20 m); ``failsafe.max_start_height_m`` tightens H where the start height is
known.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mjland.config import H0_MAX_M, V0_MAX_MPS, FailsafeConfig

K_V = 10.0  # 1/s: velocity hold on the accelerometer's dv (k dt = 0.1 at 100 Hz: well damped)
A_FLOOR = 2.0  # m/s^2: the gentlest stop, when the worst case asks for less
SAFETY = 2.0  # times the worst case's required deceleration
CLIMB_MPS = 0.8  # m/s: the least climb while blind, above sea state 5's fastest heave (0.6 m/s)


@dataclass
class FailsafeStats:
    """Counters of one run."""

    engagements: int = 0
    engaged_steps: int = 0
    invalid_steps: int = 0
    longest_gap_steps: int = 0


class Failsafe:
    """Overrides the controller's command after a run of invalid measurements (module docstring)."""

    def __init__(
        self,
        config: FailsafeConfig,
        *,
        dt_s: float,
        gravity_mps2: float,
        clearance_m: float,
        h0_max_m: float = H0_MAX_M,
        v0_max_mps: float = V0_MAX_MPS,
    ):
        for name, v in (("dt_s", dt_s), ("gravity_mps2", gravity_mps2), ("h0_max_m", h0_max_m)):
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"Failsafe.{name}: must be a finite number > 0, got {v!r}")
        if not (math.isfinite(clearance_m) and 0 <= clearance_m < h0_max_m):
            raise ValueError(f"Failsafe.clearance_m: must be in [0, h0_max_m), got {clearance_m!r}")
        self.config = config
        self.dt_s = float(dt_s)
        self.g = float(gravity_mps2)
        self.clearance_m = float(clearance_m)
        self.h0_max_m = float(h0_max_m)
        self.v0_max_mps = float(v0_max_mps)
        self._hold_steps = math.ceil(config.hold_after_s / self.dt_s - 1e-9)
        self._release_steps = max(math.ceil(config.release_after_s / self.dt_s - 1e-9), 1)
        self._abort_steps = max(math.ceil(config.abort_after_s / self.dt_s - 1e-9), 1)
        self.reset()

    def reset(self) -> None:
        """A new run: nothing measured yet, height below the envelope's top."""
        self.stats = FailsafeStats()
        self.engaged = False
        self.lost = False
        self.event: str | None = None  # "engaged", "released" or "lost" at the step it happened
        self.released_after_s = 0.0  # length of the gap the last release ended
        self.height_bound_m = self.h0_max_m
        self._x_last: float | None = None
        self._u_valid = 0.0
        self._gap = 0  # consecutive steps without a measurement the failsafe trusts
        self._blind = 0  # consecutive invalid measurements (the sensor's own gap)
        self._streak = 0  # consecutive valid measurements while engaged
        self._dv = 0.0  # vertical velocity change since the last valid measurement (m/s, + up)
        self._fallen = 0.0  # worst-case height lost since then (m)
        self._h_last = self.h0_max_m
        self._v_down = self.v0_max_mps  # worst-case descent speed then
        self._v_up = self.v0_max_mps  # worst-case climb speed then
        self._target = 0.0
        self._accel = self.config.max_accel_mps2

    @property
    def gap_s(self) -> float:
        """How long since the last measurement the failsafe trusted (s; 0 while flying on them)."""
        return self._gap * self.dt_s

    @property
    def release_after_s(self) -> float:
        """How long the measurements must stay valid, in a row, before control is handed back (s)."""
        return self._release_steps * self.dt_s

    @property
    def decel_mps2(self) -> float:
        """The deceleration of the current (or last) engagement."""
        return self._accel

    def holds_back(self, valid: bool) -> bool:
        """Whether this step's measurement is kept from the controller (engaged, not yet released).

        Ask before ``command`` at the same step: the controller should see the step as
        invalid, since the failsafe, not its command, will fly it.
        """
        return self.engaged and not (valid and self._streak + 1 >= self._release_steps)

    def command(self, valid: bool, x: float, u: float, accel_z_mps2: float) -> float:
        """The command to fly this step, given the controller's ``u`` (rule in the module docstring).

        ``accel_z_mps2``: the vertical specific force (world z, +g at hover) from the IMU.
        """
        self.event = None
        dt = self.dt_s
        valid = bool(valid) and math.isfinite(x)
        if not valid:
            st = self.stats
            st.invalid_steps += 1
            self._streak = 0
            self._blind += 1
            st.longest_gap_steps = max(st.longest_gap_steps, self._blind)
            return self._blind_step(u, accel_z_mps2)
        self._blind = 0
        if self.engaged and self.config.enabled:
            self._streak += 1
            if self._streak < self._release_steps:
                return self._blind_step(u, accel_z_mps2)
        self._streak = 0
        if self.engaged:
            self.engaged = False
            self.event = "released"
            self.released_after_s = self.gap_s
        self._gap = 0
        # The speed now is x times the height now; the bound then moves on to the next step.
        self._x_last = x
        self._h_last = self.height_bound_m
        self._v_down = max(0.0, -x) * self.height_bound_m
        self._v_up = max(0.0, x) * self.height_bound_m
        self.height_bound_m = max(self.height_bound_m * math.exp(x * dt), self.clearance_m)
        self._dv = 0.0
        self._fallen = 0.0
        self._u_valid = u
        return u

    def _blind_step(self, u: float, accel_z_mps2: float) -> float:
        """A step flown without a trusted measurement: invalid, or valid but not yet released."""
        dt = self.dt_s
        self._gap += 1
        # f_z is the specific force over the period just flown: dv now covers up to this instant.
        self._dv += (accel_z_mps2 - self.g) * dt
        self._fallen += (self._v_down - self._dv) * dt
        self.height_bound_m += dt * max(0.0, self._v_up + self._dv)
        if not self.config.enabled:
            return u
        if self._gap >= self._abort_steps and not self.lost:
            self.lost = True
            self.event = "lost"
        if not self.engaged and self._gap < self._hold_steps:
            return max(u, self._u_valid)
        if not self.engaged:
            self._engage()
        self.stats.engaged_steps += 1
        a = self._accel
        return min(max(K_V * (self._target - self._dv), -a), a)

    def _engage(self) -> None:
        self.engaged = True
        self.stats.engagements += 1
        if self.event is None:
            self.event = "engaged"
        self._target = self._v_down + CLIMB_MPS
        v = self._v_down - self._dv
        h_rem = self._h_last - self._fallen - self.clearance_m
        cap = self.config.max_accel_mps2
        if self._x_last is None:  # no flow yet: any height, any start speed; brake hard
            self._accel = cap
            return
        if v <= 0.0:
            a_req = 0.0
        elif h_rem <= 0.0:
            a_req = math.inf
        else:
            a_req = v * v / (2.0 * h_rem)
        # Also fast enough to have stopped within half the time left before the abort.
        a_time = max(v, 0.0) / (0.5 * max(self._abort_steps - self._gap, 1) * self.dt_s)
        self._accel = min(cap, max(A_FLOOR, SAFETY * a_req, a_time))


def make_failsafe(config, scene) -> Failsafe:
    """The failsafe ``config.failsafe`` describes, for ``scene``'s vehicle (gravity, camera above feet)."""
    return Failsafe(
        config.failsafe,
        dt_s=config.scene.control_dt_s,
        gravity_mps2=scene.vehicle_params.gravity_mps2,
        clearance_m=scene.camera_above_feet_m,
        h0_max_m=config.failsafe.max_start_height_m,
    )


__all__ = ["Failsafe", "FailsafeStats", "make_failsafe", "A_FLOOR", "CLIMB_MPS", "K_V", "SAFETY"]
