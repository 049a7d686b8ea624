"""``mjland sweep``: many landings from drawn scenarios, on a local pool or on Ray.

Before any landing, every distribution is checked over its whole range (the config's
field checks in ``SweepSpec``, then a one-step dry run of each combination of range
ends here, which meets the scene's and the controller's own checks): a value that no
landing could take is one line, exit status 2, never a "fault" landing. A
configuration error that still surfaces in a landing stops the sweep the same way.

Each finished landing is written at once as ``DIR/results/<id>.json`` (atomically),
so a sweep killed halfway resumes: re-running the same command on the same DIR skips
finished landings. A result file that cannot be read (empty, truncated, not a
landing's row) counts as not done: it is re-run, with a warning. ``DIR/sweep.json``
records which sweep the folder holds; if it is damaged it is rebuilt, with a
warning, when every finished result carries this sweep's fingerprint, and refused
otherwise. ``DIR/results.csv`` and ``DIR/summary.md``/``summary.png`` are rebuilt
from the results at the end. A landing that raises anything but a configuration
error is recorded as a ``fault`` row with its error message and the sweep goes on.

Workers end with the sweep: SIGINT, SIGTERM and SIGHUP stop the sweep and its
workers (pool workers are terminated; the Ray job ends, and a Ray cluster started
here shuts down); if the parent is killed, a pool worker dies with it and a watchdog
process ends the Ray cluster started here, agents included (``mjland.process.lifeline``).
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
import signal
import sys
import traceback
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from mjland.campaigns.sweep.spec import SweepError, SweepSpec, load_sweep
from mjland.config import Config
from mjland.errors import InputError
from mjland.process.interrupts import raising_on_signals
from mjland.results.metrics import METRIC_KEYS, is_soft
from mjland.results.rundir import prepare_run_dir, write_atomic, write_json_atomic

SPEC_FILE = "sweep.json"
LOCK_FILE = ".sweep.lock"
#: Key of a result file (not of its row) holding the fingerprint of the sweep that wrote it.
SWEEP_KEY = "_sweep"
#: Key of what a worker returns instead of a row when the landing's configuration is refused.
CONFIG_ERROR = "_config_error"
#: Past this many combinations of range ends, the dry run tries each variable's ends alone.
MAX_DRY_RUNS = 64


def run_scenario(overrides: dict, scenario: dict) -> dict:
    """The pure unit of work of every backend: one scenario in, one results row out."""
    from mjland.landing import land

    row = dict(scenario)
    try:
        metrics = land(Config().with_overrides(overrides), record=False).metrics
        row.update(metrics)
        row["error"] = metrics.get("fault_reason")
    except InputError as exc:  # the configuration's fault, not the landing's: stops the sweep
        return {"id": scenario["id"], CONFIG_ERROR: str(exc).splitlines()[0]}
    except Exception as exc:  # a crashed landing is a result, not the sweep's end
        row.update({k: None for k in METRIC_KEYS if k not in scenario})  # keep what was drawn
        row["outcome"] = "fault"
        row["error"] = f"{type(exc).__name__}: {exc}".splitlines()[0]
        row["traceback"] = traceback.format_exc(limit=5)
    return row


def sweep_fingerprint(spec: SweepSpec) -> str:
    """What identifies a sweep's landings: its seed, base and distributions (not ``n``)."""
    what = {"seed": spec.seed, "base": spec.base, "vary": spec.vary}
    if spec.cross:  # (absent without [cross]: the sweeps before crossing keep their fingerprint)
        what["cross"] = spec.cross
    if spec.conditions:
        what["conditions"] = spec.conditions
    text = json.dumps(what, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def check_landings_start(spec: SweepSpec) -> None:
    """Fly one control step at each combination of range ends, before the first real landing.

    So every check a landing's setup makes (scene, sensor, controller) runs first.
    """
    from mjland.landing import land

    for values in spec.corners(max_count=MAX_DRY_RUNS):
        over = spec.overrides_for(values)
        try:
            one_step = Config().with_overrides(over).scene.control_dt_s
            over.setdefault("run", {})["max_time_s"] = one_step
            result = land(Config().with_overrides(over), record=False)
        except InputError as exc:
            raise spec.refusal(values, exc) from None
        if result.metrics["outcome"] == "interrupted":
            raise KeyboardInterrupt


def _result_path(out: Path, i: int) -> Path:
    return out / "results" / f"{i:06d}.json"


def _why_unreadable(exc: Exception) -> str:
    if isinstance(exc, OSError):
        return exc.strerror or type(exc).__name__
    if isinstance(exc, json.JSONDecodeError):
        return "empty" if not exc.doc.strip() else f"not whole JSON: {exc.msg}"
    return "not text"


def _read_result(path: Path, i: int) -> tuple[dict | None, str]:
    """A result file's stored dict, or None and why it cannot count as a finished landing."""
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        return None, _why_unreadable(exc)
    if not isinstance(data, dict) or data.get("id") != i or not isinstance(data.get("outcome"), str):
        return None, "not a landing's row"
    return data, ""


def scan_results(out: Path) -> tuple[dict[int, dict], list[str]]:
    """Readable result files by id, and one line per file that does not count (and why)."""
    d = out / "results"
    found: dict[int, dict] = {}
    bad: list[str] = []
    if not d.is_dir():
        return found, bad
    for p in sorted(d.glob("*.json")):
        if not (p.stem.isdigit() and p.name == _result_path(out, int(p.stem)).name):
            continue  # not a name this sweep writes
        data, why = _read_result(p, int(p.stem))
        if data is None:
            bad.append(f"{p} is unreadable ({why})")
        else:
            found[int(p.stem)] = data
    return found, bad


def finished_ids(out: Path) -> set[int]:
    """Ids whose result file holds a whole landing's row."""
    return set(scan_results(out)[0])


def load_rows(out: Path, n: int) -> list[dict]:
    """Every finished row with id < n, sorted by id."""
    found, _ = scan_results(out)
    return [{k: v for k, v in found[i].items() if k != SWEEP_KEY} for i in sorted(found) if i < n]


def _warn(text: str) -> None:
    print(f"mjland: warning: {text}", file=sys.stderr, flush=True)


def _belongs(spec: SweepSpec, fingerprint: str, data: dict) -> bool:
    """Whether a stored result was drawn by this sweep (files written before fingerprints: its draws)."""
    if SWEEP_KEY in data:
        return data[SWEEP_KEY] == fingerprint
    drawn = spec.scenario(data["id"])
    return all(data.get(k) in (v, None) for k, v in drawn.items())  # (old fault rows lost some)


def _check_same_sweep(out: Path, spec: SweepSpec, found: dict[int, dict]) -> None:
    desc = {"n": spec.n, "seed": spec.seed, "base": spec.base, "vary": spec.vary}
    keys: tuple[str, ...] = ("seed", "base", "vary")
    if spec.cross:
        desc["cross"] = spec.cross
        keys += ("cross",)
    if spec.conditions:
        desc["conditions"] = spec.conditions
        keys += ("conditions",)
    f = out / SPEC_FILE
    fingerprint = sweep_fingerprint(spec)
    strangers = [i for i, data in sorted(found.items()) if not _belongs(spec, fingerprint, data)]
    if f.is_file():
        try:
            old = json.loads(f.read_text())
            why = "" if isinstance(old, dict) and all(k in old for k in keys) else "not a sweep's record"
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            old, why = None, _why_unreadable(exc)
        if not why and old.get("cross") and not spec.cross:
            raise SweepError(f"out: {out} holds another sweep (cross differs); use a new folder")
        if not why and {k: old.get(k) for k in keys} != {k: desc[k] for k in keys}:
            raise SweepError(f"out: {out} holds another sweep (seed, base or vary differ); use a new folder")
        if why:
            if strangers:
                raise SweepError(
                    f"out: {f} is damaged ({why}) and {_result_path(out, strangers[0])} is from another "
                    "sweep; use a new folder"
                )
            _warn(f"{f} is damaged ({why}); rebuilt: its {len(found)} finished results are this sweep's")
    elif f.exists():
        raise SweepError(f"out: {f} is not a file; use a new folder")
    if strangers:
        raise SweepError(f"out: {_result_path(out, strangers[0])} is from another sweep; use a new folder")
    write_json_atomic(f, desc)


@contextmanager
def _only_sweep_in(out: Path) -> Iterator[None]:
    """Refuse a second sweep on the same folder at the same time (the lock dies with its process)."""
    try:
        import fcntl
    except ImportError:  # not POSIX: no lock
        yield
        return
    with open(out / LOCK_FILE, "a") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise SweepError(
                f"out: another mjland sweep is running in {out}; wait for it or use a new folder"
            ) from None
        yield


def _remove_stale_temporaries(out: Path) -> None:
    """Half-written result files (``.<name>.json.*.tmp``) of a sweep killed while writing."""
    for p in (out / "results").glob(".*.json.*.tmp"):
        p.unlink(missing_ok=True)


def _worker_start(parent_pid: int) -> None:
    """Pool worker start: the parent handles Ctrl-C; the worker dies with its parent."""
    from mjland.process.lifeline import die_with_parent

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent(parent_pid)


def _end_processes(procs) -> None:
    """Terminate, then kill after 5 s, and reap ``procs``."""
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(timeout=5)
        if p.is_alive():
            p.kill()
            p.join()


@contextmanager
def _local_results(jobs, workers: int) -> Iterator[Iterator[dict]]:
    if workers <= 1:
        yield (run_scenario(over, sc) for over, sc in jobs)
        return
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed

    before = set(mp.active_children())
    pool = ProcessPoolExecutor(
        workers, mp_context=mp.get_context("spawn"), initializer=_worker_start, initargs=(os.getpid(),)
    )
    finished = False
    try:
        futs = [pool.submit(run_scenario, over, sc) for over, sc in jobs]
        yield (f.result() for f in as_completed(futs))
        finished = True
    finally:
        if not finished:  # interrupted or stopped early: no landing may outlive the sweep
            pool.shutdown(wait=False, cancel_futures=True)
            _end_processes([p for p in mp.active_children() if p not in before])
        pool.shutdown(wait=True)


@contextmanager
def _ray_results(jobs, address: str | None, workers: int) -> Iterator[Iterator[dict]]:
    try:
        import ray
    except ImportError:
        raise SweepError("backend: 'ray' needs the ray extra: pip install 'mjland[ray]'") from None
    from mjland.process.lifeline import Watchdog

    started = not ray.is_initialized()
    # A cluster started here ends with the sweep: its agents may outlive a killed driver.
    watchdog = Watchdog() if started and not address else None
    refs: list = []
    finished = False
    try:
        if started:
            kw = {"address": address} if address else {"num_cpus": workers or os.cpu_count()}
            marks = watchdog.environment() if watchdog is not None else {}
            os.environ.update(marks)  # inherited by every process Ray starts
            try:
                ray.init(include_dashboard=False, log_to_driver=False, **kw)
            finally:
                for k in marks:
                    os.environ.pop(k, None)
        remote = ray.remote(num_cpus=1)(run_scenario)
        refs = [remote.remote(over, sc) for over, sc in jobs]

        def results():
            pending = list(refs)
            while pending:  # a timeout, so that a signal is handled within half a second
                done, pending = ray.wait(pending, num_returns=1, timeout=0.5)
                for ref in done:
                    yield ray.get(ref)

        yield results()
        finished = True
    finally:
        # Ending the job ends its tasks (Ray stops a finished job's workers); in a caller's
        # own Ray session they are cancelled. Never force=True: a forced cancel racing with
        # a completion aborts Ray 2.61's driver.
        if started:
            ray.shutdown()
        elif not finished:
            for ref in refs:
                try:
                    ray.cancel(ref)
                except Exception:  # finished or gone: nothing to stop
                    pass
        if watchdog is not None:
            watchdog.close()


def run_sweep(spec: SweepSpec, out: Path, *, backend: str = "local", workers: int = 0,
              ray_address: str | None = None, progress: bool | None = None) -> list[dict]:
    """Run every landing of ``spec`` not yet finished in ``out``; returns all rows by id."""
    if backend not in ("local", "ray"):
        raise SweepError(f"backend: got {backend!r}; allowed: 'local', 'ray'")
    with raising_on_signals():
        return _run(spec, out, backend, workers, ray_address, progress)


def _run(spec: SweepSpec, out: Path, backend: str, workers: int, ray_address: str | None,
         progress: bool | None) -> list[dict]:
    from tqdm import tqdm

    check_landings_start(spec)  # before any file is written
    prepare_run_dir(out)
    results_dir = out / "results"
    if results_dir.exists() and not results_dir.is_dir():
        raise SweepError(f"out: {results_dir} is not a folder; use a new folder")
    results_dir.mkdir(exist_ok=True)
    with _only_sweep_in(out):
        _remove_stale_temporaries(out)
        found, bad = scan_results(out)
        _check_same_sweep(out, spec, found)
        for line in bad:
            _warn(f"{line}; that landing is run again")
        fingerprint = sweep_fingerprint(spec)
        todo = [i for i in range(spec.landings) if i not in found]
        jobs = [(spec.overrides(i), spec.scenario(i)) for i in todo]
        workers = workers or (os.cpu_count() or 1)
        backend_results = (_local_results(jobs, workers) if backend == "local"
                           else _ray_results(jobs, ray_address, workers))  # fmt: skip
        ok = sum(_success(r) for r in load_rows(out, spec.landings))
        bar = tqdm(total=spec.landings, initial=spec.landings - len(todo), unit="landing",
                   disable=None if progress is None else not progress)  # fmt: skip
        try:
            # The handlers again once the backend runs: Ray installs its own on start.
            with backend_results as results, raising_on_signals():
                for row in results:
                    if CONFIG_ERROR in row:
                        raise SweepError(
                            f"{row[CONFIG_ERROR]} (in landing {row['id']}: the sweep stops; "
                            "no landing is counted for it)"
                        )
                    if row.get("outcome") == "interrupted":  # a landing cut short is not done
                        raise KeyboardInterrupt
                    write_json_atomic(_result_path(out, row["id"]), row | {SWEEP_KEY: fingerprint})
                    ok += _success(row)
                    bar.update()
                    bar.set_postfix(success=f"{ok}/{bar.n}")
        finally:
            bar.close()
        rows = load_rows(out, spec.landings)
        write_results_csv(rows, out / "results.csv")
        from mjland.campaigns.sweep.summary import write_summary

        write_summary(rows, out, by=tuple(spec.cross) or ("scheme",))
        if "scheme" in spec.cross and "condition" in spec.cross:
            from mjland.campaigns.sweep.matrix import write_matrix

            write_matrix(rows, out, list(spec.cross["scheme"]), list(spec.cross["condition"]))
    return rows


def _success(row: dict) -> bool:
    return is_soft(row)


def write_results_csv(rows: list[dict], path: Path) -> None:
    """One row per landing: its drawn scenario and every metrics key (union of columns)."""
    cols: list[str] = []
    for r in rows:
        cols += [k for k in r if k not in cols and k != "traceback"]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow({k: "" if r.get(k) is None else r.get(k) for k in cols})
    write_atomic(path, buf.getvalue())


def run_sweep_cli(args) -> int:
    """The ``mjland sweep`` command."""
    spec = load_sweep(args.config, n=args.n, seed=args.seed)
    out = Path(args.out) if args.out else Path("runs") / f"sweep-seed{spec.seed}-n{spec.n}"
    rows = run_sweep(spec, out, backend=args.backend, workers=args.workers, ray_address=args.ray_address)
    print((out / "summary.md").read_text())
    print(f"{len(rows)} landings in {out}")
    return 0
