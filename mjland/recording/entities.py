"""What a landing recording holds: Rerun entity paths, series styles, event markers.

The schema shared by the recorder (``mjland.recording.recorder``), the default blueprint
(``mjland.recording.blueprint``) and the tests that read recordings back.
"""

from __future__ import annotations

TIMELINE = "sim_time"

# Entity paths (the blueprint and the tests use these names).
RUN = "run"
RUN_CONFIG = "run/config"
RUN_SUMMARY = "run/summary"
CAMERA = "camera"
CAMERA_IMAGE = "camera/image"
CAMERA_FLOW = "camera/image/flow"
FLOW = "flow"
FLOW_MEASURED = "flow/measured"
FLOW_TRUE = "flow/true"
FLOW_REFERENCE = "flow/reference"
FLOW_PREDICTED = "flow/predicted"
HEIGHT = "height"
HEIGHT_ABOVE_DECK = "height/camera_above_deck"
HEIGHT_VEHICLE = "height/vehicle_z"
HEIGHT_DECK = "height/deck_z"
VELOCITY = "velocity"
VELOCITY_RELATIVE = "velocity/relative"
CONTROL = "control"
CONTROL_U = "control/u"
CONTROL_FAILSAFE = "control/failsafe"
GROUND_EFFECT = "ground_effect"
GROUND_EFFECT_FACTOR = "ground_effect/factor"
EVENTS = "events"
EVENT_ADAPTATION = "events/adaptation"
EVENT_CONTROL = "events/control"
EVENT_INVALID = "events/measurement_invalid"
EVENT_RATE_ADAPTATION = "events/adaptation_rate"
EVENT_RATE_CONTROL = "events/control_rate"
EVENT_LOG = "log"
WORLD = "world"
WORLD_VEHICLE = "world/vehicle"
WORLD_VEHICLE_BODY = "world/vehicle/body"
WORLD_VEHICLE_ROTORS = "world/vehicle/rotors"
WORLD_TRAJECTORY = "world/trajectory"
WORLD_DECK = "world/deck"
WORLD_DECK_SURFACE = "world/deck/surface"
WORLD_DECK_GRID = "world/deck/grid"

# Scalar series: entity -> (StepRecord field, legend name, RGB colour).
SCALARS: dict[str, tuple[str, str, tuple[int, int, int]]] = {
    FLOW_MEASURED: ("x_measured", "measured x", (230, 120, 30)),
    FLOW_TRUE: ("x_true", "true x", (40, 110, 220)),
    FLOW_REFERENCE: ("x_ref", "reference x_ref", (90, 90, 90)),
    FLOW_PREDICTED: ("x_predicted", "Koopman prediction", (150, 60, 200)),
    HEIGHT_ABOVE_DECK: ("h_m", "camera above deck h", (40, 110, 220)),
    HEIGHT_VEHICLE: ("vehicle_z_m", "vehicle z (world)", (230, 120, 30)),
    HEIGHT_DECK: ("deck_z_m", "deck z (world)", (60, 160, 60)),
    VELOCITY_RELATIVE: ("hdot_rel_mps", "hdot relative to deck", (40, 110, 220)),
    CONTROL_U: ("u_mps2", "u (acceleration over hover)", (200, 40, 40)),
    CONTROL_FAILSAFE: ("failsafe_engaged", "sensor-loss failsafe engaged (1)", (120, 120, 120)),
    GROUND_EFFECT_FACTOR: ("ground_effect_factor", "zeta = T_IGE / T_OGE", (60, 160, 60)),
}

# The window of the event rates (s): events in the last second, per second.
EVENT_RATE_WINDOW_S = 1.0

# Event rates: entity -> (legend name, RGB colour, the events it counts).
EVENT_RATES: dict[str, tuple[str, tuple[int, int, int], str]] = {
    EVENT_RATE_CONTROL: ("control events per s (MPC solved)", (200, 40, 40), EVENT_CONTROL),
    EVENT_RATE_ADAPTATION: ("adaptation events per s (model updated)", (150, 60, 200), EVENT_ADAPTATION),
}

# Event markers: entity -> (legend name, RGB colour, marker shape). Control and adaptation
# events are drawn on their rate's curve (one dot each, apart when zoomed in); an invalid
# measurement at 0.
EVENT_MARKERS: dict[str, tuple[str, tuple[int, int, int], str]] = {
    EVENT_CONTROL: ("control event", (200, 40, 40), "Circle"),
    EVENT_ADAPTATION: ("adaptation event", (150, 60, 200), "Diamond"),
    EVENT_INVALID: ("flow measurement invalid", (90, 90, 90), "Cross"),
}

# Every entity a recording holds once steps with a frame, flow, every kind of event and
# the scene's layout have been logged.
RECORDED_ENTITIES: tuple[str, ...] = (
    RUN_CONFIG,
    CAMERA_IMAGE,
    CAMERA_FLOW,
    *SCALARS,
    *EVENT_RATES,
    *EVENT_MARKERS,
    EVENT_LOG,
    WORLD,
    WORLD_VEHICLE,
    WORLD_VEHICLE_BODY,
    WORLD_VEHICLE_ROTORS,
    WORLD_TRAJECTORY,
    WORLD_DECK,
    WORLD_DECK_SURFACE,
    WORLD_DECK_GRID,
)
