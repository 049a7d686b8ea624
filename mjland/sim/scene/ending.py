"""How a Scene's run ends: the first foot-deck contact (its time and figures), a tip-over, a fault.

``RunEnding`` watches one MjData through views into its memory: each substep for the first
contact between a foot and the deck (``watch_contact``, a substep hook), each control step for
the end of the run (``check``): a physics state MuJoCo found non-finite or unstable (its warning
counters rose since the reset), the touchdown, or the body tilted past ``vehicle.tipover_deg``.
The deck-relative figures at contact are ``mjland.sim.deck_contact``'s.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from mjland.sim.deck_contact import deck_contact

_dot = np.dot


class RunEnding:
    """The run's end as the Scene reports it: ``outcome``, ``fault_reason``, the touchdown's figures."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, ids, truth, tipover_deg: float):
        """``ids``: the model's ``ModelParts``; ``truth``: the Scene's truth (the tilted deck at contact)."""
        self._model, self._ids, self._truth = model, ids, truth
        self._tipover_cos = math.cos(math.radians(tipover_deg))
        d = data
        # Live views of MuJoCo's bad-qpos/qvel/qacc warning counters (MuJoCo resets the
        # state itself on these, so a finite state alone would hide the fault).
        self._bad_warnings = [d.warning[i] for i in ids.warn_bad]
        self._qpos, self._qvel = d.qpos, d.qvel
        f = ids.free_qpos
        self._quat_view = d.qpos[f + 3 : f + 7]
        self._deck_xpos = d.site_xpos[ids.deck_site]
        self._quad_xpos = d.xpos[ids.quad]
        self._quad_xmat = d.xmat[ids.quad]
        self.reset()

    def reset(self) -> None:
        """A new run: no contact, no outcome; MuJoCo's warning counters as they stand now."""
        self.touchdown_time_s: float | None = None
        self.touchdown_speed_mps: float | None = None
        self.contact: dict | None = None
        self.outcome: str | None = None
        self.fault_reason: str | None = None
        self._bad0 = sum(w.number for w in self._bad_warnings)

    def fault(self, reason: str) -> None:
        """End the run as "fault" for ``reason`` (kept if it has ended already)."""
        if self.outcome is None:
            self.outcome = "fault"
            self.fault_reason = reason

    def watch_contact(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        """The substep's first foot-deck contact: the touchdown's time and figures."""
        if d.ncon and self.touchdown_time_s is None:
            self._detect_touchdown(d)

    def _detect_touchdown(self, d: mujoco.MjData) -> None:
        feet = self._ids.feet_set
        deck = self._ids.deck_geom
        for g1, g2 in d.contact.geom[: d.ncon]:
            if (g1 == deck and g2 in feet) or (g2 == deck and g1 in feet):
                self.touchdown_time_s = float(d.time)
                self.contact = self._deck_contact(d)
                self.touchdown_speed_mps = self.contact["touchdown_normal_speed_mps"]
                return

    def _deck_contact(self, d: mujoco.MjData) -> dict:
        """The touchdown figures relative to the deck (``mjland.sim.deck_contact``) at this substep."""
        q = self._quad_xpos.tolist()
        f = self._ids.free_dof
        return deck_contact(
            q, d.qvel[f : f + 3].tolist(), self._quad_xmat.tolist(), self._deck_xpos.tolist(),
            float(d.qvel[self._ids.heave_dof]), float(-self._model.opt.gravity[2]), self._ids.tip,
            self._truth.tilted_deck(q),
        )

    def check(self) -> None:
        """After a control step: set ``outcome`` if the run has ended (once; it is kept after)."""
        if self.outcome is None:
            self.outcome = self._end()

    def _end(self) -> str | None:
        q = self._qpos
        v = self._qvel
        bad = self._bad_warnings
        if (
            not math.isfinite(_dot(q, q) + _dot(v, v))  # np.dot: matmul's dispatch costs more
            or bad[0].number + bad[1].number + bad[2].number > self._bad0
        ):
            self.fault_reason = "non-finite or unstable physics state (MuJoCo reset it)"
            return "fault"
        if self.touchdown_time_s is not None:
            return "touchdown"
        _, x, y, _ = self._quat_view.tolist()
        if 1.0 - 2.0 * (x * x + y * y) < self._tipover_cos:
            return "tipover"
        return None
