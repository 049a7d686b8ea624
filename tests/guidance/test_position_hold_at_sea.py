"""The issue's check: at sea state 5 in a 10 m/s wind with moderate turbulence, on the marked deck, the
vision landing lands soft within 0.3 m of the pad centre (an evaluation seed, not tuned on).
"""

import pytest

from mjland.campaigns.sweep.conditions import CONDITIONS
from mjland.config import Config
from mjland.landing import land

SEED = 1003  # evaluation range (>= 1000); tuning used seeds 0-9


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=(
    "not met: a steady 10 m/s wind alone needs 29.7 deg of trim on this vehicle, past the soft "
    "criterion's 22.5 deg to the deck (docs/at_sea_results.md), and the trim turns the body-fixed "
    "camera's view off the pad (docs/guidance.md, 'Wired: the position hold in landings')"))
def test_ss5_wind10_lands_soft_within_0_3_m_of_the_pad_centre():
    o = {k: dict(v) for k, v in CONDITIONS["ss5_wind10"].items()}
    o["platform"] = {**o.get("platform", {}), "marking": "aruco"}
    o["guidance"] = {"position_hold": True}  # the hold over the pad (off by default)
    cfg = Config().with_overrides({**o, "sensor": {"kind": "vision"}, "run": {"seed": SEED}})
    m = land(cfg, out_dir=None, record=False).metrics
    assert m["soft"], dict(m)
    assert m["touchdown_offset_m"] <= 0.3, m["touchdown_offset_m"]
