"""Checks on written Rerun recordings that several test modules share."""

import subprocess
from pathlib import Path

from mjland.recording.replay import rerun_cli


def verify_rrd(rrd: Path) -> None:
    """Assert that the ``rerun`` binary of the installed rerun-sdk reads ``rrd`` end to end."""
    r = subprocess.run([*rerun_cli(), "rrd", "verify", str(rrd)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, f"rerun rrd verify failed: {r.stdout}\n{r.stderr}"
