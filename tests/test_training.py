"""Training data from the sim and the shipped default Koopman models."""

import json

import numpy as np
import pytest
from tolerances import MODEL_REGEN

from mjland.config import Config
from mjland.koopman.edmd import KoopmanModel
from mjland.training import (
    DEFAULT_DICTIONARIES,
    TrainingData,
    TrainingSpec,
    default_model_path,
    fit_model,
    generate_data,
    prediction_error,
    train,
)

# Held-out one-step RMSE measured for the shipped models: 0.01535 1/s (both
# dictionaries), persistence (x_{k+1} = x_k) 0.02112 1/s. The bound keeps ~10% margin.
ONE_STEP_RMSE_BOUND = 0.017


@pytest.fixture(scope="module")
def default_data():
    return generate_data(TrainingSpec())


@pytest.mark.parametrize("name", DEFAULT_DICTIONARIES)
def test_regenerating_with_the_default_seed_reproduces_the_shipped_model(default_data, name):
    shipped = KoopmanModel.load(default_model_path(name), observables=name, dt_s=0.01)
    fresh = fit_model(default_data, name)
    hint = "the sim changed since the model was shipped: regenerate with `python -m mjland.training`"
    np.testing.assert_allclose(fresh.A, shipped.A, rtol=0, atol=MODEL_REGEN, err_msg=hint)
    np.testing.assert_allclose(fresh.B, shipped.B, rtol=0, atol=MODEL_REGEN, err_msg=hint)
    assert fresh.meta["n_samples_kept"] == shipped.meta["n_samples_kept"]
    assert shipped.meta["spec"] == {**TrainingSpec().__dict__}


@pytest.mark.parametrize("name", DEFAULT_DICTIONARIES)
def test_held_out_one_step_error_is_bounded_and_beats_persistence(default_data, name):
    model = fit_model(default_data, name)
    err = prediction_error(model, default_data.subset(default_data.heldout))
    assert err.n_one_step > 1000 and err.n_horizon > 500
    assert err.one_step_rmse < ONE_STEP_RMSE_BOUND
    assert err.one_step_rmse < 0.8 * err.persistence_one_step_rmse
    # 50 steps open loop with random +-5 m/s^2 input and the height unobserved:
    # measured 0.32 1/s; it must at least stay finite and below the flow range.
    assert np.isfinite(err.horizon_rmse) and err.horizon_rmse < 1.0


def test_training_world_is_a_still_deck_without_ground_effect(default_data):
    cfg = default_data.config
    assert cfg["platform"]["profile"] == "still"
    assert cfg["ground_effect"]["enabled"] is False


def test_data_leaving_the_valid_region_is_cut(default_data):
    d = default_data
    bounds = Config().mpc
    assert np.all(np.isfinite(d.x)) and np.all(np.isfinite(d.x_next))
    assert np.all((d.x >= bounds.x_min) & (d.x <= bounds.x_max))
    assert np.all((d.x_next >= bounds.x_min) & (d.x_next <= bounds.x_max))
    assert np.all((d.u >= bounds.u_min_mps2) & (d.u <= bounds.u_max_mps2))
    counts = np.bincount(d.trajectory)
    assert counts.max() == 150 and counts.min() < 150  # some trajectories were cut short
    for traj in np.unique(d.trajectory):  # a cut keeps a prefix: steps 0..n-1, no gaps
        steps = d.step[d.trajectory == traj]
        np.testing.assert_array_equal(steps, np.arange(steps.size))
        # Consecutive samples chain: x_{k+1} of one is x_k of the next.
        idx = np.flatnonzero(d.trajectory == traj)
        np.testing.assert_array_equal(d.x_next[idx[:-1]], d.x[idx[1:]])


def test_train_writes_model_and_data_and_reports(tmp_path):
    out = tmp_path / "small.npz"
    report = train(out, seed=3, observables="paper", n_trajectories=6, n_samples=40, n_heldout=3)
    model = KoopmanModel.load(out, observables="paper", dt_s=0.01)
    assert model.meta["spec"]["seed"] == 3 and model.meta["n_samples_kept"] == report.n_samples_kept
    data = TrainingData.load(tmp_path / "small_data.npz")
    assert data.spec.n_trajectories == 6 and data.config["platform"]["profile"] == "still"
    assert np.count_nonzero(~data.heldout) == report.n_samples_kept
    text = str(report)
    assert "one-step RMSE (held-out)" in text and "50-step open-loop RMSE" in text
    assert f"{report.one_step_rmse:.3e}" in text
    meta = json.loads((tmp_path / "small.json").read_text())
    assert meta["observables"] == "paper"


def test_same_seed_same_data_other_seed_other_data():
    spec = TrainingSpec(n_trajectories=3, n_samples=20, n_heldout=0)
    a, b = generate_data(spec), generate_data(spec)
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.u, b.u)
    c = generate_data(TrainingSpec(seed=1, n_trajectories=3, n_samples=20, n_heldout=0))
    assert not np.array_equal(a.u[:20], c.u[:20])


def test_unknown_dictionary_fails_before_simulating(tmp_path):
    with pytest.raises(ValueError, match="unknown dictionary 'cubic'"):
        train(tmp_path / "m.npz", observables="cubic")
    assert not (tmp_path / "m.npz").exists()


def test_bad_spec_is_refused():
    with pytest.raises(ValueError, match="training.n_samples"):
        TrainingSpec(n_samples=0)
    with pytest.raises(ValueError, match="training.h0_min_m"):
        TrainingSpec(h0_min_m=5.0, h0_max_m=1.0)
