"""Closed-loop MuJoCo landings from Table I's start on seeds never used for tuning (docs/tuning.md).

Table I's start: h0 = 5 m, v0 = +1 m/s, x_ref = -0.3, 35 dB synthetic sensor, heaving deck,
ground effect; deck and noise seeds 3000-3002 (tuning used 0-9). Each threshold sits near
the value measured on these seeds, with the margin and its reason stated.
"""

import numpy as np
import pytest

from mjland.campaigns.sweep.runner import run_sweep
from mjland.campaigns.sweep.spec import SweepSpec
from mjland.config import Config
from mjland.config.presets import load_preset
from mjland.landing import land
from mjland.results.metrics import SOFT_TOUCHDOWN_MPS, terminal_index

SEEDS = (3000, 3001, 3002)

pytestmark = pytest.mark.slow


def _config(scheme: str, seed: int, overrides: dict | None = None) -> Config:
    cfg = Config().with_overrides(overrides or {})
    return cfg.with_overrides({"run": {"scheme": scheme, "seed": seed}, "platform": {"seed": seed}})


@pytest.fixture(scope="module")
def landings():
    return {
        (scheme, seed): land(_config(scheme, seed), record=False)
        for scheme in ("ttac", "etac", "etc")
        for seed in SEEDS
    }


@pytest.mark.parametrize("scheme", ["ttac", "etac"])
@pytest.mark.parametrize("seed", SEEDS)
def test_ttac_and_etac_land_softly(landings, scheme, seed):
    """Measured (seeds 3000-3002): touchdown 0.0286-0.0300 m/s, RMSE 0.0057-0.0115, no rebound.

    The touchdown speed is the last descent at |x_ref| h with the gear 0.1 m below the camera,
    so it barely moves with the seed: 0.025-0.035 is +-0.005 around it. RMSE < 0.015: 30%
    above the worst measured (the noise realisation moves it), a tenth of ETC's.
    """
    r = landings[(scheme, seed)]
    m = r.metrics
    assert m["outcome"] == "touchdown" and m["soft"] is True, m["outcome"]
    assert 0.025 <= m["touchdown_speed_mps"] <= 0.035 < SOFT_TOUCHDOWN_MPS
    assert m["rebound_m"] < 0.01  # measured 0.0: the clearance never rises after 5 cm
    assert m["rmse_flow_last4s"] < 0.015
    k = terminal_index(r.trajectory["gear_clearance_m"], 0.05)
    assert m["iterations"] == k + 1 and m["to_touchdown"]["iterations"] == len(r.trajectory["t_s"])


@pytest.mark.parametrize("seed", SEEDS)
def test_etac_uses_fewer_events_than_ttac(landings, seed):
    """Measured: ETAC 617-636 adaptations and 818-847 solves to the terminal instant, TTAC 1214-1216
    of each (every step): ratios 0.51-0.52 and 0.67-0.70. Thresholds 0.6 and 0.8 leave 15% for
    the event sequence's swing between seeds and still fail a scheme that fires every other step.
    """
    etac, ttac = landings[("etac", seed)].metrics, landings[("ttac", seed)].metrics
    assert ttac["adaptation_events"] == ttac["iterations"] - 1  # every step with a previous one
    assert ttac["control_events"] == ttac["iterations"]
    assert etac["adaptation_events"] < 0.6 * ttac["adaptation_events"]
    assert etac["control_events"] < 0.8 * ttac["control_events"]
    assert etac["events_avoided"] > 0.3 * 2 * etac["iterations"]  # measured 0.39-0.41 of the potential


@pytest.mark.parametrize("seed", SEEDS)
def test_etc_without_adaptation_does_not_land(landings, seed):
    """Measured: ETC reaches 5 cm at 13.2 s and hovers there in ground effect to the 40 s limit
    (RMSE 0.134-0.139, 16 m/s of effort to the terminal instant). Thresholds: no touchdown, RMSE
    above 0.1 (ten times TTAC's and ETAC's), and at least 25 s spent without touching down.
    """
    r = landings[("etc", seed)]
    m = r.metrics
    assert m["outcome"] == "timeout" and m["touchdown_speed_mps"] is None and m["soft"] is False
    assert m["rmse_flow_last4s"] > 0.1
    clearance = r.trajectory["gear_clearance_m"]
    assert np.min(clearance) > 0.0 and m["sim_time_s"] - m["terminal_time_s"] > 25.0


def test_the_papers_law_from_table_one_start():
    """The paper's literal law (preset paper_law), ETAC on seeds 2000-2009 and TTAC on 2000.

    Which seed fails is not stable: the law amplifies perturbations of 1e-8 (a change of
    the synthetic sensor's ventral flows by that much turned seed 2002 from a 0.415 m
    rebound into a soft landing, docs/tuning.md; the deck-relative ventral flow of the
    open-architecture change moved seeds again), so the test holds the law's share of
    failures, not a seed. Measured on cf3334f: ETAC soft on 7 of the 10; seeds 2006-2008
    reach 5 cm, climb back 0.90, 0.39 and 0.56 m; solver faults 2-159 (the law drives the
    model to where the QP hits its iteration limit or its output bounds are infeasible);
    RMSE to the terminal instant 0.015-0.021 on nine, 0.173 on seed 2000 (soft, but its
    flow swings about x_ref over the last 4 s). Thresholds: at least 6 soft and 1 rebound
    above 0.3 m (the flag is at 0.1) of 10, RMSE below 0.03 on at least 8, TTAC's below 0.02.
    """
    preset = load_preset("paper_law")
    etac = {s: land(_config("etac", s, preset), record=False).metrics for s in range(2000, 2010)}
    assert sum(m["soft"] for m in etac.values()) >= 6
    rebounds = [m for m in etac.values() if m["rebound_m"] > 0.3]
    assert rebounds and all(m["rebounded"] is True and m["soft"] is False for m in rebounds)
    assert all(m["to_touchdown"]["iterations"] > m["iterations"] + 500 for m in rebounds)  # 5 s more
    assert sum(m["rmse_flow_last4s"] < 0.03 for m in etac.values()) >= 8
    assert sum(m["solver_faults"] > 0 for m in etac.values()) >= 8
    ttac = land(_config("ttac", 2000, preset), record=False).metrics
    assert ttac["soft"] is True and ttac["rmse_flow_last4s"] < 0.02


def test_a_rebounding_landing_is_not_soft_in_a_sweep_summary(tmp_path):
    """The paper law's ETAC on tuning seed 1 rebounds 0.41 m (measured): the sweep counts it, not as soft."""
    base = load_preset("paper_law")
    base["run"] = {"scheme": "etac", "seed": 1}
    base["platform"] = {"seed": 1}
    rows = run_sweep(SweepSpec(n=1, seed=0, base=base, vary={}), tmp_path / "s", workers=1, progress=False)
    assert rows[0]["outcome"] == "touchdown" and rows[0]["rebounded"] is True
    text = (tmp_path / "s" / "summary.md").read_text()
    assert "| etac | 1 | 0 | 0.0% " in text  # 1 landing, 0 soft
    assert "| touchdown 1 | 1 |" in text  # outcome touchdown, and 1 in the rebounds column
