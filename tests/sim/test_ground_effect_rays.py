"""The rotors' rays: the written-out ray over a level deck is mj_ray's answer, float for float."""

import mujoco
import numpy as np

from mjland.campaigns.sweep.conditions import CONDITIONS
from mjland.config import Config
from mjland.sim.scene import Scene
from mjland.sim.world import Part
from mjland.sim.world.ground_effect import LevelSurfaces, rotor_rays


class Crate(Part):
    """A user's box on the deck (a geom the rays can meet)."""

    def edit_spec(self, spec):
        deck = spec.body("deck")
        deck.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.3, 0.3, 0.2], pos=[0.16, 0.16, 0.25])


def _mj_rays(scene):
    m, d = scene.model, scene.data
    down = np.array([0.0, 0.0, -1.0])
    quad = scene.vehicle_body
    return [mujoco.mj_ray(m, d, d.site_xpos[s], down, None, 1, quad, None) for s in scene.rotor_sites]


def _random_poses(scene, rng, n):
    """Poses over the deck, over its edge and beyond it, below its top, tilted, with the deck heaved."""
    m, d = scene.model, scene.data
    f, heave = scene.ids.free_qpos, scene.ids.heave_qpos
    half = float(m.geom_size[scene.deck_geom][0])
    for i in range(n):
        x, y = rng.uniform(-1.3 * half, 1.3 * half, 2)
        if i % 4 == 0:  # straddling the edge: some rotors over the deck, some beyond it
            x = half + rng.uniform(-0.3, 0.3)
        z = rng.uniform(-0.3, 12.0)
        q = rng.normal(size=4) * np.array([4.0, 0.4, 0.4, 1.0])
        d.qpos[f : f + 3] = (x, y, z)
        d.qpos[f + 3 : f + 7] = q / np.linalg.norm(q)
        d.qpos[heave] = rng.uniform(-1.5, 1.5)
        mujoco.mj_kinematics(m, d)
        yield


def test_over_the_level_deck_the_rays_are_mj_rays_bit_for_bit():
    """2000 poses (over, straddling and beyond the deck's edge, under its top): every distance equal."""
    rng = np.random.default_rng(7)
    with Scene(Config()) as scene:
        assert LevelSurfaces.of(scene.model, scene.data, scene.vehicle_body) is not None
        cast = rotor_rays(scene)
        kinds = {"over": 0, "other": 0}
        half = scene.model.geom_size[scene.deck_geom]
        for _ in _random_poses(scene, rng, 2000):
            mine, theirs = cast(scene.model, scene.data), _mj_rays(scene)
            assert mine == theirs, (mine, theirs)
            deck = scene.data.geom_xpos[scene.deck_geom]
            sites = scene.data.site_xpos[list(scene.rotor_sites)]
            within = np.all(np.abs(sites[:, :2] - deck[:2]) <= half[:2])
            over = within and np.all(sites[:, 2] > deck[2] + half[2])
            kinds["over" if over else "other"] += 1
        assert kinds["over"] > 500 and kinds["other"] > 300, kinds  # both paths were exercised


def test_a_tilting_deck_or_a_users_geom_leaves_the_rays_to_mj_ray():
    """At sea the deck rolls and pitches; a crate on the deck is a surface too: mj_ray answers and sees it."""
    sea = Config().with_overrides(CONDITIONS["ss4_wind5_moderate"])
    with Scene(sea) as scene:
        assert LevelSurfaces.of(scene.model, scene.data, scene.vehicle_body) is None
    with Scene(Config(), parts=[Crate()]) as scene:
        assert LevelSurfaces.of(scene.model, scene.data, scene.vehicle_body) is None
        scene.reset(2.0, 0.0)
        cast = rotor_rays(scene)
        mine = cast(scene.model, scene.data)
        assert mine == _mj_rays(scene)
        over_crate = mine[0]  # the front-left rotor is above the crate's top (0.45 m over the deck surface)
        assert min(mine[1:]) - over_crate > 0.3, mine


def test_a_hover_in_ground_effect_reads_the_rotors_heights_over_the_deck():
    """Hovering 0.6 m over the deck (camera height), the truth's rotor heights are those of the discs."""
    with Scene(Config()) as scene:
        scene.reset(0.6, 0.0)
        for _ in range(20):
            scene.step(0.0)
        heights = scene.truth.rotor_heights_m
        assert np.all(np.isfinite(heights)) and np.all(heights > 0.3) and np.all(heights < 0.8)
