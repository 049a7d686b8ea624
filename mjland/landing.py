"""``land()``: assemble one landing's parts, fly its ``Episode``, write its run folder.

The loop itself (sensor -> controller -> failsafe -> vehicle -> physics -> recorder ->
end checks) is ``mjland.episode.Episode``; the parts come from ``mjland.compose.build``
(the shipped ones, or a user's scene, sensor, controller, flow estimator or recorder:
``mjland.interfaces``). Here: every check before any file is written, Ctrl-C and SIGTERM
as a clean end, and the run folder.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tqdm import tqdm

from mjland.compose import build, load_model
from mjland.config import Config, dump_toml
from mjland.episode import SENSOR_LOST
from mjland.interfaces import Controller, FlowEstimator, Recorder, Sensor
from mjland.process.interrupts import StopRequest, stop_requests
from mjland.results.metrics import Metrics
from mjland.results.rundir import (
    CONFIG,
    METRICS,
    RECORDING,
    TRAJECTORY,
    RunFolder,
    write_atomic,
    write_json_atomic,
)


@dataclass
class Result:
    """A finished landing: its metrics (``to_dict()``: metrics.json), the per-step log, where files went."""

    metrics: Metrics
    trajectory: dict = field(repr=False)
    out_dir: Path | None = None
    interrupted_by: str | None = None  # "SIGINT" or "SIGTERM" when a signal ended the run


def _progress(enabled: bool | None, total_s: float):
    # disable=None: tqdm shows the bar on a terminal and stays quiet otherwise.
    return tqdm(
        total=round(total_s, 2),
        unit="sim s",
        disable=None if enabled is None else not enabled,
        bar_format="{l_bar}{bar}| {n:.1f}/{total:.0f} sim s [{elapsed}<{remaining}]",
        leave=False,
    )


def land(
    config: Config | None = None,
    *,
    scene: Any = None,
    sensor: Sensor | None = None,
    controller: Controller | None = None,
    estimator: FlowEstimator | None = None,
    recorder: Recorder | None = None,
    out_dir: str | Path | None = None,
    record: bool = True,
    progress: bool | None = False,
    force: bool = False,
) -> Result:
    """Fly one landing with ``config``; write the run folder when ``out_dir`` is given.

    ``controller`` flies instead of the scheme ``config.run.scheme`` names, ``estimator``
    measures the flow from the camera's frames instead of the shipped estimator
    (``sensor.kind = "vision"``), ``recorder`` logs instead of the run folder's Rerun
    recording (``mjland.interfaces``: what each must offer; ``mjland.check_controller``
    says what one lacks). Their ``reset`` is called before the first step. ``scene`` and
    ``sensor`` replace the world and the sensor the config would build (a vision sensor
    renders the scene it was built on: pass that scene with it); they are the caller's
    to close, the parts built here are closed here (``mjland.compose.build``).

    Every check (the output path, the model file, the scene, the initial state, the
    sensor and its renderer, the controller) runs before the run folder is made. A
    folder that already holds a run is refused unless ``force``, which removes that
    run's files first. The folder gets ``config.toml`` first, then the recording,
    ``trajectory.npz`` and ``metrics.json`` last (each atomically), so a folder with
    metrics.json is complete. With a run folder, Ctrl-C or SIGTERM ends the run at the
    next step with ``outcome = "interrupted"`` and still writes everything; on any
    other failure the folder keeps a finished recording (with its config) or nothing.
    """
    config = config or Config()
    folder = RunFolder(out_dir, force=force) if out_dir is not None else None
    if folder is not None:
        folder.check()  # an unwritable path or an existing run: refused before any work
    # A bad model file fails before any folder is made.
    from mjland.control.registry import controller_entry

    needs_model = controller is None and controller_entry(config.run.scheme).needs_model
    model = load_model(config) if needs_model else None
    user = {"scene": scene, "sensor": sensor, "controller": controller, "estimator": estimator,
            "recorder": recorder}  # fmt: skip
    with stop_requests(enabled=folder is not None) as stop:
        return _fly(config, model, user, folder, record, progress, stop)


def _fly(
    config: Config, model, user: dict, folder: RunFolder | None, record: bool, progress: bool | None,
    stop: StopRequest,
) -> Result:
    """``land`` after its first checks: set up, fly, write the run folder."""
    import importlib

    from mjland.recording.recorder import (
        NullRecorder,
        RecordingWriteError,
        image_every_for,
        import_libraries,
        make_recorder,
    )

    # The parts' modules (OpenCV among them) are imported once per process, before the clock starts.
    for module in ("mjland.conformance", "mjland.control.failsafe", "mjland.control.schemes",
                   "mjland.control.baselines", "mjland.sensing.sensors", "mjland.sim.scene",
                   "mjland.sim.truth"):  # fmt: skip
        importlib.import_module(module)

    run = config.run
    dt = config.scene.control_dt_s
    out = None
    own_file = record and user["recorder"] is None
    rec_path = folder.path / RECORDING if (folder is not None and own_file) else None
    name = folder.path.name if folder is not None else f"{run.scheme}-{config.sensor.kind}"
    if rec_path is not None:
        import_libraries()  # a once-per-process import, not part of the landing's wall time

    wall0 = time.perf_counter()
    parts = None
    frame_hz = 1.0 / (dt * config.sensor.vision.frame_divisor)
    recorder: Any = NullRecorder()
    bar = _progress(progress, run.max_time_s)
    try:
        # Every part and its checks (the start state's among them), before any file.
        parts = build(config, scene=user["scene"], sensor=user["sensor"], controller=user["controller"],
                      estimator=user["estimator"], recorder=user["recorder"], model=model)  # fmt: skip
        rec_options = (
            {"config_text": dump_toml(config), "image_every": image_every_for(frame_hz),
             "layout": parts.scene.layout}
            if rec_path
            else {}
        )  # fmt: skip
        episode = parts.episode()
        bar.total = round(episode.max_steps * dt, 2)  # the time limit (a timed landing's hold on top)
        if folder is not None:  # every check has passed: only now is the folder made
            out = folder.create()
            write_atomic(out / CONFIG, dump_toml(config))
        own = user["recorder"]
        recorder = own if own is not None else make_recorder(rec_path, run_name=name, **rec_options)
        if own is not None or rec_path is not None:
            episode.recorder = recorder
        episode.reset()
        try:
            while True:
                if stop:
                    episode.interrupt()
                    break
                going = episode.step()
                bar.update(dt)
                if not going:
                    break
        except KeyboardInterrupt:
            episode.interrupt()
    except BaseException:
        try:
            recorder.close()  # an unexpected error still leaves a valid recording
        except OSError:
            pass  # (RecordingWriteError: nothing left behind) the first error is the one to report
        if folder is not None:
            folder.discard_incomplete()
        raise
    finally:
        bar.close()
        if parts is not None:  # what build() made is closed here; what the caller gave is the caller's
            if user["sensor"] is None:
                parts.sensor.close()
            if user["scene"] is None:
                parts.scene.close()

    wall_s = time.perf_counter() - wall0
    metrics = episode.metrics(wall_time_s=wall_s)
    traj = episode.trajectory
    if stop:
        recorder.log_event(traj["t_s"][-1] if len(traj) else 0.0, f"interrupted by {stop.signal_name}")
    try:
        try:
            recorder.log_summary(metrics)
        finally:
            recorder.close()
    except RecordingWriteError as exc:  # e.g. a full disk: no recording, but the metrics still
        metrics = episode.metrics(wall_time_s=wall_s, recording_error=f"{exc.strerror} ({exc.filename})")
    if out is not None and folder is not None:
        try:
            traj.save(out / TRAJECTORY)
            write_json_atomic(out / METRICS, metrics.to_dict())
        except BaseException:
            folder.discard_incomplete()
            raise
    return Result(metrics=metrics, trajectory=traj.as_dict(), out_dir=out, interrupted_by=stop.signal_name)


__all__ = ["Result", "SENSOR_LOST", "land", "load_model"]
