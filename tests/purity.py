"""The import-purity check of the pure-numerics modules: what a fresh interpreter loads."""

import subprocess
import sys

HEAVY = ("mujoco", "rerun")


def heavy_imports(*modules: str) -> list[str]:
    """Which of MuJoCo and Rerun get imported, in a fresh interpreter, by importing ``modules``."""
    code = (
        f"import sys; import {', '.join(modules)}; "
        f"print(' '.join(m for m in {HEAVY!r} if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return out.stdout.split()
