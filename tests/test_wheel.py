"""mjland as a user installs it: a wheel built from the tree, a new virtual environment, a landing elsewhere.

The wheel is built as ``python -m build`` builds it (an sdist, then the wheel from the sdist,
each in an isolated build environment), from a copy of the files a build reads, so that the
checkout gains no ``build/`` or ``mjland.egg-info``. The new environment sees the current
one's site-packages through a ``.pth`` file (MuJoCo, NumPy ... are not downloaded again) and
gets only mjland from the wheel (``--no-deps``); it must import that mjland, not the
checkout's editable one, and find the scene and the Koopman models in it.
"""

import importlib.util
import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tarfile
import venv
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

# What a landing reads from models/ (pyproject.toml's package-data of mjland._models).
MODEL_FILES = ("scene.xml", "platform.xml", "quadrotor.xml", "deck_texture.png", "koopman_affine.npz",
               "koopman_affine.json", "koopman_paper.npz", "koopman_paper.json")  # fmt: skip


def _run(argv, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    r = subprocess.run([str(a) for a in argv], cwd=cwd, env=env, capture_output=True, text=True,
                       timeout=timeout)  # fmt: skip
    assert r.returncode == 0, f"{argv}: exit {r.returncode}\n{r.stdout}\n{r.stderr}"
    return r


def _build(tmp: Path) -> Path:
    """The wheel, built from a copy of the tree as `python -m build` builds it; returns its path."""
    assert importlib.util.find_spec("build") is not None, "the wheel test needs `build` (the test extra)"
    src = tmp / "src"
    src.mkdir()
    for name in ("pyproject.toml", "setup.py", "README.md"):
        shutil.copy2(ROOT / name, src / name)
    for name in ("mjland", "models"):  # models/ whole: the package data must choose its files
        shutil.copytree(ROOT / name, src / name, ignore=shutil.ignore_patterns("__pycache__"))
    dist = tmp / "dist"
    _run([sys.executable, "-m", "build", "--outdir", dist, src], cwd=tmp, timeout=600)
    (sdist,) = dist.glob("mjland-*.tar.gz")
    (wheel,) = dist.glob("mjland-*.whl")
    with tarfile.open(sdist) as t:
        in_sdist = {Path(n).relative_to(Path(n).parts[0]).as_posix() for n in t.getnames() if "/" in n}
    assert {f"models/{f}" for f in MODEL_FILES} <= in_sdist
    with zipfile.ZipFile(wheel) as z:
        shipped = {n.removeprefix("mjland/_models/") for n in z.namelist() if n.startswith("mjland/_models/")}
    assert shipped == set(MODEL_FILES), shipped  # and not the training data (models/*_data.npz)
    return wheel


def _environment(tmp: Path, wheel: Path) -> Path:
    """A new virtual environment holding the wheel's mjland over the current site-packages; its bin/."""
    env_dir = tmp / "venv"
    venv.create(env_dir, with_pip=False)
    python = env_dir / "bin" / "python"
    new_site = Path(_run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                         cwd=tmp).stdout.strip())  # fmt: skip
    here = {sysconfig.get_paths()[k] for k in ("purelib", "platlib")}
    # After the new site-packages on sys.path; a path line of a .pth adds the folder only, so the
    # current environment's editable-install hook (its own .pth there) is not run.
    (new_site / "_current_environment.pth").write_text("".join(f"{p}\n" for p in sorted(here)))
    _run([sys.executable, "-m", "pip", "--python", python, "install", "--no-deps", "--no-index",
          "--disable-pip-version-check", wheel], cwd=tmp)  # fmt: skip
    return env_dir / "bin"


@pytest.mark.slow
def test_the_wheel_installs_and_lands_from_another_folder(tmp_path):
    wheel = _build(tmp_path)
    bin_dir = _environment(tmp_path, wheel)
    work = tmp_path / "elsewhere"
    work.mkdir()

    where = _run([bin_dir / "python", "-c",
                  "import mjland, mjland.paths as p; print(mjland.__file__); print(p.MODELS_DIR)"],
                 cwd=work).stdout.split()  # fmt: skip
    package, models = (Path(w).resolve() for w in where)
    assert package.is_relative_to(bin_dir.parent.resolve()), package  # the wheel's, not the checkout's
    assert models == package.parent / "_models", models  # the installed package data
    version = _run([bin_dir / "mjland", "--version"], cwd=work).stdout.strip()
    assert version == f"mjland {wheel.name.split('-')[1]}"

    out = _run([bin_dir / "mjland", "land", "--no-record"], cwd=work).stdout
    (run,) = (work / "runs").iterdir()  # under the folder it was run from
    assert f"run folder: {Path('runs') / run.name}" in out
    metrics = json.loads((run / "metrics.json").read_text())
    assert metrics["outcome"] == "touchdown", metrics["outcome"]
    assert sorted(p.name for p in work.iterdir()) == ["runs"]  # nothing else written here
