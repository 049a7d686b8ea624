"""Where mjland's shipped files live, and where its run folders go.

The scene (scene.xml, its includes, the deck texture) and the shipped Koopman models live in
the repository's top-level models/. A wheel or an sdist carries those files as the package data
``mjland._models`` (setup.py maps models/ to it), found here with importlib.resources; an
editable install or a source tree on sys.path has no such package, and the repository's
models/ is used. Run folders go under ``./runs`` of the folder mjland is run from.
"""

from importlib import resources
from pathlib import Path

#: The source tree's root (a clone: an editable install, or the tree on sys.path).
REPO_ROOT = Path(__file__).resolve().parent.parent


def _models_dir() -> Path:
    """The installed ``mjland._models`` folder when it holds the scene, else the repository's models/."""
    try:
        scene = resources.files("mjland._models").joinpath("scene.xml")
    except ModuleNotFoundError:
        return REPO_ROOT / "models"
    # Wheels install unzipped: the resource is a file on disk (MuJoCo reads paths, not streams).
    if isinstance(scene, Path) and scene.is_file():
        return scene.parent
    return REPO_ROOT / "models"


MODELS_DIR = _models_dir()
SCENE_XML = MODELS_DIR / "scene.xml"
#: Relative: a run folder goes under the current working folder when it is written.
RUNS_DIR = Path("runs")
