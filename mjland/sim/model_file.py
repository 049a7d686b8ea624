"""Loading the MJCF scene for a Scene: clear errors, optional textures, substeps per control step."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import mujoco
import numpy as np

from mjland.config import ConfigError
from mjland.errors import InputError
from mjland.sim.deck_marking import PAD_THICKNESS_M, PadLayout


class SceneModelError(InputError):
    """The scene's MJCF file is missing, malformed, or lacks a part mjland needs."""


def _no_log_file_in_cwd() -> None:
    """Stop MuJoCo appending its warnings to MUJOCO_LOG.TXT in the current folder.

    mjland turns the warnings that matter (an unstable state) into the run's "fault"
    outcome; a log file dropped wherever the user stands is litter. A log file the
    user configured elsewhere (``MjLogConfig.logfile``) is kept.
    """
    log_config = getattr(mujoco, "MjLogConfig", None)  # MuJoCo >= 3.4
    if log_config is None:
        return
    cfg = log_config.get()
    if cfg.logto_file and cfg.logfile == "MUJOCO_LOG.TXT":
        cfg.logto_file = False
        cfg.set()


_no_log_file_in_cwd()


DECK_TEXTURE = "deck_tex"
#: The landing pad's geom, texture and material (``add_pad``; only with a ``platform.marking``).
PAD_GEOM, PAD_TEXTURE, PAD_MATERIAL = "pad", "pad_tex", "pad_mat"


def load_model(
    path: str | Path,
    textures: bool = True,
    deck_texture: np.ndarray | None = None,
    edit: Callable[[mujoco.MjSpec], None] | None = None,
    marking: PadLayout | None = None,
    pad_image: np.ndarray | None = None,
) -> mujoco.MjModel:
    """Compile the MJCF scene, with an error naming the file and what is wrong.

    ``textures=False`` swaps every file texture for an 8 x 8 flat one before
    compiling: nothing looks at the deck's 1024 x 1024 PNG when no camera renders, and
    decoding it is a visible share of a synthetic landing (docs/tuning.md). Physics are
    identical (textures are visual only; a test checks the bits). ``deck_texture`` (H x W grey
    or H x W x 3 RGB uint8) replaces the deck's image (``mjland.sim.deck_texture``). ``edit``
    changes the MjSpec before compiling (the at-sea joints and actuator dynamics,
    ``mjland.sim.at_sea``); without one the default model compiles as it always did.
    ``marking`` lays that landing pad on the deck (``add_pad``; None: the unmarked deck),
    showing ``pad_image`` (``mjland.sim.deck_texture.pad_texture_for``) when ``textures``.
    """
    p = Path(path)
    if not p.is_file():
        raise SceneModelError(
            f"scene.model_path: model file not found: {p} (the default, models/scene.xml, "
            "ships with mjland)"
        )
    try:
        if textures and deck_texture is None and edit is None and marking is None:
            return mujoco.MjModel.from_xml_path(str(p))
        spec = mujoco.MjSpec.from_file(str(p))
        if not textures:
            flatten_file_textures(spec)
        if textures and deck_texture is not None:
            _set_deck_texture(spec, p, deck_texture)
        if marking is not None:
            add_pad(spec, marking, pad_image if textures else None)
        if edit is not None:
            edit(spec)
        return spec.compile()
    except ValueError as exc:
        raise SceneModelError(f"scene.model_path: could not load MJCF model {p}: {exc}") from None


def flatten_file_textures(spec: mujoco.MjSpec) -> mujoco.MjSpec:
    """Swap every texture read from a file for an 8 x 8 flat builtin (physics unchanged); returns ``spec``."""
    for tex in spec.textures:
        if tex.file:
            tex.file = ""
            tex.builtin = mujoco.mjtBuiltin.mjBUILTIN_FLAT
            tex.width = tex.height = 8
    return spec


def _set_deck_texture(spec: mujoco.MjSpec, path: Path, image: np.ndarray) -> None:
    tex = next((t for t in spec.textures if t.name == DECK_TEXTURE), None)
    if tex is None:
        raise SceneModelError(
            f"scene.model_path: {path} has no texture named {DECK_TEXTURE!r} for platform.texture"
        )
    rgb = np.asarray(image, dtype=np.uint8)
    if rgb.ndim == 2:
        rgb = np.repeat(rgb[:, :, None], 3, axis=2)
    tex.file = ""
    tex.nchannel = 3
    tex.height, tex.width = int(rgb.shape[0]), int(rgb.shape[1])
    tex.data = np.ascontiguousarray(rgb).tobytes()


def add_pad(
    spec: mujoco.MjSpec, layout: PadLayout, image: np.ndarray | None = None, deck_body: str = "deck",
    surface_site: str = "deck_surface",
) -> mujoco.MjSpec:
    """Lay ``layout``'s pad on the deck (in place; returns ``spec``): a thin box centred on the surface site.

    The box (``PAD_GEOM``, ``PAD_THICKNESS_M`` thick, its bottom on the deck's surface) rides
    on the deck body, so it heaves, rolls and pitches with it; it has no mass and collides
    with nothing. ``image`` (N x N uint8 grey, row 0 at pad +y: ``mjland.sim.deck_marking``)
    is its texture, once over its top face; None (no camera) gives it a plain material.
    """
    body = spec.body(deck_body)
    site = spec.site(surface_site)
    if body is None or site is None:
        raise SceneModelError(
            f"scene.model_path: platform.marking needs a body {deck_body!r} with a site {surface_site!r}"
        )
    if any(name is not None for name in (spec.geom(PAD_GEOM), spec.material(PAD_MATERIAL))):
        raise SceneModelError(f"scene.model_path: the model already has a {PAD_GEOM!r} geom or material")
    mat = spec.add_material(name=PAD_MATERIAL)
    mat.specular, mat.shininess, mat.reflectance = 0.0, 0.0, 0.0
    if image is not None:
        grey = np.asarray(image, dtype=np.uint8)
        if grey.ndim != 2 or grey.shape[0] != grey.shape[1]:
            raise ValueError(f"add_pad: the pad's image must be N x N grey, got {grey.shape}")
        tex = spec.add_texture(name=PAD_TEXTURE, type=mujoco.mjtTexture.mjTEXTURE_2D)
        tex.nchannel = 3  # MuJoCo's renderer uploads no 1-channel texture
        tex.height, tex.width = int(grey.shape[0]), int(grey.shape[1])
        tex.data = np.repeat(grey[:, :, None], 3, axis=2).tobytes()
        mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = PAD_TEXTURE
        mat.texrepeat = [1.0, 1.0]
        mat.texuniform = False
    half = 0.5 * PAD_THICKNESS_M
    x, y, z = (float(v) for v in site.pos)
    body.add_geom(
        name=PAD_GEOM, type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.5 * layout.side_m, 0.5 * layout.side_m, half],
        pos=[x, y, z + half], material=PAD_MATERIAL, contype=0, conaffinity=0, density=0.0, group=0,
    )
    return spec


def substeps_per_control(control_dt_s: float, timestep_s: float) -> int:
    """Physics substeps per control period; raises unless control_dt is a whole multiple."""
    n = round(control_dt_s / timestep_s)
    if n < 1 or abs(n * timestep_s - control_dt_s) > 1e-9 * max(control_dt_s, 1.0):
        raise ConfigError(
            f"scene.control_dt_s: {control_dt_s} s is not a whole multiple of the model's "
            f"physics timestep {timestep_s} s; use e.g. {max(n, 1) * timestep_s:g}"
        )
    return n
