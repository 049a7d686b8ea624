"""The recording's Markdown documents: the run's configuration and its final metrics (no Rerun here)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from mjland.recording.entities import TIMELINE


def config_markdown(run_name: str, config_text: str) -> str:
    """The run's configuration (TOML) as a Markdown document that says how to fly it again."""
    return (f"# {run_name}: configuration\n\nmjland landing recording, timeline `{TIMELINE}` (s); "
            "re-run it with `mjland land --config config.toml`.\n\n"
            f"```toml\n{config_text.rstrip()}\n```\n")  # fmt: skip


def metrics_markdown(metrics: Mapping[str, Any]) -> str:
    """The final metrics as a Markdown document: every key, numbers to 4 significant digits."""
    rows: list[tuple[str, Any]] = []
    for key, value in metrics.items():
        if isinstance(value, Mapping):
            rows.extend((f"{key}.{k}", v) for k, v in value.items())
        else:
            rows.append((key, value))
    lines = "\n".join(f"| `{k}` | {_fmt(v)} |" for k, v in rows)
    return f"# Final metrics\n\n| key | value |\n|---|---|\n{lines}\n"


def _fmt(value: Any) -> str:
    if isinstance(value, float) and not isinstance(value, bool):
        return f"{value:.4g}"
    return str(value)
