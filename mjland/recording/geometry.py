"""The 3-D view's static shapes of the model: the vehicle (hub, arms, rotor discs) and the deck with a grid.

Built from the model's ``SceneLayout`` (``Scene.layout``), not from constants copied from
the MJCF. ``rr`` is passed in: importing rerun here would cost ``--no-record`` runs its
import, as ``mjland.recording.recorder`` explains.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mjland.interfaces import SceneLayout
from mjland.recording.entities import (
    WORLD_DECK_GRID,
    WORLD_DECK_SURFACE,
    WORLD_VEHICLE_BODY,
    WORLD_VEHICLE_ROTORS,
)

#: The deck's drawn grid spacing (m): lines that tilt and heave with it.
DECK_GRID_M = 1.0


def layout_shapes(rr: Any, layout: SceneLayout) -> list[tuple[str, Any]]:
    """(entity path, Rerun archetype) of each static shape, in the order they are logged."""
    rotors = np.array([[x, y, 0.0] for x, y in layout.rotor_xy_m])
    arms = [np.hypot(x, y) for x, y in layout.rotor_xy_m]
    half_turns = [np.arctan2(y, x) / 2.0 for x, y in layout.rotor_xy_m]  # yaw of each arm, halved
    body = rr.Boxes3D(
        # The hub, then one arm from the hub to each rotor.
        half_sizes=[[0.08, 0.08, 0.04]] + [[r / 2.0, 0.015, 0.01] for r in arms],
        centers=[[0.0, 0.0, 0.0]] + [list(p / 2.0) for p in rotors],
        quaternions=[[0, 0, 0, 1]] + [[0, 0, np.sin(a), np.cos(a)] for a in half_turns],
        colors=[(50, 50, 60)],
        fill_mode="solid",
    )
    discs = rr.Cylinders3D(
        lengths=[0.01] * len(rotors),
        radii=[layout.rotor_radius_m] * len(rotors),
        centers=rotors + [0.0, 0.0, 0.03],
        colors=[(230, 120, 30)],
    )
    hx, hy, hz = layout.deck_half_extents_m
    deck = rr.Boxes3D(
        half_sizes=[[hx, hy, hz]],
        centers=[[0.0, 0.0, -hz]],
        colors=[(150, 165, 180)],
        fill_mode="solid",
    )
    # Lines on the deck's top face: they heave, roll and pitch with it (the box alone hides its tilt).
    xs = np.arange(-np.floor(hx / DECK_GRID_M), np.floor(hx / DECK_GRID_M) + 1) * DECK_GRID_M
    ys = np.arange(-np.floor(hy / DECK_GRID_M), np.floor(hy / DECK_GRID_M) + 1) * DECK_GRID_M
    lift = 0.002  # just above the face, so that the lines are not hidden in it
    strips = [[[x, -hy, lift], [x, hy, lift]] for x in xs] + [[[-hx, y, lift], [hx, y, lift]] for y in ys]
    grid = rr.LineStrips3D(strips, colors=[(70, 80, 95)], radii=0.008)
    return [(WORLD_VEHICLE_BODY, body), (WORLD_VEHICLE_ROTORS, discs), (WORLD_DECK_SURFACE, deck),
            (WORLD_DECK_GRID, grid)]  # fmt: skip
