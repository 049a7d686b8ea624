"""`mjland compare` on a shortened scenario: every Table I row, numbers from the runs, PNGs."""

import json
import struct
import subprocess
import sys

import pytest

from mjland.paper import EXTRA_ROWS, TABLE_I


@pytest.fixture(scope="module")
def compare_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("cmp") / "c"
    r = subprocess.run(
        [sys.executable, "-m", "mjland", "compare", "--quick", "--sensor", "synthetic", "--out", str(out),
         "--workers", "2"],
        capture_output=True, text=True, timeout=600,
    )
    assert r.returncode == 0, r.stderr
    return out


def test_table_has_every_row_for_every_scheme(compare_dir):
    tables = json.loads((compare_dir / "table.json").read_text())
    rows = tables["synthetic"]["affine"]["rows"]
    assert [r["key"] for r in rows] == [k for _, k, _, _ in TABLE_I] + [k for _, k in EXTRA_ROWS]
    for r in rows:
        assert set(r["ours"]) == {"ttac", "etac", "etc"}
        assert set(r["paper"]) == {"ttac", "etac", "etc"}
    md = (compare_dir / "table.md").read_text()
    for label, *_ in TABLE_I:
        assert label in md


def test_table_numbers_are_the_runs_own_metrics(compare_dir):
    t = json.loads((compare_dir / "table.json").read_text())["synthetic"]["affine"]
    for scheme, run_name in t["runs"].items():
        metrics = json.loads((compare_dir / "runs" / run_name / "metrics.json").read_text())
        for r in t["rows"]:
            assert r["ours"][scheme] == metrics[r["key"]], (scheme, r["key"])


def test_paper_columns_hold_table_one(compare_dir):
    t = json.loads((compare_dir / "table.json").read_text())["synthetic"]["affine"]
    by_key = {r["key"]: r["paper"] for r in t["rows"]}
    assert by_key["iterations"] == {"ttac": 1769, "etac": 1721, "etc": None}
    assert by_key["events_avoided"]["etac"] == 1146


@pytest.mark.parametrize("name", ["figure.png", "figure_events.png"])
def test_figures_are_valid_pngs_of_sensible_size(compare_dir, name):
    data = (compare_dir / name).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", data[16:24])  # IHDR
    assert 400 <= width <= 4000 and 400 <= height <= 4000, (width, height)
    assert len(data) > 20_000, "a figure with curves is more than a blank canvas"
