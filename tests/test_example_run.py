"""runs/example is current: re-flown from its own committed config, it gives its committed metrics.

Every key of metrics.json, at any depth, is compared exactly, apart from the wall-clock ones
(``mjland.results.metrics.TIMING_KEYS``). When the code moves on, regenerate it with
``mjland reproduce --only example`` (``mjland land --sensor vision --seed 1000 --out runs/example
--force``) and commit it.
"""

import json

import pytest

from mjland.campaigns.doc_tables import repo_root
from mjland.config import load_toml
from mjland.landing import land
from mjland.results.metrics import TIMING_KEYS

EXAMPLE = repo_root() / "runs" / "example"
_ABSENT = "<absent>"


def _drop_timing(value):
    if isinstance(value, dict):  # a timing key is timing at any depth (e.g. in to_touchdown)
        return {k: _drop_timing(v) for k, v in value.items() if k not in TIMING_KEYS}
    return value


def _differences(committed: dict, flown: dict, where: str = "") -> list[str]:
    out = []
    for key in sorted(committed.keys() | flown.keys()):
        a, b = committed.get(key, _ABSENT), flown.get(key, _ABSENT)
        if isinstance(a, dict) and isinstance(b, dict):
            out += _differences(a, b, f"{where}{key}.")
        elif a != b:
            out.append(f"{where}{key}: committed {a!r}, re-flown {b!r}")
    return out


@pytest.mark.render
@pytest.mark.slow
def test_runs_example_reflies_to_its_committed_metrics(tmp_path):
    out = tmp_path / "example"
    land(load_toml(EXAMPLE / "config.toml"), out_dir=out, record=True)  # as committed: with its recording
    committed = _drop_timing(json.loads((EXAMPLE / "metrics.json").read_text()))
    flown = _drop_timing(json.loads((out / "metrics.json").read_text()))
    assert committed["outcome"] == "touchdown"
    differ = _differences(committed, flown)
    assert not differ, "runs/example is stale (mjland reproduce --only example): " + "; ".join(differ)
