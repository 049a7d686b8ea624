"""``mjland reproduce``: every committed artifact rebuilt from the command written beside it.

``plan(root)`` is pure: the ordered steps, each a name (what ``--only`` takes), the command
as written beside its artifact (an argv starting with ``mjland`` or ``python``) and the
artifact's paths. ``run_steps`` runs them in the repository's root, stopping at the first
that fails. The steps, in order (the doc tables last: they are generated from the others):

1. every ``docs/sweeps/NAME.toml``, by name: the ``mjland sweep --config docs/sweeps/NAME.toml
   --out docs/sweeps/NAME ...`` of its header comment (a ``nice -n N`` before it is left out:
   run ``nice mjland reproduce`` for that). A toml without that line, with two of them, or
   whose line names another file or folder is an error naming the toml. A sweep folder that
   still holds the ``results/`` of an earlier run of the same sweep resumes from them (the
   sweep's own behaviour, ``mjland.campaigns.sweep.runner``): delete ``results/`` to re-fly;
2. ``compare``: ``mjland compare --out docs/compare --workers 2`` (README, "Results");
3. ``example``: ``mjland land --sensor vision --seed 1000 --out runs/example --force``;
4. ``at_sea_lag``: ``python docs/at_sea_lag.py > docs/at_sea_lag.txt`` (48 synthetic landings);
   ``vision_camera_faults``: ``python docs/vision_camera_faults.py > docs/vision_camera_faults.md``
   (7 vision landings);
5. ``vision_methods``: docs/vision.md's ``python -c "from mjland.bench.vision import
   compare_methods; print(compare_methods('docs/vision_methods.png'))"`` (about a minute);
6. ``doc_tables``: ``python -m mjland.campaigns.doc_tables README.md docs/*.md``.

``quick`` (``--quick``): the same steps into a folder of their own, laid out as the repository
(``Q/docs/sweeps/NAME``, ``Q/docs/compare``, ...), the committed artifacts untouched: each
sweep with ``--n 2`` (its own ``--workers``), compare with its ``--quick``, and the doc tables
regenerated from Q's artifacts into copies under Q (``doc_tables --root Q --out Q``).

Not included, and why:

- ``docs/at_sea_figures.py`` (cheap and deterministic) and ``docs/baselines_tuning.py``:
  they print to the console and their figures are typed into docs/at_sea.md and
  docs/baselines.md; no file holds their output, so there is nothing to rebuild (commit
  their output beside them, as docs/at_sea_lag.txt is, to bring them in);
- ``docs/sweep_breakdown.py``: the same, an analysis of the committed sweeps printed to the
  console;
- ``docs/perf/side_by_side.py``: wall-clock timings of two source trees, host-dependent, no
  committed output; ``docs/perf/bit_identity.py``: a before/after check of a change (save,
  then compare), no artifact;
- ``docs/replay_screenshot.cjs`` (``docs/replay_example.png``): needs Node, playwright-core
  and Chromium, renders WebGL in software and waits a wall-clock time for the recording to
  load: neither cheap nor deterministic.
"""

from __future__ import annotations

import os
import shlex
import subprocess
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from mjland.errors import InputError

#: ``--n`` of each sweep under ``--quick``.
QUICK_N = 2

COMPARE = ("mjland", "compare", "--out", "docs/compare", "--workers", "2")
EXAMPLE = ("mjland", "land", "--sensor", "vision", "--seed", "1000", "--out", "runs/example", "--force")
AT_SEA_LAG = ("python", "docs/at_sea_lag.py")
CAMERA_FAULTS = ("python", "docs/vision_camera_faults.py")
VISION_METHODS_PNG = "docs/vision_methods.png"
DOC_TABLES = ("python", "-m", "mjland.campaigns.doc_tables")


class ReproduceError(InputError):
    """A committed artifact's command cannot be read, or ``--only`` names no step: exit status 2."""


@dataclass(frozen=True)
class Step:
    """One artifact and the command that rebuilds it (run in the repository's root)."""

    name: str
    argv: tuple[str, ...]
    artifacts: tuple[Path, ...]
    #: The file the command's standard output goes to (``> FILE``), else None.
    stdout: Path | None = None
    #: Notes printed before it runs (e.g. that a sweep resumes).
    notes: tuple[str, ...] = ()

    def command(self) -> str:
        """The command as a shell line (as the docs write it: a word with spaces in double quotes)."""
        line = " ".join(_shell_word(w) for w in self.argv)
        return f"{line} > {_shell_word(str(self.stdout))}" if self.stdout is not None else line


