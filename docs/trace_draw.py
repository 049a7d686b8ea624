"""One draw of a sweep, the vehicle's estimates beside the truth (a diagnosis: it reads the truth).

    .venv/bin/python docs/trace_draw.py docs/sweeps/at_sea_target_marked.toml 96 --start 9 --end 11.3

flies landing ``i`` of the sweep file (its own seed, or ``--seed``/``--n`` to pick a tuning
draw) and prints, every ``--every`` control steps from ``--start`` to ``--end`` seconds: the
camera's height above the deck and the vision sensor's estimate of it, the true flow and the
measured one, the measurement's validity, inliers and reason, whether the failsafe flies,
the command ``u`` and the vehicle's offset from the deck's centre (x, y). The outcome is the
last line. ``--set SECTION.KEY=VALUE`` (TOML value)
changes the draw's configuration, e.g. ``--set sensor.vision.feature_tiles=1``.
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import sys
import tomllib

from mjland.campaigns.sweep.spec import load_sweep
from mjland.compose import build
from mjland.config import Config


def _set(over: dict, item: str) -> None:
    path, _, text = item.partition("=")
    *sections, name = path.split(".")
    node = over
    for s in sections:
        node = node.setdefault(s, {})
    node[name] = tomllib.loads(f"v = {text}")["v"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep")
    ap.add_argument("draw", type=int)
    ap.add_argument("--seed", type=int, default=None)
    ap.add_argument("--n", type=int, default=None)
    ap.add_argument("--start", type=float, default=0.0)
    ap.add_argument("--end", type=float, default=1e9)
    ap.add_argument("--every", type=int, default=5)
    ap.add_argument("--set", action="append", default=[])
    a = ap.parse_args(argv)
    spec = load_sweep(a.sweep)
    if a.seed is not None or a.n is not None:
        spec = dataclasses.replace(spec, seed=spec.seed if a.seed is None else a.seed, n=a.n or spec.n)
    over = copy.deepcopy(spec.overrides(a.draw))
    for item in a.set:
        _set(over, item)
    parts = build(Config().with_overrides(over))
    try:
        ep, scene = parts.episode(), parts.scene
        height = getattr(ep.sensor, "height_estimate_m", None) is not None
        half = scene.layout.deck_half_extents_m
        print(f"deck half extents {half[0]:.2f} x {half[1]:.2f} m; "
              "xy: the vehicle's offset from the deck's centre")
        print("t s | h m | h est m | x true 1/s | x 1/s | valid | inliers | failsafe | u m/s^2 | xy m"
              " | reason")
        ep.reset()
        k = 0
        while ep.step():
            k += 1
            t = scene.time_s
            m = ep.measurement
            if m is None or not (a.start <= t <= a.end) or k % a.every:
                continue
            est = ep.sensor.height_estimate_m if height else None
            h_est = "-" if est is None else f"{est:.2f}"
            off = scene.truth.vehicle_position[:2] - scene.truth.deck_position[:2]
            print(f"{t:.2f} | {scene.truth.height_m:.2f} | {h_est} | {scene.true_flow:+.3f} | "
                  f"{m.divergence:+.3f} | {int(m.valid)} | {m.inliers} | {int(ep.failsafe.engaged)} | "
                  f"{ep.last_u_mps2:+.2f} | {off[0]:+.1f} {off[1]:+.1f} | {m.reason}")
        met = ep.metrics(wall_time_s=0.0).to_dict()
        print(f"outcome {met['outcome']}, touchdown {met.get('touchdown_speed_mps')} m/s, soft {met['soft']}")
    finally:
        parts.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
