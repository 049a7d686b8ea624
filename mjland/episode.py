"""One landing, stepped: the loop of paper Fig. 2 that land(), the Gymnasium env, compare and sweeps share.

Each control step (``Episode.step``, or ``observe`` then ``act`` where a policy
outside supplies ``u``):

1. the sensor measures the optic flow ``x`` (camera image or synthetic truth + noise);
2. the controller gets the measurement with its ``valid`` flag (cleared while the failsafe,
   engaged, waits for ``failsafe.release_after_s`` of valid ones) and returns the vertical
   acceleration command ``u`` (timed: ``controller_time_s``); with ``guidance`` the pad
   observation updates the deck-relative estimate here, and with ``timing``
   (``mjland.guidance.timing``, ``guidance.timing``) the touchdown's timing may replace ``u``
   by its hold above the deck (the controller still got every measurement);
3. the sensor-loss failsafe (``mjland.control.failsafe``) may override ``u``: after
   ``failsafe.hold_after_s`` of invalid measurements it stops the descent, hands back after
   ``failsafe.release_after_s`` of valid ones, and after ``failsafe.abort_after_s`` in the
   air without handing back the run ends with outcome "fault", reason
   "sensor lost";
4. the trajectory and the recorder log the step;
5. the scene's inner loop turns ``u`` (and the ventral flows, for lateral hold) into
   rotor thrusts and MuJoCo runs the physics substeps with ground effect and the deck;
   with ``guidance`` (a marked deck, ``mjland.guidance.lateral``) the sensor's pad
   observation keeps the position relative to the pad, and while it is known (and the
   failsafe does not fly) guidance's tilts replace the ventral-flow hold;
6. the end checks: touchdown, tip-over, a physics fault, a lost sensor, the time limit.

An outcome says what happened, not who flew: a touchdown is a ``touchdown`` (or a
``crash``, by its speed) whether the controller or the failsafe was flying;
``failsafe_engaged_at_touchdown`` and ``sensor_gap_at_touchdown_s`` say which.

A numerical error raised by any part (``FloatingPointError``, ``ArithmeticError``,
``RuntimeError``, ``ValueError``) ends the run as a "fault" that names it. What the
controller reports is optional (``mjland.interfaces``): the episode reads ``last``
and ``report()`` only of a controller that is a ``StepInfoSource`` / ``ReportSource``.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

from mjland.config import Config, RunConfig
from mjland.control.failsafe import Failsafe
from mjland.control.preroll import settle, settle_steps
from mjland.guidance.lateral import LateralGuidance
from mjland.guidance.timing import DeckTiming
from mjland.interfaces import (
    Controller,
    FrameDroppingSensor,
    HeightSensor,
    PadSensor,
    Recorder,
    ReportSource,
    SceneView,
    Sensor,
    StepInfoSource,
)
from mjland.results.metrics import Metrics, compute_metrics
from mjland.results.trajectory import Trajectory
from mjland.sim.vehicle import flow_for_hold
from mjland.types import FlowMeasurement, Outcome, StepRecord, record_fields

SENSOR_LOST = "sensor lost"
# Why the controller sees a valid measurement as invalid: the failsafe still flies that step.
FAILSAFE_HOLDS_BACK = "failsafe not yet handed back"
#: The errors a part may raise that end the run as a "fault" (named), not the program.
FAULTS = (FloatingPointError, ArithmeticError, RuntimeError, ValueError)
_NAN = math.nan
#: (StepRecord field, the Scene property it is read from), for the fields read from the scene.
_SCENE_FIELDS = tuple(record_fields("scene").items())


class Episode:
    """A landing's loop over its parts; ``reset()``, then ``step()`` (or ``observe``/``act``) until it ends.

    ``scene`` is a ``mjland.sim.scene.Scene``; ``recorder`` None records nothing. The
    parts are used as given: ``mjland.compose.build`` makes the shipped ones.
    """

    def __init__(
        self,
        config: Config,
        *,
        scene: SceneView,
        sensor: Sensor,
        controller: Controller,
        failsafe: Failsafe,
        recorder: Recorder | None = None,
        guidance: LateralGuidance | None = None,
        timing: DeckTiming | None = None,
    ):
        """``guidance``: a ``mjland.guidance.lateral.LateralGuidance`` (None: the ventral-flow hold alone).

        ``timing``: a ``mjland.guidance.timing.DeckTiming`` on ``guidance``'s estimate (None: none).
        """
        if timing is not None and guidance is None:
            raise ValueError("Episode: the timing needs guidance's deck-relative estimate")
        self.config = config
        self.run: RunConfig = config.run
        self.dt_s = config.scene.control_dt_s
        self.scene = scene
        self.sensor = sensor
        self.controller = controller
        self.failsafe = failsafe
        self.recorder = recorder
        self.guidance = guidance
        self.timing = timing
        self._hold = config.vehicle.lateral_hold
        # The height source of the lateral hold's held gain; None: the hold acts on the flow as measured.
        self._min_height_m = config.vehicle.lateral_hold_min_height_m
        self._height = sensor if isinstance(sensor, HeightSensor) and self._min_height_m > 0.0 else None
        self._step_info = controller if isinstance(controller, StepInfoSource) else None
        self._reporter = controller if isinstance(controller, ReportSource) else None
        self._dropper = sensor if isinstance(sensor, FrameDroppingSensor) else None
        self._pad = sensor if isinstance(sensor, PadSensor) else None
        # Allocated here, before a run folder exists: an impossible size fails first.
        self.trajectory = Trajectory(self.max_steps)
        self.measurement: FlowMeasurement | None = None
        self.outcome: Outcome | None = None
        self.fault_reason: str | None = None
        self.touchdown_speed_mps: float | None = None
        self._blind_at_end: tuple[bool, float] | None = None  # (failsafe engaged, sensor gap s)
        self.last_u_mps2 = 0.0  # the command flown at the latest step, after the failsafe

    @property
    def max_steps(self) -> int:
        """Control steps in ``run.max_time_s``, the time limit, plus the timing's longest hold when it is on.

        Waiting for a quiet deck is not the descent's time: a timed landing gets ``run.max_time_s``
        for its flight and up to ``guidance.timing_max_wait_s`` on top for the hold.
        """
        wait = self.timing.params.max_wait_s if self.timing is not None else 0.0
        return int(round((self.run.max_time_s + wait) / self.dt_s))

    @property
    def steps(self) -> int:
        """Control steps taken since ``reset``."""
        return len(self.trajectory)

    @property
    def done(self) -> bool:
        """The landing has ended (``outcome`` says how)."""
        return self.outcome is not None

    def reset(self, run: RunConfig | None = None) -> None:
        """A new landing from ``run`` (default: the config's): the start state, every part reset."""
        if run is not None:
            self.run = run
        run = self.run
        steps = settle_steps(self.config, run.settle_s)
        if steps:  # the vehicle settles its own trim before t = 0 (mjland.control.preroll)
            self.scene.reset(run.h0_m, run.v0_mps, t0_s=-steps * self.dt_s)
            self.sensor.reset()
            settle(self.scene, self.sensor, steps, self.dt_s)
            self.scene.restart(run.h0_m, run.v0_mps)
        else:
            self.scene.reset(run.h0_m, run.v0_mps)
        self.sensor.reset()
        self.controller.reset()
        self.failsafe.reset()
        if self.guidance is not None:  # the hold starts from the trim the settling hover found
            self.guidance.reset(self.scene.inner_loop.wind_tilt_rad)
        if self.timing is not None:
            self.timing.reset()
        if self.trajectory.capacity == self.max_steps:
            self.trajectory.clear()
        else:
            self.trajectory = Trajectory(self.max_steps)
        self.measurement = None
        self.outcome = self.fault_reason = self.touchdown_speed_mps = None
        self._blind_at_end = None
        self.last_u_mps2 = 0.0

    # -- stepping -------------------------------------------------------------------

    def step(self) -> bool:
        """One control step with the episode's controller; True while the landing goes on."""
        try:
            meas = self.sensor.measure(self.scene)
            self.measurement = meas
            self._control(meas)
        except FAULTS as exc:
            self._fault(exc)
        return self.outcome is None

    def observe(self) -> FlowMeasurement | None:
        """Step 1 alone: the measurement a policy acts on (None if the sensor failed: a fault)."""
        try:
            self.measurement = self.sensor.measure(self.scene)
        except FAULTS as exc:
            self._fault(exc)
            self.measurement = None
        return self.measurement

    def act(self, u: float | None = None) -> bool:
        """Steps 2-6 for the last ``observe()``; True while the landing goes on.

        ``u`` None: the controller's command (an ``ExternalCommand``'s: the one set from
        outside). A number: flown as given, with the controller not asked (and not timed).
        """
        if self.measurement is None:
            raise RuntimeError("Episode.act: call observe() first")
        try:
            if u is None:
                self._control(self.measurement)
            else:
                self._advance(self.measurement, float(u), _NAN)
        except FAULTS as exc:
            self._fault(exc)
        return self.outcome is None

    def interrupt(self) -> None:
        """End the landing now as "interrupted" (a signal or Ctrl-C)."""
        self.outcome = Outcome.INTERRUPTED

    def _fault(self, exc: BaseException) -> None:
        self.outcome, self.fault_reason = Outcome.FAULT, f"{type(exc).__name__}: {exc}"

    def _control(self, meas: FlowMeasurement) -> None:
        """Step 2, the controller's command (timed), then steps 3-6."""
        seen = meas
        if meas.valid and self.failsafe.holds_back(True):  # the failsafe will fly this step
            seen = replace(meas, valid=False, reason=FAILSAFE_HOLDS_BACK)
        t0 = time.perf_counter_ns()
        u = self.controller.step(seen)
        ctrl_s = (time.perf_counter_ns() - t0) * 1e-9
        self._advance(meas, u, ctrl_s)

    def _advance(self, meas: FlowMeasurement, u: float, ctrl_s: float) -> None:
        scene, failsafe = self.scene, self.failsafe
        guidance, timing = self.guidance, self.timing
        if guidance is not None:
            rel = guidance.observe(self._pad.pad_observation if self._pad is not None else None)
            if timing is not None:  # before the failsafe: it still overrides
                u = timing.command(len(self.trajectory) * self.dt_s, u, meas.divergence, meas.valid,
                                   height_m=float(rel.position_m[2]), heave_m=rel.heave_m,
                                   roll_rad=rel.roll_rad, pitch_rad=rel.pitch_rad, valid=rel.valid,
                                   vz_rel_mps=float(rel.velocity_mps[2]))  # fmt: skip
        u = failsafe.command(meas.valid, meas.divergence, u, scene.vertical_specific_force_mps2)
        source = self._step_info
        if source is not None and (info := source.last) is not None:
            x_predicted, adapted, solved = info.x_predicted, info.adapted, info.solved
            prediction_error, tracking_error = info.prediction_error, info.tracking_error
            solver_fault = bool(info.fault)
        else:
            x_predicted = prediction_error = _NAN
            adapted = solved = solver_fault = False
            x = meas.divergence
            tracking_error = x - self.run.x_ref if meas.valid and math.isfinite(x) else _NAN
        rec = StepRecord(
            **{name: getattr(scene, prop) for name, prop in _SCENE_FIELDS},
            x_measured=meas.divergence,
            x_predicted=x_predicted,
            u_mps2=u,
            adapted=adapted,
            solved=solved,
            measurement_valid=meas.valid,
            failsafe_engaged=failsafe.engaged,
            controller_time_s=ctrl_s,
            prediction_error=prediction_error,
            tracking_error=tracking_error,
            x_ref=self.run.x_ref,
            vehicle_pos=scene.vehicle_position.copy(),
            vehicle_quat=scene.vehicle_quat.copy(),
            deck_pos=scene.deck_position.copy(),
            deck_quat=scene.deck_quat,
            frame=self.sensor.last_frame,
            flow_points=meas.points,
            flow_vectors=meas.vectors,
            solver_fault=solver_fault,
            invalid_reason=meas.reason if not meas.valid else "",
        )
        self.trajectory.append(rec)
        recorder = self.recorder
        if recorder is not None:
            if failsafe.event is not None:
                _failsafe_event(failsafe, rec.t_s, recorder)
            if timing is not None and timing.event is not None:
                _timing_event(timing, rec.t_s, recorder)
            recorder.log_step(rec)
        # Levelled while the failsafe flies: the held ventral flows are stale too.
        ventral = (meas.ventral_x, meas.ventral_y) if self._hold and not failsafe.engaged else None
        if ventral is not None and self._height is not None:
            ventral = flow_for_hold(ventral, self._height.height_estimate_m, self._min_height_m)
        if guidance is None:
            scene.step(u, ventral)
        else:
            scene.step(u, ventral, None if failsafe.engaged else guidance.command())
        self.last_u_mps2 = u
        if scene.outcome is not None:
            self.outcome = Outcome(scene.outcome)  # (the simulator says it as a word)
            self.touchdown_speed_mps = scene.touchdown_speed_mps
            self.fault_reason = scene.fault_reason
            self._blind_at_end = (failsafe.engaged, failsafe.gap_s)
        elif failsafe.lost:
            self.outcome, self.fault_reason = Outcome.FAULT, SENSOR_LOST
        elif len(self.trajectory) >= self.trajectory.capacity:  # (its capacity is max_steps)
            self.outcome = Outcome.TIMEOUT

    # -- the finished landing ---------------------------------------------------------

    def metrics(self, wall_time_s: float, *, recording_error: str | None = None) -> Metrics:
        """The landing's metrics so far (``mjland.results.metrics``); ``recording_error``: why unrecorded."""
        run, config = self.run, self.config
        report = self._reporter.report() if self._reporter is not None else None
        return compute_metrics(
            self.trajectory.as_dict(),
            scheme=run.scheme,
            sensor=config.sensor.kind,
            seed=run.seed,
            h0_m=run.h0_m,
            v0_mps=run.v0_mps,
            x_ref=run.x_ref,
            snr_db=config.sensor.snr_db if config.sensor.kind == "synthetic" else None,
            dt_s=self.dt_s,
            outcome=self.outcome or Outcome.TIMEOUT,
            touchdown_speed_mps=self.touchdown_speed_mps,
            report=report,
            terminal_clearance_m=run.terminal_clearance_m,
            crash_speed_mps=run.crash_speed_mps,
            fault_reason=self.fault_reason,
            wall_time_s=wall_time_s,
            deck_contact=self.scene.deck_contact,
            invalid_frames=self.sensor.invalid_frames,
            # Only with the camera's imperfections on ([camera]); None otherwise.
            dropped_frames=self._dropper.dropped_frames if self._dropper is not None else None,
            failsafe=self.failsafe.stats,
            blind_at_end=self._blind_at_end,
            recording_error=recording_error,
            timing=self._timing_figures(),
        )

    def _timing_figures(self) -> tuple[str, float, str | None] | None:
        """(the timing's name, seconds held, the commit's reason) for the metrics; None without it."""
        if self.timing is None:
            return None
        return self.config.guidance.timing, self.timing.hold_s, self.timing.commit_reason


def _timing_event(timing: DeckTiming, t_s: float, recorder: Recorder) -> None:
    """One line on the recording's event log when the timing starts its hold or commits the descent."""
    if timing.event == "hold":
        recorder.log_event(t_s, f"timing: holding {timing.hold_height_m:.2f} m above the deck")
    elif timing.event == "committed":
        why = timing.last_verdict.reason if timing.last_verdict is not None else ""
        tail = f" (the rule said: {why})" if timing.commit_reason != "quiescent" and why else ""
        recorder.log_event(t_s, f"timing: descent committed ({timing.commit_reason}) after "
                                f"{timing.hold_s:.2f} s of hold{tail}")  # fmt: skip


def _failsafe_event(failsafe: Failsafe, t_s: float, recorder: Recorder) -> None:
    """One line on the recording's event log when the failsafe engages, hands back or gives up."""
    ev = failsafe.event
    if ev == "engaged":
        text = (f"failsafe engaged: no valid measurement for {failsafe.gap_s:.2f} s; "
                f"stopping the descent at up to {failsafe.decel_mps2:.1f} m/s^2")  # fmt: skip
        recorder.log_event(t_s, text, level="WARN")
    elif ev == "released":
        text = (f"failsafe released: sensor valid again for {failsafe.release_after_s:.2f} s, "
                f"after {failsafe.released_after_s:.2f} s")  # fmt: skip
        recorder.log_event(t_s, text)
    elif ev == "lost":
        text = f"{SENSOR_LOST}: no measurement trusted for {failsafe.gap_s:.2f} s; the run ends"
        recorder.log_event(t_s, text, level="ERROR")


__all__ = ["Episode", "FAULTS", "SENSOR_LOST"]
