"""A success-rate matrix of a crossed sweep: scheme x condition (per sensor), with 95% Wilson intervals.

Written by ``mjland sweep`` when a sweep crosses both ``scheme`` and ``condition``
(``mjland.campaigns.sweep.conditions``): ``matrix.md`` (a table per sensor: soft landings /
landings, rate and its 95% interval per cell, each cell's failures by first reason, the
touchdown offset's p50 / p90 and the impacts) and ``matrix.png`` (a heatmap per sensor, each
cell annotated with the rate and the interval).

Impact: a touchdown faster than the crash speed (``run.crash_speed_mps`` at its default, as
``losses.md`` counts them) or a ``crash`` outcome, whoever was flying (the failsafe too).

``python -m mjland.campaigns.sweep.matrix --config FILE.toml DIR`` rewrites ``DIR/matrix.md``
from ``DIR/results.csv`` (a committed sweep's rows), flying nothing.
"""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path

import numpy as np

from mjland.campaigns.sweep.losses import CRASH_SPEED_MPS
from mjland.campaigns.sweep.summary import number, wilson_interval
from mjland.results.metrics import (
    BESIDE_DECK_M,
    SOFT_OFFSET_M,
    SOFT_TILT_TO_DECK_DEG,
    SOFT_TOUCHDOWN_MPS,
    is_soft,
)
from mjland.results.rundir import write_atomic
from mjland.types import Outcome


def why_not_soft(row: dict) -> str:
    """The first reason a landing is not soft, in a word or two: an impact (crash, hard) before all else."""
    outcome = row.get("outcome") or "?"
    if outcome == Outcome.CRASH:
        return "crash"
    speed = row.get("touchdown_speed_mps")
    if outcome == Outcome.TOUCHDOWN and speed is not None and speed > SOFT_TOUCHDOWN_MPS:
        return "hard"
    if outcome != Outcome.TOUCHDOWN:
        lowest = number(row.get("lowest_gear_clearance_m"))
        if lowest is not None and lowest < -BESIDE_DECK_M:
            return "off the deck"  # (whatever then ended it: the deck was left)
        return "sensor lost" if row.get("fault_reason") == "sensor lost" else outcome
    if row.get("rebounded"):
        return "rebound"
    if row.get("tipped_on_deck"):
        return "tips on deck"
    offset = row.get("touchdown_offset_m")
    if offset is not None and offset > SOFT_OFFSET_M:
        return "off centre"
    tilt = row.get("vehicle_tilt_to_deck_deg")
    if tilt is not None and tilt > SOFT_TILT_TO_DECK_DEG:
        return "tilted"
    return "?"


def is_impact(row: dict) -> bool:
    """A touchdown faster than the crash speed, or a ``crash`` outcome: whoever was flying."""
    speed = number(row.get("touchdown_speed_mps"))
    return row.get("outcome") == Outcome.CRASH or (speed is not None and speed > CRASH_SPEED_MPS)


def _offsets(rows: list[dict]) -> np.ndarray:
    """The rows' touchdown offsets (m) where they touched down (a finite ``touchdown_offset_m``)."""
    return np.array([v for r in rows if (v := number(r.get("touchdown_offset_m"))) is not None], dtype=float)


def cell(rows: list[dict]) -> dict:
    """One group of landings: n, soft, rate, ci95, failures by first reason, offset p50/p90, impacts.

    The offsets are None without a touchdown.
    """
    soft = sum(is_soft(r) for r in rows)
    fails = Counter(why_not_soft(r) for r in rows if not is_soft(r))
    offsets = _offsets(rows)
    return {
        "n": len(rows),
        "soft": soft,
        "rate": soft / len(rows) if rows else None,
        "ci95": wilson_interval(soft, len(rows)),
        "failures": dict(fails.most_common()),
        "offset_p50": float(np.percentile(offsets, 50)) if offsets.size else None,
        "offset_p90": float(np.percentile(offsets, 90)) if offsets.size else None,
        "impacts": sum(is_impact(r) for r in rows),
    }


def success_matrix(rows: list[dict], schemes: list, conditions: list) -> dict:
    """``{sensor: {(scheme, condition): cell(rows)}}``."""
    sensors = list(dict.fromkeys(r.get("sensor") or "?" for r in rows))
    out: dict = {}
    for sensor in sensors:
        cells = {}
        for scheme in schemes:
            for cond in conditions:
                rs = [r for r in rows if (r.get("sensor") or "?") == sensor
                      and r.get("scheme") == scheme and r.get("condition") == cond]  # fmt: skip
                cells[(scheme, cond)] = cell(rs)
        out[sensor] = cells
    return out


