"""The Rerun layout of a landing recording, built per run from what the run recorded.

What a recording holds: docs/architecture.md, "Recording".

A view whose data a run lacks is left out (a synthetic-sensor run has no camera view,
a run without invalid measurements no marker for them), so every view shown has data.
The plots are sized and ranged for their signals: the flow plot on the descent's range
(not the first second's climb and overshoot), legends in a corner the curves leave free
and only where a plot has more than one series, every plot's time axis linked, so a zoom
in one zooms all. The 3D view follows the vehicle from a few metres away (it is drawn in
the vehicle's frame) and draws its path up to the time cursor.
"""

from __future__ import annotations

from dataclasses import dataclass

import rerun.blueprint as rrb

from mjland.recording import entities as ent


@dataclass(frozen=True)
class RecordedRun:
    """What a recording holds, as far as the layout cares (the recorder fills it at ``close``).

    The defaults describe a full vision run: every view.
    """

    camera: bool = True  # camera images were logged
    config: bool = True  # the configuration document
    summary: bool = True  # the final metrics document
    event_log: bool = True  # at least one event-log line
    invalid: bool = True  # at least one invalid measurement (a marker at 0)
    failsafe: bool = True  # the failsafe engaged at some step
    flow_range: tuple[float, float] | None = None  # y range of the flow plot
    rate_max: float | None = None  # the highest event rate (1/s)


#: The eye of the 3D view relative to the vehicle (m): behind, to the side and above it.
EYE_OFFSET_M = (1.8, -2.4, 1.0)


def _time_axis() -> rrb.TimeAxis:
    return rrb.TimeAxis(link=rrb.components.LinkAxis.LinkToGlobal)


def _plot(
    origin: str,
    name: str,
    contents: list[str] | None = None,
    *,
    legend: rrb.components.Corner2D | None,
    y_range: tuple[float, float] | None = None,
) -> rrb.TimeSeriesView:
    """A time-series view; ``legend`` None hides the legend (a one-series plot says it in its name)."""
    kwargs: dict = {}
    if y_range is not None:
        kwargs["axis_y"] = rrb.ScalarAxis(range=y_range, zoom_lock=False)
    plot_legend = rrb.PlotLegend(visible=False) if legend is None else rrb.PlotLegend(legend, visible=True)
    return rrb.TimeSeriesView(
        origin=origin,
        contents=contents if contents is not None else "$origin/**",
        name=name,
        axis_x=_time_axis(),
        plot_legend=plot_legend,
        **kwargs,
    )


def _plots(run: RecordedRun) -> rrb.Container:
    corner = rrb.components.Corner2D
    flow = _plot(ent.FLOW, "Optic flow x = hdot/h (1/s), on the descent's range", legend=corner.RightBottom,
                 y_range=run.flow_range)  # fmt: skip
    heights = _plot(ent.HEIGHT, "Heights (m)", legend=corner.RightTop)
    events = [f"+ /{ent.EVENT_RATE_CONTROL}", f"+ /{ent.EVENT_RATE_ADAPTATION}",
              f"+ /{ent.EVENT_CONTROL}", f"+ /{ent.EVENT_ADAPTATION}"]  # fmt: skip
    if run.invalid:
        events.append(f"+ /{ent.EVENT_INVALID}")
    rate_range = (0.0, max(run.rate_max or 0.0, 1.0) * 1.15)
    # Five legend entries would cover the curves: the name says which colour is which.
    title = (f"Events per second over the last {ent.EVENT_RATE_WINDOW_S:g} s, a dot per event: "
             "control (MPC solved) red, adaptation (model updated) purple"
             + (", invalid measurement grey at 0" if run.invalid else ""))  # fmt: skip
    rates = _plot(ent.EVENTS, title, events, legend=None, y_range=rate_range)
    control = [f"+ /{ent.CONTROL_U}"] + ([f"+ /{ent.CONTROL_FAILSAFE}"] if run.failsafe else [])
    more = rrb.Tabs(
        _plot(ent.VELOCITY, "Velocity relative to the deck hdot (m/s)", legend=None),
        _plot(ent.CONTROL, "Command u (m/s^2 over hover)", control,
              legend=corner.RightTop if run.failsafe else None),  # fmt: skip
        _plot(ent.GROUND_EFFECT, "Ground-effect factor zeta = T_IGE / T_OGE", legend=None),
        active_tab=0,
    )
    return rrb.Vertical(flow, heights, rates, more, row_shares=[3, 2, 2, 2])


def _scene(run: RecordedRun) -> rrb.Spatial3DView:
    # The view is in the vehicle's frame, so the eye (set relative to it) follows it by
    # construction; the world (deck, path) is drawn through the transforms. Rerun's
    # tracking_entity alone keeps the eye framing the whole 20 m deck.
    dx, dy, dz = EYE_OFFSET_M
    eye = rrb.EyeControls3D(position=[dx, dy, dz], look_target=[0.0, 0.0, -0.3], eye_up=[0.0, 0.0, 1.0])
    # The path is drawn as segments logged as the vehicle flies: all of them up to the cursor.
    trail = rrb.VisibleTimeRange(ent.TIMELINE, start=rrb.TimeRangeBoundary.infinite(),
                                 end=rrb.TimeRangeBoundary.cursor_relative())  # fmt: skip
    return rrb.Spatial3DView(
        origin=ent.WORLD_VEHICLE,
        contents=f"/{ent.WORLD}/**",
        name="Scene following the vehicle: its path (orange), the deck heaving and tilting",
        eye_controls=eye,
        line_grid=False,  # the deck's own grid shows its motion; the view's would sit at the vehicle
        time_ranges=trail,
    )


def _texts(run: RecordedRun) -> list[rrb.View]:
    views: list[rrb.View] = []
    if run.event_log:
        views.append(rrb.TextLogView(origin=ent.EVENT_LOG, name="Event log"))
    if run.summary:
        views.append(rrb.TextDocumentView(origin=ent.RUN_SUMMARY, name="Final metrics"))
    if run.config:
        views.append(rrb.TextDocumentView(origin=ent.RUN_CONFIG, name="Configuration"))
    return views


def run_blueprint(run: RecordedRun | None = None) -> rrb.Blueprint:
    """The layout for ``run`` (``None``: every view).

    On the left the camera (if any) and the 3D scene over the event log, the metrics and
    the configuration; on the right the plots.
    """
    run = run if run is not None else RecordedRun()
    left: list[rrb.Container | rrb.View] = []
    shares: list[float] = []
    if run.camera:
        name = "Camera and tracked flow (arrows: keyframe to now)"
        left.append(rrb.Spatial2DView(origin=ent.CAMERA, name=name))
        shares.append(3)
    left.append(_scene(run))
    shares.append(3)
    texts = _texts(run)
    if texts:
        left.append(rrb.Tabs(*texts, active_tab=0))
        shares.append(2)
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(*left, row_shares=shares),
            _plots(run),
            column_shares=[2, 3],
        ),
        collapse_panels=True,
    )


def default_blueprint() -> rrb.Blueprint:
    """Every view (a full vision run's layout)."""
    return run_blueprint(None)
