"""How far a change moved the paper's Table I: two docs/compare/table.json side by side.

    git show eb63244:docs/compare/table.json > /tmp/table_before.json
    .venv/bin/python docs/compare_shift.py /tmp/table_before.json docs/compare/table.json \
        > docs/compare/shift_at_sea_vehicle.md

(eb63244: the last commit before the vehicle that holds at sea became the default.) Prints,
per sensor and scheme, each Table I metric before and after and the relative change; the
wall-clock rows (compute time per iteration) are left out: they measure the host.
"""

import json
import sys

SKIP = ("compute_time_per_iteration_s", "table_window")


def rows(table: dict):
    for sensor, blocks in table.items():
        for block, blk in blocks.items():
            if isinstance(blk, dict) and "rows" in blk:
                for r in blk["rows"]:
                    for scheme, v in r["ours"].items():
                        yield (sensor, block, scheme, r["key"]), (r["metric"], v)


def main(before_path: str, after_path: str) -> None:
    before = dict(rows(json.load(open(before_path))))
    after = dict(rows(json.load(open(after_path))))
    print("| sensor | dictionary | scheme | metric | before | after | change |")
    print("|---|---|---|---|---|---|---|")
    for key, (metric, new) in after.items():
        if key[3] in SKIP or key not in before:
            continue
        old = before[key][1]
        if isinstance(old, (int, float)) and isinstance(new, (int, float)) and not isinstance(old, bool):
            change = "0" if new == old else (f"{100 * (new - old) / abs(old):+.2g}%" if old else "new")
            print(f"| {key[0]} | {key[1]} | {key[2]} | {metric} | {old:.6g} | {new:.6g} | {change} |")
        elif old != new:
            print(f"| {key[0]} | {key[1]} | {key[2]} | {metric} | {old} | {new} | changed |")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