def matrix_markdown(matrix: dict, schemes: list, conditions: list) -> str:
    """matrix.md: one table per sensor, schemes down, conditions across."""
    lines = [
        "# Success-rate matrix",
        "",
        f"Soft: touchdown at <= {SOFT_TOUCHDOWN_MPS} m/s along the deck's normal, no rebound, within "
        f"{SOFT_OFFSET_M:g} m of the deck's centre, at most {SOFT_TILT_TO_DECK_DEG:g} deg from the deck's "
        "normal, no tip-over (mjland/results/metrics.py). Each cell: soft / landings, rate (95% Wilson "
        "interval); below it the failures by first reason; then the touchdown offset from the deck's "
        "centre, p50 / p90 over the landings that touched down, and the impacts: touchdowns faster "
        f"than {CRASH_SPEED_MPS:g} m/s or crashes, whoever was flying (the failsafe too). "
        "Conditions: mjland/campaigns/sweep/conditions.py.",
    ]
    for sensor, cells in matrix.items():
        lines += ["", f"## {sensor}", "", "| scheme | " + " | ".join(conditions) + " |",
                  "|---|" + "---|" * len(conditions)]  # fmt: skip
        for scheme in schemes:
            row = []
            for cond in conditions:
                c = cells[(scheme, cond)]
                if not c["n"]:
                    row.append("-")
                    continue
                lo, hi = c["ci95"]
                fails = ", ".join(f"{k} {v}" for k, v in c["failures"].items())
                text = f"{c['soft']}/{c['n']}, {100 * c['rate']:.0f}% ({100 * lo:.0f}-{100 * hi:.0f})"
                offset = ("offset -" if c["offset_p50"] is None
                          else f"offset {c['offset_p50']:.2f} / {c['offset_p90']:.2f} m")  # fmt: skip
                row.append(text + (f"<br>{fails}" if fails else "") + f"<br>{offset}, impacts {c['impacts']}")
            lines.append(f"| {scheme} | " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def write_matrix(rows: list[dict], out: Path, schemes: list, conditions: list) -> dict:
    """Write matrix.md and matrix.png into ``out``; returns the matrix."""
    matrix = success_matrix(rows, schemes, conditions)
    write_atomic(out / "matrix.md", matrix_markdown(matrix, schemes, conditions))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    sensors = list(matrix)
    size = (1.9 * len(conditions) * len(sensors) + 2, 0.6 * len(schemes) + 2)
    fig, axes = plt.subplots(1, len(sensors), figsize=size, squeeze=False)
    for ax, sensor in zip(axes[0], sensors, strict=True):
        cells = matrix[sensor]
        rate = np.array([[cells[(s, c)]["rate"] if cells[(s, c)]["n"] else np.nan for c in conditions]
                         for s in schemes], dtype=float)  # fmt: skip
        im = ax.imshow(rate, vmin=0.0, vmax=1.0, cmap="RdYlGn", aspect="auto")
        for i, s in enumerate(schemes):
            for j, c in enumerate(conditions):
                cell = cells[(s, c)]
                if cell["n"]:
                    lo, hi = cell["ci95"]
                    label = f"{100 * cell['rate']:.0f}%\n({100 * lo:.0f}-{100 * hi:.0f})\nn={cell['n']}"
                    ax.text(j, i, label, ha="center", va="center", fontsize=7)
        ax.set_xticks(range(len(conditions)), conditions, rotation=30, ha="right", fontsize=8)
        ax.set_yticks(range(len(schemes)), schemes, fontsize=8)
        ax.set_title(f"soft landings, {sensor} sensor")
        fig.colorbar(im, ax=ax, fraction=0.04)
    fig.tight_layout()
    fig.savefig(out / "matrix.png", dpi=110)
    plt.close(fig)
    return matrix


def rewrite_matrix(folder: Path, schemes: list, conditions: list) -> dict:
    """Rewrite ``folder/matrix.md`` from ``folder/results.csv``, flying nothing; returns the matrix."""
    from mjland.campaigns.doc_tables import results_rows

    matrix = success_matrix(results_rows(folder), schemes, conditions)
    write_atomic(folder / "matrix.md", matrix_markdown(matrix, schemes, conditions))
    return matrix


def main(argv: list[str] | None = None) -> int:
    """``python -m mjland.campaigns.sweep.matrix --config FILE.toml DIR``: matrix.md from the rows."""
    from mjland.campaigns.sweep.spec import load_sweep

    p = argparse.ArgumentParser(prog="python -m mjland.campaigns.sweep.matrix", description=main.__doc__)
    p.add_argument("--config", required=True, metavar="FILE.toml", help="the sweep file the rows are of")
    p.add_argument("folder", metavar="DIR", help="the sweep's folder, with its results.csv")
    args = p.parse_args(argv)
    spec = load_sweep(args.config)
    if not ("scheme" in spec.cross and "condition" in spec.cross):
        p.error(f"{args.config}: crosses no scheme and condition; a matrix needs both")
    rewrite_matrix(Path(args.folder), list(spec.cross["scheme"]), list(spec.cross["condition"]))
    return 0


__all__ = ["is_impact", "main", "matrix_markdown", "rewrite_matrix", "success_matrix", "why_not_soft",
           "write_matrix"]


if __name__ == "__main__":
    raise SystemExit(main())