def _shell_word(word: str) -> str:
    """``word`` quoted for a POSIX shell, in double quotes where they need no escape."""
    if word and not any(c in word for c in '"$`\\!') and shlex.quote(word) != word:
        return f'"{word}"'
    return shlex.quote(word)


def default_root() -> Path:
    """The repository's root: where the docs, their artifacts and the commands' paths live."""
    from mjland.campaigns.doc_tables import repo_root

    return repo_root()


def _vision_methods_argv(png: str) -> tuple[str, ...]:
    code = f"from mjland.bench.vision import compare_methods; print(compare_methods({png!r}))"
    return ("python", "-c", code)


def sweep_command(toml: Path, root: Path) -> tuple[str, ...]:
    """The ``mjland sweep ...`` argv of a sweep file's header comment, checked against the file."""
    rel = toml.relative_to(root).as_posix()
    name = toml.stem
    found = []
    for line in toml.read_text().splitlines():
        text = line.strip()
        if not text.startswith("#") or "mjland sweep" not in text:
            continue
        try:
            words = shlex.split(text.lstrip("#"))
        except ValueError as exc:
            raise ReproduceError(f"{rel}: its command line does not parse ({exc}): {text!r}") from None
        while words[:1] == ["nice"]:  # a scheduling prefix: `nice mjland reproduce` does that
            words = words[3:] if words[1:2] == ["-n"] else words[1:]
        if words[:2] != ["mjland", "sweep"]:
            raise ReproduceError(f"{rel}: expected the line to start with 'mjland sweep', got {text!r}")
        found.append(tuple(words))
    if not found:
        raise ReproduceError(f"{rel}: no command line in its header (expected a comment line "
                             f"'# mjland sweep --config {rel} --out docs/sweeps/{name} --workers N')")
    if len(found) > 1:
        raise ReproduceError(f"{rel}: {len(found)} 'mjland sweep' command lines in its comments; keep one")
    argv = found[0]
    for opt, want in (("--config", rel), ("--out", f"docs/sweeps/{name}")):
        got = _option(argv, opt)
        if got != want:
            raise ReproduceError(f"{rel}: its command's {opt} is {got!r}, expected {want!r}")
    for opt in ("--n", "--seed"):  # the file says n and seed: a command overriding them is not the file's
        if _option(argv, opt) is not None:
            raise ReproduceError(f"{rel}: its command sets {opt}; the file's [sweep] says it")
    return argv


def _option(argv: Sequence[str], opt: str) -> str | None:
    for i, word in enumerate(argv):
        if word == opt and i + 1 < len(argv):
            return argv[i + 1]
        if word.startswith(opt + "="):
            return word.split("=", 1)[1]
    return None


def _with_option(argv: tuple[str, ...], opt: str, value: str) -> tuple[str, ...]:
    """``argv`` with ``opt``'s value replaced (appended if absent)."""
    out = list(argv)
    for i, word in enumerate(out):
        if word == opt and i + 1 < len(out):
            out[i + 1] = value
            return tuple(out)
        if word.startswith(opt + "="):
            out[i] = f"{opt}={value}"
            return tuple(out)
    return (*out, opt, value)


