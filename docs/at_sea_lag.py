"""Rotor lag against ETAC's terminal phase (docs/at_sea.md, "Motor lag"): synthetic landings, seeds 1000-1005.

    .venv/bin/python docs/at_sea_lag.py

Each seed sets every seed a landing draws from: the noise (``run.seed``) and the deck
(``platform.seed``). Prints, per (true rotor time constant, the inner loop's nominal one),
each landing's outcome and touchdown speed (m/s; "s" = soft).
"""

from mjland.config import Config
from mjland.landing import land

CASES = [(0.0, 0.0), (0.01, 0.0), (0.02, 0.0), (0.03, 0.0), (0.03, 0.03), (0.05, 0.05),
         (0.03, 0.015), (0.03, 0.045)]  # fmt: skip

for tau, comp in CASES:
    out = []
    for seed in range(1000, 1006):
        over = {"run": {"seed": seed}, "platform": {"seed": seed}, "motors": {"time_constant_s": tau},
                "vehicle": {"motor_time_constant_s": comp}}  # fmt: skip
        m = land(Config().with_overrides(over), record=False).metrics
        speed = m["touchdown_speed_mps"]
        soft = " s" if m["soft"] else ""
        out.append(f"{m['outcome']} {speed:.3f}{soft}" if speed is not None else m["outcome"])
    print(f"rotor tau {tau * 1e3:.0f} ms, inner loop's {comp * 1e3:.0f} ms:", ", ".join(out), flush=True)
