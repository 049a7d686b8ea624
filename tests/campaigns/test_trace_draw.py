"""docs/trace_draw.py, the diagnosis the at-sea notes cite: it runs, and its columns say what they name."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _trace_draw():
    spec = importlib.util.spec_from_file_location("trace_draw", ROOT / "docs" / "trace_draw.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_a_synthetic_draw_is_traced_to_its_outcome(tmp_path, capsys):
    sweep = tmp_path / "one.toml"
    sweep.write_text(
        "[sweep]\nn = 2\nseed = 77\n\n[base.run]\nscheme = \"etac\"\n\n"
        "[base.sensor]\nkind = \"synthetic\"\n\n[vary]\nh0_m = { uniform = [3.0, 4.0] }\n"
    )
    rc = _trace_draw().main([str(sweep), "1", "--every", "100", "--set", "run.max_time_s=30"])
    out = capsys.readouterr().out.splitlines()
    assert rc == 0
    assert out[0].startswith("deck half extents ")
    assert out[1].split(" | ")[-2:] == ["xy m", "reason"]
    rows = [line.split(" | ") for line in out[2:-1]]
    assert len(rows) >= 3, out
    t = [float(r[0]) for r in rows]
    assert t == sorted(t) and t[1] - t[0] == 1.0  # every 100 steps of 0.01 s
    h = [float(r[1]) for r in rows]
    assert 3.0 - 0.5 < h[0] < 4.0 and h[-1] < h[0]  # the descent, from the draw's own start
    # The synthetic vehicle starts over the deck's centre and holds it in calm air.
    x, y = (float(v) for v in rows[0][9].split())
    assert abs(x) < 0.5 and abs(y) < 0.5
    assert out[-1].startswith("outcome touchdown") and "soft True" in out[-1]
