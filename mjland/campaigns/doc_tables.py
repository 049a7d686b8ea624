"""Tables in the docs generated from the committed campaign artifacts, never typed.

A Markdown file marks a generated table with two comment lines::

    <!-- table: copy docs/sweeps/failsafe_losses/losses.md -->
    ...                                   (rewritten by ``refresh``)
    <!-- /table -->

Kinds: ``copy FILE [N]`` is the N-th Markdown table of FILE (from 1, default 1), as it is;
``ladder DIR...`` is the soft landings per scheme and condition of crossed sweeps (their
``results.csv``), one cell per condition with each sweep's count, in the order given
(e.g. the synthetic and the vision ladder side by side); ``campaigns DIR...`` is one row per
sweep (soft landings and their interval, impacts, the touchdown offset, the failures by first
reason); ``bench JSON...`` is the performance
table of ``mjland bench ... --json`` outputs (``docs/perf/*.json``): each figure as measured,
the ratios of figures measured side by side in the same run (what carries from host to host),
the target (docs/architecture.md, "Performance targets") and the host each JSON names (a JSON
missing under ``--root`` is read from the repository: ``mjland reproduce`` rebuilds no host
measurement); ``config`` is every configuration key with its default, allowed values and
meaning (``mjland.config.reference``: the keys' own declarations, not an artifact). Paths are
relative to the repository's root.

``python -m mjland.campaigns.doc_tables [--check] FILE...`` rewrites the blocks (``--check``:
exits 1 naming each block that differs, writing nothing). ``--root DIR`` reads the artifacts
under DIR instead of the repository's root, and ``--out DIR`` writes each FILE's regenerated
text to DIR/FILE, the FILE itself untouched (``mjland reproduce --quick`` regenerates the
docs' tables from its own artifacts this way).
"""

from __future__ import annotations

import csv
import json
import re
import sys
from pathlib import Path

from mjland.results.metrics import is_soft

_BLOCK = re.compile(r"(<!-- table: (?P<spec>[^>]*?) -->\n)(?P<body>.*?)(<!-- /table -->)", re.S)


def markdown_tables(text: str) -> list[str]:
    """The Markdown tables of ``text`` (runs of lines starting with ``|``), each with its trailing newline."""
    tables, cur = [], []
    for line in text.splitlines():
        if line.startswith("|"):
            cur.append(line)
        elif cur:
            tables.append("\n".join(cur) + "\n")
            cur = []
    if cur:
        tables.append("\n".join(cur) + "\n")
    return tables


def _typed(row: dict) -> dict:
    """A results.csv row with the fields ``is_soft`` reads as numbers and booleans."""
    out = dict(row)
    for k, v in row.items():
        if v in ("True", "False"):
            out[k] = v == "True"
        elif v == "":
            out[k] = None
        else:
            try:
                out[k] = float(v)
            except ValueError:
                pass
    return out


def results_rows(folder: Path) -> list[dict]:
    """A sweep folder's results.csv rows, numbers and booleans typed."""
    with open(folder / "results.csv", newline="") as f:
        return [_typed(r) for r in csv.DictReader(f)]


