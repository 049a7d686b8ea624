"""Configuration files: reading TOML tables, writing a resolved Config, resolving its paths."""

from __future__ import annotations

import tomllib
from pathlib import Path

from mjland.config.checks import ConfigError


def read_toml(path: str | Path, error: type[ConfigError] = ConfigError) -> dict:
    """The tables of a TOML file; ``error`` (one line, field ``config``) if missing or invalid."""
    p = Path(path)
    if not p.is_file():
        raise error(f"config: file not found: {p}")
    try:
        return tomllib.loads(p.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise error(f"config: {p} is not valid TOML ({exc})") from None


def dump_toml(config) -> str:
    """The complete resolved configuration as TOML text (re-loadable by ``load_toml``)."""
    import tomli_w

    return tomli_w.dumps(config.to_dict())


def resolve_path(path: str) -> Path:
    """A config path: as given if absolute or found from the current folder, else a shipped file.

    ``models/NAME`` names mjland's own file (``mjland.paths.MODELS_DIR``: the installed
    package data, or the repository's models/); any other relative path not found here names
    the file in the source tree if there is one, else stays as given (its error names it).
    """
    from mjland.paths import MODELS_DIR, REPO_ROOT

    p = Path(path)
    if p.is_absolute() or p.exists():
        return p
    if p.parts[:1] == ("models",):
        return MODELS_DIR.joinpath(*p.parts[1:])
    in_tree = REPO_ROOT / p
    return in_tree if in_tree.exists() else p
