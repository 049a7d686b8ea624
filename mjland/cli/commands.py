"""The ``mjland`` subcommands, one function each: land, train, replay, bench, compare, sweep, reproduce."""

from __future__ import annotations

import json
import signal
import sys
from pathlib import Path

from mjland.cli.args import _NAMED, UsageError, scenario_config
from mjland.cli.failures import EXIT_ENVIRONMENT
from mjland.config import Config


def _cmd_config_show(args) -> int:
    from mjland.config.reference import describe, toml_value

    if args.defaults:
        files = (("--config", args.config), ("--preset", args.preset), ("--set", args.set))
        named = [f"--{n.replace('_', '-')}" for n in _NAMED if getattr(args, n) is not None]
        given = [option for option, v in files if v] + named
        if given:
            raise UsageError(f"--defaults: lists the defaults, so it takes no {given[0]}; drop one of them")
        config = Config()
    else:
        config = scenario_config(args)
    entries = describe(config)
    if args.json:
        print(json.dumps([e.as_dict() for e in entries], indent=1))
        return 0
    shown = [(f"{e.key} = {toml_value(e.value)}", e) for e in entries]
    width = max(len(s) for s, _ in shown)
    for s, e in shown:
        changed = "" if e.value == e.default else f"default {toml_value(e.default)}; "
        print(f"{s:<{width}}  # {changed}{e.allowed}: {e.meaning}")
    return 0


def _cmd_land(args) -> int:
    from mjland.landing import land
    from mjland.paths import RUNS_DIR
    from mjland.results.report import print_landing_table
    from mjland.results.rundir import default_run_dir
    from mjland.types import Outcome

    config = scenario_config(args)
    out = Path(args.out) if args.out else default_run_dir(RUNS_DIR, config.run.scheme, config.sensor.kind)
    result = land(config, out_dir=out, record=not args.no_record, progress=None, force=args.force)
    print_landing_table(result.metrics)
    print(f"run folder: {result.out_dir}")
    if result.interrupted_by is not None:
        print(f"mjland: interrupted by {result.interrupted_by}; the run folder holds the run so far",
              file=sys.stderr)  # fmt: skip
        return 128 + signal.Signals[result.interrupted_by].value
    if result.metrics["outcome"] == Outcome.INTERRUPTED:
        return 130
    if result.metrics.get("recording_error"):
        print(f"mjland: error: recording not written: {result.metrics['recording_error']}; "
              "metrics.json and trajectory.npz were", file=sys.stderr)  # fmt: skip
        return EXIT_ENVIRONMENT
    return 0


def _cmd_train(args) -> int:
    from mjland.results.rundir import check_writable_path
    from mjland.training import data_path_for, train

    out = Path(args.out or f"models/koopman_{args.observables}.npz")
    if out.suffix != ".npz":
        out = out.with_name(out.name + ".npz")
    for path in (out, out.with_suffix(".json"), data_path_for(out)):  # before 10 s of simulation
        check_writable_path(path, "out", folder=False)
    report = train(out, seed=args.seed, observables=args.observables)
    print(report)
    return 0


def _cmd_replay(args) -> int:
    from mjland.recording.replay import ReplayServerError, replay

    try:
        return replay(args.path, web=args.web, bind=args.bind, port=args.port)
    except ReplayServerError as exc:  # the machine's state (a port in use), not the input: status 1
        print(f"mjland: error: {exc}", file=sys.stderr)
        return 1


def _cmd_bench(args) -> int:
    if args.what == "sim":
        from mjland.bench.env import bench_env
        from mjland.bench.landing import bench_landing
        from mjland.bench.sim import bench_sim

        result = {**bench_sim(), **bench_landing(quick=args.quick), **bench_env(quick=args.quick)}
    elif args.what == "vision":
        from mjland.bench.vision import bench_vision

        result = bench_vision()
    else:
        from mjland.bench.control import bench_control

        result = bench_control()
    from mjland.bench import machine

    result["machine"] = machine()  # every bench names its host, in one place
    if args.json:
        print(json.dumps(result))
    else:
        for k, v in result.items():
            print(f"{k:>28}: {v}")
    return 0


def _cmd_compare(args) -> int:
    from mjland.campaigns.compare import run_compare
    from mjland.results.rundir import check_writable_path

    check_writable_path(Path(args.out), "out", folder=True)  # before any landing
    return run_compare(out_dir=args.out, sensor=args.sensor, workers=args.workers, quick=args.quick)


def _cmd_sweep(args) -> int:
    from mjland.campaigns.sweep.runner import run_sweep_cli

    return run_sweep_cli(args)


def _cmd_reproduce(args) -> int:
    import tempfile

    from mjland.campaigns.reproduce import plan, run_steps, select

    root = None  # the repository's (mjland.campaigns.reproduce.default_root)
    if args.quick and not args.dry_run:
        quick_dir: Path | None = Path(tempfile.mkdtemp(prefix="mjland-reproduce-"))
    elif args.quick:
        quick_dir = Path(tempfile.gettempdir()) / "mjland-reproduce-XXXXXXXX"
    else:
        quick_dir = None
    try:
        steps = select(plan(root, quick_dir=quick_dir), args.only)
    except BaseException:
        if quick_dir is not None and not args.dry_run:
            quick_dir.rmdir()
        raise
    if args.dry_run:
        for step in steps:
            print(f"{step.name}: {step.command()}")
        return 0
    if quick_dir is not None:
        print(f"quick: writing under {quick_dir} (the committed artifacts are left as they are)")
    failed = run_steps(steps, root)
    if failed is not None:
        step, status = failed
        print(f"mjland: error: reproduce: step {step.name} failed with exit status {status} "
              f"({step.command()}); the steps after it were not run", file=sys.stderr)  # fmt: skip
        return status
    where = f" under {quick_dir}" if quick_dir is not None else ""
    print(f"reproduce: {len(steps)} step{'s' if len(steps) != 1 else ''} done{where}")
    return 0