def plan(root: Path | None = None, quick_dir: Path | None = None) -> list[Step]:
    """The ordered steps that rebuild every committed artifact under ``root``.

    ``quick_dir``: the ``--quick`` steps instead, writing under ``quick_dir`` (module docstring).
    Raises ``ReproduceError`` naming a sweep file whose command cannot be read.
    """
    root = Path(root) if root is not None else default_root()
    if quick_dir is not None:  # the commands run in root
        quick_dir = Path(os.path.abspath(quick_dir))
    sweeps_dir = root / "docs" / "sweeps"
    if not sweeps_dir.is_dir():
        raise ReproduceError(f"{sweeps_dir}: no such folder; mjland reproduce runs in a clone of the "
                             "repository (its docs/ hold the committed artifacts)")

    def out(rel: str) -> Path:
        return quick_dir / rel if quick_dir is not None else Path(rel)

    steps: list[Step] = []
    for toml in sorted(sweeps_dir.glob("*.toml")):
        argv = sweep_command(toml, root)
        rel = f"docs/sweeps/{toml.stem}"
        notes: tuple[str, ...] = ()
        if quick_dir is not None:
            argv = (*_with_option(argv, "--out", str(out(rel))), "--n", str(QUICK_N))
        elif (root / rel / "results").is_dir():
            notes = (f"{rel}/results/ holds an earlier run's landings: the sweep resumes from those of "
                     "the same sweep (delete results/ to fly them all again)",)
        steps.append(Step(toml.stem, argv, (out(rel),), notes=notes))
    compare = _with_option(COMPARE, "--out", str(out("docs/compare")))
    steps.append(Step("compare", (*compare, "--quick") if quick_dir is not None else compare,
                      (out("docs/compare"),)))  # fmt: skip
    steps.append(Step("example", _with_option(EXAMPLE, "--out", str(out("runs/example"))),
                      (out("runs/example"),)))  # fmt: skip
    lag = out("docs/at_sea_lag.txt")
    steps.append(Step("at_sea_lag", AT_SEA_LAG, (lag,), stdout=lag))
    faults = out("docs/vision_camera_faults.md")
    steps.append(Step("vision_camera_faults", CAMERA_FAULTS, (faults,), stdout=faults))
    png = out(VISION_METHODS_PNG)
    steps.append(Step("vision_methods", _vision_methods_argv(str(png)), (png,)))
    docs = ["README.md", *(p.relative_to(root).as_posix() for p in sorted((root / "docs").glob("*.md")))]
    tables: tuple[str, ...] = DOC_TABLES
    if quick_dir is not None:  # Q's artifacts into copies of the docs under Q
        tables = (*DOC_TABLES, "--root", str(quick_dir), "--out", str(quick_dir))
    steps.append(Step("doc_tables", (*tables, *docs), tuple(out(d) for d in docs)))
    names = [s.name for s in steps]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ReproduceError(f"docs/sweeps/{dup[0]}.toml: its name is another step's; rename the file")
    return steps


def select(steps: list[Step], only: Sequence[str] | None) -> list[Step]:
    """The steps ``only`` names, in the plan's order (all of them for None)."""
    if not only:
        return steps
    names = [s.name for s in steps]
    unknown = [n for n in only if n not in names]
    if unknown:
        raise ReproduceError(f"--only: no step named {unknown[0]!r}; the steps: {', '.join(names)}")
    return [s for s in steps if s.name in only]


def executable(argv: Sequence[str]) -> list[str]:
    """The argv to run: ``mjland`` and ``python`` as this interpreter (the same environment)."""
    head, *rest = argv
    if head == "mjland":
        return [sys.executable, "-m", "mjland", *rest]
    if head == "python":
        return [sys.executable, *rest]
    return list(argv)


def run_steps(steps: list[Step], root: Path | None = None,
              echo: Callable[[str], None] = print) -> tuple[Step, int] | None:  # fmt: skip
    """Run ``steps`` in order in ``root``; the first failing step and its exit status, else None.

    A step's standard output file is written whole or not at all (to a temporary beside it,
    renamed once the step succeeds).
    """
    root = Path(root) if root is not None else default_root()
    for i, step in enumerate(steps, 1):
        echo(f"[{i}/{len(steps)}] {step.name}: {step.command()}")
        for note in step.notes:
            echo(f"  note: {note}")
        for a in step.artifacts:  # (--quick: the folders of its own layout)
            if a.is_absolute():
                a.parent.mkdir(parents=True, exist_ok=True)
        sys.stdout.flush()
        argv = executable(step.argv)
        if step.stdout is None:
            status = subprocess.run(argv, cwd=root).returncode
        else:
            target = step.stdout if step.stdout.is_absolute() else root / step.stdout
            target.parent.mkdir(parents=True, exist_ok=True)
            partial = target.with_name(target.name + ".partial")
            with open(partial, "w") as f:
                status = subprocess.run(argv, cwd=root, stdout=f).returncode
            if status == 0:
                os.replace(partial, target)
            else:
                partial.unlink(missing_ok=True)
        if status != 0:
            return step, (128 - status if status < 0 else status)
    return None


__all__ = ["QUICK_N", "ReproduceError", "Step", "executable", "plan", "run_steps", "select", "sweep_command"]
