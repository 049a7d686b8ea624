"""What the command says of itself (--version, --help) and where it writes by default."""

import argparse
import importlib.metadata
import json

import pytest
from conftest import SHORT_LANDING_S

from mjland.cli import build_parser, main


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    (sub,) = (a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def test_version_is_the_installed_distributions(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out == f"mjland {importlib.metadata.version('mjland')}\n"


def test_every_workers_option_says_what_0_means():
    with_workers = {}
    for name, parser in _subcommands().items():
        for action in parser._actions:
            if "--workers" in action.option_strings:
                with_workers[name] = action.help or ""
    assert set(with_workers) == {"compare", "sweep"}
    for name, text in with_workers.items():
        assert "0 (the default) one per CPU core" in text, (name, text)
        assert "1 one after another in this process" in text, (name, text)


def test_land_writes_its_run_folder_under_the_current_folder(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["land", "--no-record", "--set", f"run.max_time_s={SHORT_LANDING_S}"]) == 0
    (run,) = (tmp_path / "runs").iterdir()
    assert json.loads((run / "metrics.json").read_text())["outcome"]
    assert f"run folder: runs/{run.name}" in capsys.readouterr().out
