"""What the vehicle keeps from its settling hover into the landing (``Scene.restart``).

The hover (``mjland.control.preroll``) flies before the landing's t = 0 on the vehicle's own
sensors. ``Settled.take`` reads what it settled: the attitude, lateral velocity and body rates,
the rotors' lag states, the inner loop's trim, gains and motor model, and whatever each world
part's ``hold`` keeps (the IMU's errors and attitude estimate); ``put_back`` writes it over the
fresh start ``Scene.reset`` made. The deck, the wind's series and the clock are the reset's.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass
class Settled:
    """The vehicle's state after the hover, taken before the reset and put back after it."""

    quat: np.ndarray
    lateral: np.ndarray
    rates: np.ndarray
    act_adr: list[int]
    act: list[float]
    loop: tuple
    held: list[Callable[[], None]]

    @classmethod
    def take(cls, scene: Any) -> Settled:
        """What ``scene``'s vehicle settled (copies: the reset overwrites the data)."""
        d, ids = scene.data, scene.ids
        q, f = ids.free_qpos, ids.free_dof
        adr = [int(a) for a in scene.model.actuator_actadr[ids.rotor_act] if a >= 0]
        loop = scene.inner_loop
        return cls(
            quat=d.qpos[q + 3 : q + 7].copy(),
            lateral=d.qvel[f : f + 2].copy(),
            rates=d.qvel[f + 3 : f + 6].copy(),
            act_adr=adr,
            act=[float(d.act[a]) for a in adr],  # the rotors' lag states (none without lag)
            loop=(list(loop.flow_integral), list(loop.motor_model), loop.yaw_ref_rad, loop.k_p, loop.k_i,
                  list(loop.specific_force_xy), loop.drag_tilt_rad),  # fmt: skip
            held=[h for h in (getattr(p, "hold", _no_hold)() for p in scene.parts) if h is not None],
        )

    def put_back(self, scene: Any) -> None:
        """Write what was taken over ``scene``'s fresh start (before its ``forward``)."""
        d, ids = scene.data, scene.ids
        q, f = ids.free_qpos, ids.free_dof
        d.qpos[q + 3 : q + 7] = self.quat
        d.qvel[f : f + 2] = self.lateral
        d.qvel[f + 3 : f + 6] = self.rates
        for a, v in zip(self.act_adr, self.act, strict=True):
            d.act[a] = v
        loop = scene.inner_loop
        (loop.flow_integral, loop.motor_model, loop.yaw_ref_rad, loop.k_p, loop.k_i,
         loop.specific_force_xy, loop.drag_tilt_rad) = self.loop  # fmt: skip
        for put_back in self.held:
            put_back()


def _no_hold() -> None:
    return None


__all__ = ["Settled"]
