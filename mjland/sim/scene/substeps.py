"""The per-substep hooks of a Scene as one callable: what runs between ``mj_step1`` and ``mj_step2``.

The parts' ``substep`` hooks (ground effect, the deck's servo, wind, rotor lag, ...), the first
foot-deck contact's watch and the user's own hooks run at every physics substep, five per control
step. ``chain`` builds them into one callable once, written out for the usual few hooks, so a
substep pays no Python loop; ``HookPart`` makes a bare ``(model, data)`` callable a part with one
substep hook (``Scene.add_substep_hook``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import mujoco

Hook = Callable[[Any, Any], None]


class HookPart:
    """A bare ``(model, data)`` callable as a part with one substep hook (``Scene.add_substep_hook``)."""

    def __init__(self, hook: Callable[[mujoco.MjModel, mujoco.MjData], None]):
        self.substep = hook


def chain(hooks: list[Hook]) -> Hook:
    """One callable running ``hooks`` in order: written out for the usual few (no loop per substep)."""
    hs = tuple(hooks)
    if len(hs) == 3:
        a, b, c = hs

        def three(m, d):
            a(m, d)
            b(m, d)
            c(m, d)

        return three
    if len(hs) == 4:
        a, b, c, e = hs

        def four(m, d):
            a(m, d)
            b(m, d)
            c(m, d)
            e(m, d)

        return four

    def each(m, d):
        for h in hs:
            h(m, d)

    return each


__all__ = ["Hook", "HookPart", "chain"]
