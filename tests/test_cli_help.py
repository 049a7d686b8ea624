"""Where the command writes by default."""

import json

from mjland.cli import main


def test_land_writes_its_run_folder_under_the_current_folder(tmp_path, monkeypatch, short_landings, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["land", "--no-record"]) == 0
    (run,) = (tmp_path / "runs").iterdir()
    assert json.loads((run / "metrics.json").read_text())["outcome"]
    assert f"run folder: runs/{run.name}" in capsys.readouterr().out
