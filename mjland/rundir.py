"""A run's output folder: default naming and atomic writes (temporary file, then rename)."""

from __future__ import annotations

import json
import os
import tempfile
from datetime import datetime
from pathlib import Path

from mjland.config import ConfigError


def default_run_dir(root: Path, scheme: str, sensor: str) -> Path:
    """A new timestamped folder name under ``root`` (not created)."""
    stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
    base = root / f"{stamp}-{scheme}-{sensor}"
    path, i = base, 1
    while path.exists():
        path = Path(f"{base}-{i}")
        i += 1
    return path


def prepare_run_dir(path: Path) -> Path:
    """Create ``path`` (and parents); refuse a path that is a file."""
    if path.exists() and not path.is_dir():
        raise ConfigError(f"out: {path} exists and is not a folder; give a folder path")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"out: cannot create folder {path} ({exc.strerror})") from None
    return path


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` so a reader sees the old file or the whole new one."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json_atomic(path: Path, data: dict) -> None:
    """``write_atomic`` of pretty-printed JSON (NaN refused: metrics use null)."""
    write_atomic(path, json.dumps(data, indent=2, allow_nan=False) + "\n")
