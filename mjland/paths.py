"""Where mjland's shipped files live (models, default Koopman model, example run)."""

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
MODELS_DIR = REPO_ROOT / "models"
SCENE_XML = MODELS_DIR / "scene.xml"
RUNS_DIR = REPO_ROOT / "runs"
