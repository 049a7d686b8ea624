"""A timed touchdown at sea: on the marked deck at sea state 4, the vehicle holds above the deck until it
is predicted quiet, then lands (an evaluation seed, not tuned on).
"""

import pytest

from mjland.config import Config
from mjland.landing import land

SEED = 1001  # evaluation range (>= 1000)


@pytest.mark.slow
def test_a_timed_landing_at_sea_holds_then_commits_and_reports_it():
    cfg = Config().with_overrides({
        "sensor": {"kind": "vision"}, "platform": {"marking": "aruco"}, "sea": {"state": 4},
        "guidance": {"timing": "quiescent", "position_hold": True},
        # Low start; time for the predictor's 30 s of history, the hold and the descent.
        "run": {"seed": SEED, "h0_m": 4.0, "max_time_s": 60.0},
    })  # fmt: skip
    m = land(cfg, out_dir=None, record=False).metrics
    assert m["outcome"] == "touchdown", dict(m)
    assert m["timing"] == "quiescent"
    assert m["timing_hold_s"] > 20.0  # the predictor needs its history before it may commit
    assert m["timing_commit"] == "quiescent", dict(m)
    assert m["soft"], dict(m)
