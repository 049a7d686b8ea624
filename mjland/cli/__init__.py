"""The ``mjland`` command: land, train, compare, sweep, replay, bench, reproduce, config.

Every failure a user can cause or meet is one line on stderr, no traceback
(``mjland --debug ...`` shows it): bad input (an option, a config value, a path, a
corrupt file) exits with status 2 naming the field and what is allowed; the machine
(no space, read-only, no renderer, out of memory) exits with status 1. An interrupted
landing exits with 128 + the signal's number (130 for Ctrl-C, 143 for SIGTERM).

Modules: ``args`` (the parser, the scenario options), ``commands`` (one function per
subcommand), ``failures`` (one line and an exit status); ``build_parser`` and ``main`` here.
"""

from __future__ import annotations

import argparse
import sys

from mjland.cli.args import UsageError, _nonneg_int, _Parser, _scenario_args, _sweep_args, _VersionAction
from mjland.cli.commands import (
    _cmd_bench,
    _cmd_compare,
    _cmd_config_show,
    _cmd_land,
    _cmd_replay,
    _cmd_reproduce,
    _cmd_sweep,
    _cmd_train,
)
from mjland.cli.failures import EXIT_ENVIRONMENT, EXIT_USAGE, _environment_error, _one_line, _os_error
from mjland.errors import InputError


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand."""
    p = _Parser(prog="mjland", description=__doc__.splitlines()[0])
    p.add_argument("--version", action=_VersionAction, help="print the installed version and exit")
    p.add_argument("--debug", action="store_true", help="show the traceback of an error")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    land = sub.add_parser("land", help="fly one landing")
    _scenario_args(land)
    land.add_argument("--out", metavar="DIR",
                      help="run folder (default: a new one under ./runs/ of the current folder)")  # fmt: skip
    land.add_argument("--no-record", action="store_true", help="skip the Rerun recording")
    land.add_argument("--force", action="store_true", help="replace a run already in --out")
    land.set_defaults(func=_cmd_land)

    train = sub.add_parser("train", help="fit the offline Koopman model from sim data")
    train.add_argument("--out", metavar="FILE", help="model file (.npz; default: "
                       "models/koopman_<observables>.npz of the current folder)")  # fmt: skip
    train.add_argument("--seed", type=_nonneg_int("--seed"), default=0)
    train.add_argument("--observables", choices=("paper", "affine"), default="affine")
    train.set_defaults(func=_cmd_train)

    compare = sub.add_parser("compare", help="TTAC, ETAC, ETC on the paper's Table I scenario")
    compare.add_argument("--out", metavar="DIR", default="runs/compare",
                         help="output folder (default: runs/compare of the current folder)")  # fmt: skip
    compare.add_argument("--sensor", choices=("synthetic", "vision", "both"), default="both")
    compare.add_argument("--workers", type=_nonneg_int("--workers"), default=0, metavar="N",
                         help="landings at a time: 0 (the default) one per CPU core, 1 one after "
                              "another in this process")  # fmt: skip
    compare.add_argument("--quick", action="store_true", help="shortened scenario (tests)")
    compare.set_defaults(func=_cmd_compare)

    replay = sub.add_parser("replay", help="open a recording in the Rerun viewer")
    replay.add_argument("path", metavar="RUN_DIR_OR_RRD")
    replay.add_argument("--web", action="store_true", help="serve the web viewer")
    replay.add_argument("--bind", default="127.0.0.1", help="literal IP address for --web")
    replay.add_argument("--port", type=_nonneg_int("--port"), default=None)
    replay.set_defaults(func=_cmd_replay)

    bench = sub.add_parser("bench", help="performance figures as JSON")
    bench.add_argument("what", choices=("sim", "vision", "control"))
    bench.add_argument("--json", action="store_true", help="one JSON object on stdout")
    bench.add_argument("--quick", action="store_true", help="fewer repeats")
    bench.set_defaults(func=_cmd_bench)

    config = sub.add_parser("config", help="the configuration's keys")
    config_sub = config.add_subparsers(dest="config_command", required=True, parser_class=_Parser)
    show = config_sub.add_parser(
        "show", help="every key: value, default, allowed values, meaning",
        description="Every configuration key (section.key, a nested section's section.mode.key) with "
        "its value, its allowed range or choices and its meaning; the values are the defaults < "
        "--config < --preset < --set < the named options, as `mjland land` resolves them "
        "(docs/configuration.md).",
    )  # fmt: skip
    _scenario_args(show)
    show.add_argument("--defaults", action="store_true", help="the defaults (no --config, --preset, --set)")
    show.add_argument("--json", action="store_true",
                      help="a JSON list of {key, value, default, allowed, meaning} on stdout")  # fmt: skip
    show.set_defaults(func=_cmd_config_show)

    sweep = sub.add_parser("sweep", help="Monte Carlo campaign of landings")
    _sweep_args(sweep)
    sweep.set_defaults(func=_cmd_sweep)

    from mjland.campaigns.reproduce import QUICK_N

    reproduce = sub.add_parser("reproduce", help="rebuild every committed artifact from its own command",
                               description="Rebuild the committed sweeps, docs/compare, runs/example, "
                               "docs/at_sea_lag.txt, docs/vision_methods.png and the docs' tables, in "
                               "that order, each from the command written beside it "
                               "(mjland/campaigns/reproduce.py). Runs in a clone of the repository.")
    reproduce.add_argument("--quick", action="store_true",
                           help=f"every step small (sweeps with --n {QUICK_N}, compare --quick) into a new "
                                "temporary folder; the committed artifacts are left as they are")
    reproduce.add_argument("--dry-run", action="store_true", help="print the steps' commands and exit")
    reproduce.add_argument("--only", nargs="+", action="extend", metavar="NAME",
                           help="only these steps (a sweep by its file's name, compare, example, "
                                "at_sea_lag, vision_methods, doc_tables), in the plan's order")
    reproduce.set_defaults(func=_cmd_reproduce)
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script."""
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else argv
    debug = "--debug" in argv  # until the arguments are parsed
    try:
        args = parser.parse_args(argv)
        debug = args.debug
        return args.func(args)
    except (UsageError, InputError) as exc:
        if debug:
            raise
        print(f"mjland: error: {_one_line(str(exc))}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as exc:
        if debug:
            raise
        text, status = _os_error(exc)
        print(f"mjland: error: {_one_line(text)}", file=sys.stderr)
        return status
    except MemoryError as exc:
        if debug:
            raise
        detail = f" ({_one_line(str(exc))})" if str(exc) else ""
        print(f"mjland: error: out of memory{detail}; lower the sizes in the config", file=sys.stderr)
        return EXIT_ENVIRONMENT
    except KeyboardInterrupt:
        if debug:
            raise
        print("mjland: interrupted", file=sys.stderr)
        return 130
    except RuntimeError as exc:
        message = _environment_error(exc)
        if debug or message is None:
            raise
        print(f"mjland: error: {_one_line(message)}", file=sys.stderr)
        return EXIT_ENVIRONMENT


if __name__ == "__main__":
    sys.exit(main())
