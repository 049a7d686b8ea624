"""The global mjcb_control slot: two Scenes in one process do not fight; foreign callbacks refused."""

import mujoco
import numpy as np
import pytest

from mjland.sim import ge_callback


def _run(scene, n, u):
    out = []
    for k in range(n):
        scene.step(u(k))
        out.append((scene.height_m, scene.ground_effect_factor))
    return np.array(out)


def test_two_scenes_stepped_alternately_equal_each_alone(make_scene):
    def u(k):
        return 0.3 * np.sin(0.1 * k)

    solo_on = _run(_reset(make_scene(), 0.4), 150, u)
    solo_off = _run(_reset(make_scene(ground_effect={"enabled": False}), 0.4), 150, u)
    a = _reset(make_scene(), 0.4)
    b = _reset(make_scene(ground_effect={"enabled": False}), 0.4)
    both_on, both_off = [], []
    for k in range(150):
        a.step(u(k))
        b.step(u(k))
        both_on.append((a.height_m, a.ground_effect_factor))
        both_off.append((b.height_m, b.ground_effect_factor))
    assert np.array_equal(np.array(both_on), solo_on)
    assert np.array_equal(np.array(both_off), solo_off)
    assert solo_on[:, 1].max() > 1.05 and np.all(solo_off[:, 1] == 1.0)  # they really differ


def _reset(scene, h0):
    scene.reset(h0, 0.0)
    return scene


def test_mujoco_passes_the_same_mjdata_object_to_the_callback(make_scene):
    s = make_scene()
    seen = []
    ge_callback.unregister(s.data)
    ge_callback.register(s.data, lambda m, d: seen.append((m is s.model, d is s.data)))
    try:
        s.step(0.0)
    finally:
        ge_callback.unregister(s.data)
        ge_callback.register(s.data, s._on_substep)
    assert seen == [(True, True)] * s.n_substeps


def test_slot_is_free_between_steps_so_models_compile_with_a_scene_open(make_scene):
    s = make_scene()
    s.step(0.0)
    assert mujoco.get_mjcb_control() is None
    mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='1'/></worldbody></mujoco>")
    s2 = make_scene()  # compiling the scene again while the first is open
    s2.step(0.0)
    s.step(0.0)


def test_foreign_callback_is_refused_not_replaced(make_scene):
    s = make_scene()

    def foreign(m, d):
        pass

    mujoco.set_mjcb_control(foreign)
    try:
        with pytest.raises(RuntimeError, match="set_mjcb_control"):
            s.step(0.0)
        assert mujoco.get_mjcb_control() is foreign
    finally:
        mujoco.set_mjcb_control(None)
    s.step(0.0)  # works again once the slot is free


def test_close_unregisters_and_is_idempotent(make_scene):
    n0 = ge_callback.active_count()
    s = make_scene()
    assert ge_callback.active_count() == n0 + 1
    s.close()
    s.close()
    assert ge_callback.active_count() == n0
    with pytest.raises(RuntimeError, match="closed"):
        s.step(0.0)


def test_context_manager_closes():
    from mjland.config import Config
    from mjland.sim.scene import Scene

    n0 = ge_callback.active_count()
    with Scene(Config()) as s:
        s.step(0.0)
        assert ge_callback.active_count() == n0 + 1
    assert ge_callback.active_count() == n0
