"""Loading the MJCF scene for a Scene: clear errors, optional textures, substeps per control step."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import mujoco
import numpy as np

from mjland.config import ConfigError
from mjland.errors import InputError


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


def load_model(
    path: str | Path,
    textures: bool = True,
    deck_texture: np.ndarray | None = None,
    edit: Callable[[mujoco.MjSpec], None] | None = None,
) -> mujoco.MjModel:
    """Compile the MJCF scene, with an error naming the file and what is wrong.

    ``textures=False`` swaps every file texture for an 8 x 8 flat one before
    compiling: nothing looks at the deck's 1024 x 1024 PNG when no camera renders, and
    decoding it is a visible share of a synthetic landing (docs/tuning.md). Physics are
    identical (textures are visual only; a test checks the bits). ``deck_texture`` (H x W grey
    or H x W x 3 RGB uint8) replaces the deck's image (``mjland.sim.deck_texture``). ``edit``
    changes the MjSpec before compiling (the at-sea joints and actuator dynamics,
    ``mjland.sim.at_sea``); without one the default model compiles as it always did.
    """
    p = Path(path)
    if not p.is_file():
        raise SceneModelError(
            f"scene.model_path: model file not found: {p} (the default, models/scene.xml, "
            "ships with mjland)"
        )
    try:
        if textures and deck_texture is None and edit is None:
            return mujoco.MjModel.from_xml_path(str(p))
        spec = mujoco.MjSpec.from_file(str(p))
        if not textures:
            flatten_file_textures(spec)
        if textures and deck_texture is not None:
            _set_deck_texture(spec, p, deck_texture)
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


def substeps_per_control(control_dt_s: float, timestep_s: float) -> int:
    """Physics substeps per control period; raises unless control_dt is a whole multiple."""
    n = round(control_dt_s / timestep_s)
    if n < 1 or abs(n * timestep_s - control_dt_s) > 1e-9 * max(control_dt_s, 1.0):
        raise ConfigError(
            f"scene.control_dt_s: {control_dt_s} s is not a whole multiple of the model's "
            f"physics timestep {timestep_s} s; use e.g. {max(n, 1) * timestep_s:g}"
        )
    return n
