"""The flow plot's y range, from the values a recording logged (the blueprint's ``flow_range``)."""

from __future__ import annotations

import math

import numpy as np

#: The flow plot's range leaves out the start (the climb at v0 and the first overshoot).
FLOW_RANGE_SKIP_S = 2.0


class FlowRange:
    """Collects the plotted flow values step by step; ``range()`` is the plot's y range."""

    def __init__(self) -> None:
        self._t0: float | None = None
        self._seen: list[float] = []  # the values after FLOW_RANGE_SKIP_S
        self._all: list[float] = []

    def note(self, t: float, values) -> None:
        """One step's plotted values (the finite ones count; the first seconds apart)."""
        if self._t0 is None:
            self._t0 = t
        finite = [v for v in values if math.isfinite(v)]
        self._all.extend(finite)
        if t - self._t0 >= FLOW_RANGE_SKIP_S:
            self._seen.extend(finite)

    def range(self) -> tuple[float, float] | None:
        """The descent's values (0.5-99.5 %), with room for the legend below; None before any."""
        values = np.asarray(self._seen if len(self._seen) >= 30 else self._all)
        if values.size == 0:
            return None
        lo, hi = (float(v) for v in np.percentile(values, [0.5, 99.5]))
        span = max(hi - lo, 0.02)
        return lo - 0.6 * span, hi + 0.2 * span
