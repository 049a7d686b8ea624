"""Why the landings of committed sweeps were not soft, and where they met the deck.

    .venv/bin/python docs/sweep_breakdown.py docs/sweeps/at_sea_target [docs/sweeps/...]
    .venv/bin/python docs/sweep_breakdown.py --pair docs/sweeps/A docs/sweeps/B

Prints, per sweep (per scheme and condition where it crosses them): soft landings, the
failures by first reason (as matrix.md names them), impacts above 0.5 m/s (whoever flew),
landings the failsafe engaged in, and the touchdowns' normal and lateral speed, tilt to the deck and
offset from the deck's centre, and the deck's own tilt at contact (p50 / p90).
``--pair A B``: the draws B shares with A (the same ids: the same seeds), soft in both, only
in B, only in A, and the exact two-sided sign test on the discordant draws. The docs quote these figures.
"""

import math
import sys
from collections import Counter
from pathlib import Path

import numpy as np

from mjland.campaigns.doc_tables import results_rows
from mjland.campaigns.sweep.matrix import why_not_soft
from mjland.results.metrics import is_soft


def _pcts(rows, key):
    v = np.array([r[key] for r in rows if isinstance(r.get(key), float)])
    return "-" if not v.size else f"{np.median(v):.3g} / {np.percentile(v, 90):.3g}"


def _above(row, key, limit):
    return isinstance(row.get(key), float) and row[key] > limit


def breakdown(folder: Path) -> str:
    rows = results_rows(folder)
    keys = [k for k in ("scheme", "condition") if k in rows[0] and len({r[k] for r in rows}) > 1]
    groups: dict = {}
    for r in rows:
        groups.setdefault(tuple(r[k] for k in keys), []).append(r)
    out = [f"## {folder}"]
    for g, rs in groups.items():
        fails = Counter(why_not_soft(r) for r in rs if not is_soft(r))
        impacts = sum(_above(r, "touchdown_speed_mps", 0.5) for r in rs)
        engaged = sum(_above(r, "failsafe_engagements", 0.0) for r in rs)
        name = " / ".join(map(str, g)) or "all"
        out.append(
            f"{name}: soft {sum(is_soft(r) for r in rs)}/{len(rs)}; not soft: "
            f"{', '.join(f'{k} {v}' for k, v in fails.most_common()) or '-'}; "
            f"impacts > 0.5 m/s {impacts}; failsafe engaged {engaged}; "
            f"touchdown normal speed p50/p90 {_pcts(rs, 'touchdown_speed_mps')} m/s, "
            f"lateral speed {_pcts(rs, 'touchdown_lateral_speed_mps')} m/s, "
            f"tilt to deck {_pcts(rs, 'vehicle_tilt_to_deck_deg')} deg, "
            f"the deck's own tilt at contact {_pcts(rs, 'deck_tilt_at_contact_deg')} deg, "
            f"offset {_pcts(rs, 'touchdown_offset_m')} m"
        )
    return "\n".join(out)


def paired(a: Path, b: Path) -> str:
    soft_a = {r["id"]: is_soft(r) for r in results_rows(a)}
    soft_b = {r["id"]: is_soft(r) for r in results_rows(b)}
    ids = [i for i in soft_b if i in soft_a]
    both = sum(soft_a[i] and soft_b[i] for i in ids)
    only_b = sum(soft_b[i] and not soft_a[i] for i in ids)
    only_a = sum(soft_a[i] and not soft_b[i] for i in ids)
    n, k = only_a + only_b, min(only_a, only_b)
    p = min(1.0, 2 * sum(math.comb(n, j) for j in range(k + 1)) / 2**n) if n else 1.0
    return (f"{b.name} against {a.name} on {len(ids)} shared draws: soft {sum(soft_b[i] for i in ids)} "
            f"against {sum(soft_a[i] for i in ids)}; both {both}, only {b.name} {only_b}, only {a.name} "
            f"{only_a}; sign test p = {p:.3g}")


if __name__ == "__main__":
    args = sys.argv[1:]
    if args[:1] == ["--pair"]:
        print(paired(Path(args[1]), Path(args[2])))
    else:
        for arg in args:
            print(breakdown(Path(arg)))