def ladder_table(folders: list[Path]) -> str:
    """Soft landings per scheme (rows) and condition (columns), one count per sweep in each cell."""
    data = [results_rows(f) for f in folders]
    schemes: list[str] = []
    conditions: list[str] = []
    for rows in data:
        for r in rows:
            for seq, key in ((schemes, "scheme"), (conditions, "condition")):
                if r[key] not in seq:
                    seq.append(r[key])
    lines = ["| scheme | " + " | ".join(conditions) + " |", "|---|" + "---|" * len(conditions)]
    for s in schemes:
        cells = []
        for c in conditions:
            counts = []
            for rows in data:
                rs = [r for r in rows if r["scheme"] == s and r["condition"] == c]
                counts.append(f"{sum(is_soft(r) for r in rs)}/{len(rs)}" if rs else "-")
            cells.append(", ".join(counts))
        lines.append(f"| {s} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def campaigns_table(folders: list[Path], names: list[str]) -> str:
    """One row per sweep: soft landings and their 95% interval, impacts, offset p50 / p90, why not soft."""
    from mjland.campaigns.sweep.matrix import cell

    lines = ["| campaign | soft / landings (95% CI) | impacts | touchdown offset p50 / p90 (m) | "
             "not soft, by first reason |", "|---|---|---|---|---|"]
    for folder, name in zip(folders, names, strict=True):
        c = cell(results_rows(folder))
        lo, hi = c["ci95"]
        off = "-" if c["offset_p50"] is None else f"{c['offset_p50']:.2f} / {c['offset_p90']:.2f}"
        why = ", ".join(f"{k} {v}" for k, v in c["failures"].items()) or "-"
        lines.append(f"| `{name}` | {c['soft']}/{c['n']} ({100 * lo:.0f}-{100 * hi:.0f}%) | "
                     f"{c['impacts']} | {off} | {why} |")
    return "\n".join(lines) + "\n"


def _g(x: float) -> str:
    """A measured figure with three significant digits (``0.0995``, ``46.0``, ``458``)."""
    return f"{x:#.3g}".rstrip(".") if abs(x) < 1000 else f"{x:.0f}"


def _bench_rows(d: dict) -> list[tuple[str, str, str, str]]:
    """(figure, measured, ratio in the same run, target) for every figure ``d`` holds."""
    rows = []

    def has(*keys: str) -> bool:
        return all(isinstance(d.get(k), int | float) and not isinstance(d.get(k), bool) for k in keys)

    if has("physics_step_us", "physics_step_us_min", "physics_step_us_max", "mujoco_only_step_us"):
        rows.append(("physics of one 0.01 s control step (5 substeps with the ground-effect hook, and the "
                     "inner loop), median over batches",
                     f"{_g(d['physics_step_us'])} us ({_g(d['physics_step_us_min'])}-"
                     f"{_g(d['physics_step_us_max'])}); bare `mj_step` {_g(d['mujoco_only_step_us'])} us",
                     f"{d['physics_step_us'] / d['mujoco_only_step_us']:.2f}x bare `mj_step` "
                     "(batches interleaved with it)",
                     "<= 3x bare `mj_step`"))
    if has("rtf_synthetic", "rtf_synthetic_min", "rtf_synthetic_max", "rtf_synthetic_runs"):
        rows.append((f"synthetic landing, sim s per wall s (no recording; median of "
                     f"{d['rtf_synthetic_runs']} cold landings)",
                     f"{_g(d['rtf_synthetic'])}x ({_g(d['rtf_synthetic_min'])}-{_g(d['rtf_synthetic_max'])})",
                     "-", ">= 50x"))
    if has("rtf_vision"):
        rows.append(("vision landing, sim s per wall s (rendering, flow and recording; one landing)",
                     f"{_g(d['rtf_vision'])}x", "-", "-"))
    # The at-sea vision landings fly without a recording: their reference is the calm landing
    # without one where the artifact has it (mjland.bench.landing), else the recorded one.
    calm_vision = "rtf_vision_no_record" if has("rtf_vision_no_record") else "rtf_vision"
    if calm_vision == "rtf_vision_no_record":
        rows.append(("vision landing, no recording (`rtf_vision_no_record`; the at-sea landings' reference)",
                     f"{_g(d['rtf_vision_no_record'])}x", "-", "-"))
    targets = {"rtf_synthetic_at_sea": ">= 0.8 of the calm landing's",
               "rtf_vision_at_sea": ">= 0.7 of the calm landing's"}
    for key, calm, what in (("rtf_synthetic_at_sea", "rtf_synthetic", "synthetic landing at sea"),
                            ("rtf_vision_at_sea", calm_vision, "vision landing at sea, no recording"),
                            ("rtf_vision_at_sea_camera", calm_vision, "vision landing at sea "
                             "with every camera imperfection, no recording")):  # fmt: skip
        if has(key, calm):
            hover = ("the settling hover's simulated seconds counted" if has("rtf_vision_no_record")
                     else "the 6 s settling hover's wall time included")  # fmt: skip
            ratio = f"{d[key] / d[calm]:.2f} of the calm landing's"
            measured = f"{_g(d[key])}x"
            alone = f"{key}_landing_only"
            if has(alone):  # the landing's own seconds over the same wall time, beside it
                measured += f" (the landing's seconds alone: {_g(d[alone])}x, {d[alone] / d[calm]:.2f})"
            rows.append((f"{what} (`{key}`; the at-sea target's condition, {hover})",
                         measured, ratio, targets.get(key, "-")))
    if has("env_steps_per_s_synthetic", "env_steps_per_s_vision", "env_step_batches"):
        syn, vis = d["env_steps_per_s_synthetic"], d["env_steps_per_s_vision"]
        batches = d["env_step_batches"]
        rows.append((f"`LandingEnv` steps per second (hover policy; median of {batches} batches)",
                     f"{syn:.0f} synthetic, {vis:.0f} vision", f"vision {vis / syn:.3f} of synthetic", "-"))
    if has("vision_peak_memory_mb", "vision_recording_mb"):
        rows.append(("peak memory of a vision landing / its recording",
                     f"{d['vision_peak_memory_mb']:.0f} MB / {d['vision_recording_mb']:.1f} MB", "-",
                     "<= 500 MB / <= 50 MB"))
    if has("etac_step_ms_median", "ttac_step_ms_median", "etc_step_ms_median"):
        rows.append(("controller time per step, median (the flows of one synthetic ETAC landing, replayed)",
                     f"ETAC {_g(d['etac_step_ms_median'])} ms, TTAC {_g(d['ttac_step_ms_median'])} ms, "
                     f"ETC {_g(d['etc_step_ms_median'])} ms",
                     f"ETAC {d['etac_step_ms_median'] / d['ttac_step_ms_median']:.2f} of TTAC's",
                     "ETAC <= 0.1 ms (paper: 1.68 ms)"))
    if has("cvxpy_step_ms_median", "speedup_vs_cvxpy", "speedup_etac_vs_cvxpy"):
        rows.append((f"the same MPC rebuilt in cvxpy each step ({d.get('cvxpy_steps_timed', '?')} steps)",
                     f"{_g(d['cvxpy_step_ms_median'])} ms",
                     f"TTAC {d['speedup_vs_cvxpy']:.0f}x faster, ETAC {d['speedup_etac_vs_cvxpy']:.0f}x",
                     ">= 20x faster"))
    rows += _vision_rows(d)
    return rows


def _vision_rows(d: dict) -> list[tuple[str, str, str, str]]:
    """The rows of ``mjland bench vision --json``: the flow estimate's accuracy and cost per frame."""
    raw = d.get("estimators")
    est: dict = raw if isinstance(raw, dict) else {}
    inertial, image = est.get("inertial"), est.get("image")
    rows = []
    if inertial and "standard" in inertial and "disturbed" in inertial:
        st, di = inertial["standard"], inertial["disturbed"]
        rows.append((f"flow estimate, inertial (default), standard descent / disturbed descent, "
                     f"{d.get('resolution', '?')}",
                     f"{st['flow_snr_db']:.1f} dB, lag {st['flow_lag_ms']:.1f} ms / "
                     f"{di['flow_snr_db']:.1f} dB, lag {di['flow_lag_ms']:.1f} ms", "-",
                     ">= 40 dB, lag <= 20 ms"))
        tex: dict[str, float] = inertial.get("textures") or {}
        if tex:
            lo, hi = min(tex, key=lambda k: tex[k]), max(tex, key=lambda k: tex[k])
            rows.append(("flow estimate, inertial, standard descent on every deck texture family",
                         f"{tex[lo]:.1f} dB ({lo}) to {tex[hi]:.1f} dB ({hi})", "-",
                         ">= 35 dB per family"))
        if image and "standard" in image:
            im = image["standard"]
            rows.append(("flow estimate, image-only estimator, standard descent",
                         f"{im['flow_snr_db']:.1f} dB, lag {im['flow_lag_ms']:.1f} ms",
                         f"{st['flow_snr_db'] - im['flow_snr_db']:.1f} dB below the inertial", "-"))
        if isinstance(d.get("render_ms"), int | float):
            rows.append(("flow estimator per frame (inertial, standard descent) and the render",
                         f"{_g(st['flow_ms'])} ms; render {_g(d['render_ms'])} ms",
                         f"render {d['render_ms'] / st['flow_ms']:.2f} of the estimator's",
                         "estimator <= 2 ms"))
    table = {r.get("disturbance"): r for r in d.get("disturbances") or [] if isinstance(r, dict)}
    if "none" in table:
        none = table["none"]["standard_snr_db"]
        camera_rows = ("pixel noise", "lighting", "exposure", "dropped frames")
        camera = [r["standard_snr_db"] for k, r in table.items()
                  if isinstance(k, str) and k.startswith(camera_rows)]
        worst = max((none - x for x in camera), default=None)
        parts = [f"camera noise, lighting, drops: within {worst:.1f} dB"] if worst is not None else []
        named = (("IMU noise (MPU-6000)", "MPU-6000 IMU", "standard"),
                 ("latency 30 ms", "30 ms latency", "standard"),
                 ("latency 30 ms, compensated (sensor.latency_compensation_s = 0.03)", "compensated",
                  "standard"),
                 ("deck tilted 4 / 3 deg, normal from gravity", "deck tilted 4 / 3 deg, normal from gravity",
                  "disturbed"),
                 ("deck tilted 4 / 3 deg, normal from homography", "from the images",
                  "disturbed"))  # fmt: skip
        for key, label, descent in named:
            if key in table:
                r = table[key]
                parts.append(f"{label} {r[descent + '_snr_db']:.1f} dB / {r[descent + '_lag_ms']:.0f} ms")
        rows.append(("flow estimate under disturbances (inertial; SNR / lag, standard descent, the tilted "
                     "deck's disturbed)", "; ".join(parts), f"none: {none:.1f} dB", ">= 40 dB, lag <= 20 ms"))
    return rows


def bench_table(files: list[Path], names: list[str]) -> str:
    """The performance table of ``mjland bench ... --json`` outputs, one host line per file."""
    lines = ["| figure | measured | ratio, side by side in the same run | target |", "|---|---|---|---|"]
    hosts = []
    for f, name in zip(files, names, strict=True):
        d = json.loads(f.read_text())
        rows = _bench_rows(d)
        if not rows:
            raise ValueError(f"table 'bench': {name} holds no figure of `mjland bench ... --json`")
        lines += [f"| {a} | {b} | {c} | {t} |" for a, b, c, t in rows]
        host = d.get("machine") or d.get("host")
        hosts.append(f"{name}: {host}" if host else f"{name}: no host recorded")
    lines.append("| host | " + "; ".join(hosts) + " | - | - |")
    return "\n".join(lines) + "\n"


def render(spec: str, root: Path) -> str:
    """The table a marker's ``spec`` names (module docstring)."""
    kind, *args = spec.split()
    if kind == "copy" and args:
        text = (root / args[0]).read_text()
        n = int(args[1]) if len(args) > 1 else 1
        tables = markdown_tables(text)
        if not 1 <= n <= len(tables):
            raise ValueError(f"table {spec!r}: {args[0]} has {len(tables)} tables")
        return tables[n - 1]
    if kind == "ladder" and args:
        return ladder_table([root / a for a in args])
    if kind == "bench" and args:
        # Host measurements, which `mjland reproduce` does not rebuild: under another --root
        # (its --quick copy) a JSON that root lacks is the repository's own.
        return bench_table([root / a if (root / a).exists() else repo_root() / a for a in args], args)
    if kind == "campaigns" and args:
        return campaigns_table([root / a for a in args], [Path(a).name for a in args])
    if kind == "config" and not args:
        from mjland.config import Config
        from mjland.config.reference import markdown_table

        return markdown_table(Config())
    kinds = "'copy FILE [N]', 'ladder DIR...', 'campaigns DIR...', 'bench JSON...' or 'config'"
    raise ValueError(f"table {spec!r}: expected {kinds}")


def refresh(text: str, root: Path) -> tuple[str, list[str]]:
    """``text`` with every marked block regenerated, and the specs of the blocks that changed."""
    changed: list[str] = []

    def one(m: re.Match) -> str:
        body = render(m["spec"], root)
        if body != m["body"]:
            changed.append(m["spec"])
        return m.group(1) + body + m.group(4)

    return _BLOCK.sub(one, text), changed


def repo_root() -> Path:
    """The repository's root (where the docs and the campaign artifacts live)."""
    return Path(__file__).resolve().parents[2]


def main(argv: list[str] | None = None) -> int:
    """``python -m mjland.campaigns.doc_tables [--check] [--root DIR] [--out DIR] FILE...``."""
    import argparse

    p = argparse.ArgumentParser(prog="python -m mjland.campaigns.doc_tables",
                                description="Regenerate the docs' marked tables from their artifacts.")
    p.add_argument("--check", action="store_true", help="exit 1 naming each stale block, write nothing")
    p.add_argument("--root", type=Path, default=None,
                   help="where the tables' artifacts are read (default: the repository's root)")
    p.add_argument("--out", type=Path, default=None,
                   help="write each FILE's regenerated text to DIR/FILE, leaving FILE as it is")
    p.add_argument("files", nargs="+", type=Path, metavar="FILE")
    args = p.parse_args(sys.argv[1:] if argv is None else argv)
    root = args.root if args.root is not None else repo_root()
    stale = 0
    for f in args.files:
        new, changed = refresh(f.read_text(), root)
        for spec in changed:
            print(f"{f}: table '{spec}' differs from its artifact")
        stale += len(changed)
        if args.check:
            continue
        if args.out is not None:
            target = args.out / (f.name if f.is_absolute() else f)
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_text(new)
        elif changed:
            f.write_text(new)
    return 1 if (args.check and stale) else 0


if __name__ == "__main__":
    raise SystemExit(main())


__all__ = ["bench_table", "ladder_table", "main", "markdown_tables", "refresh", "render", "repo_root",
           "results_rows"]
