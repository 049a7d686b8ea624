"""The command line's arguments: the parser, its value types, the scenario options and their config."""

from __future__ import annotations

import argparse
import math
import re
import tomllib

from mjland.config import SENSORS, Config, load_toml
from mjland.config.presets import load_preset, preset_names, preset_summary


class UsageError(Exception):
    """Bad command-line input: printed as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # `--v0 -1e3` is a value, not an option: argparse's own pattern misses exponents.
        self._negative_number_matcher = re.compile(r"^-(\d+\.?\d*|\.\d+)(e[+-]?\d+)?$|^-(inf|nan)$", re.I)

    def error(self, message: str):  # one line, not argparse's usage block
        raise UsageError(message)


def package_version() -> str:
    """The installed distribution's version (importlib.metadata); a bare source tree says so."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("mjland")
    except PackageNotFoundError:  # the source tree on sys.path, never installed
        from mjland import __version__

        return f"{__version__} (source tree, not installed)"


class _VersionAction(argparse.Action):
    """``--version``: reads the installed metadata only when asked (importlib.metadata costs 30 ms)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest, nargs=0, default=default, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"mjland {package_version()}")
        parser.exit()


def _finite_float(name: str):
    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name}: expected a number, got {text!r}") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"{name}: must be a finite number, got {text!r}")
        return v

    return parse


def _nonneg_int(name: str):
    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name}: expected an integer, got {text!r}") from None
        if v < 0:
            raise argparse.ArgumentTypeError(f"{name}: must be >= 0, got {v}")
        return v

    return parse


def _parse_set(items: list[str]) -> dict[str, dict]:
    """``--set section.key=value`` pairs (``section.mode.key`` a nested section's); values parsed as TOML."""
    out: dict[str, dict] = {}
    for item in items:
        key, sep, value = item.partition("=")
        section, *path = key.split(".")
        if not sep or not path or not all((section, *path)):
            raise UsageError(f"--set: expected section.key=value, got {item!r}")
        try:
            parsed = tomllib.loads(f"v = {value}")["v"]
        except tomllib.TOMLDecodeError:
            parsed = value
        table = out.setdefault(section, {})
        for name in path[:-1]:
            inner = table.setdefault(name, {})
            if not isinstance(inner, dict):
                outer = ".".join((section, *path[:-1]))
                raise UsageError(f"--set: {key} is inside {outer}, which is set to a value")
            table = inner
        table[path[-1]] = parsed
    return out


def _scenario_args(p: argparse.ArgumentParser) -> None:
    from mjland.control.registry import BASELINE, CONTROLLERS, PAPER, controller_names

    paper = "; ".join(f"{n}: {CONTROLLERS[n].summary}" for n in controller_names(PAPER))
    baselines = "; ".join(f"{n}: {CONTROLLERS[n].summary}" for n in controller_names(BASELINE))
    text = f"paper Table I: {paper}; baselines (docs/baselines.md): {baselines}"
    p.add_argument("--scheme", choices=controller_names(), help=text)
    p.add_argument("--sensor", choices=SENSORS, help="synthetic (default) or vision")
    p.add_argument("--h0", type=_finite_float("--h0"), metavar="M", help="start height (m)")
    p.add_argument("--v0", type=_finite_float("--v0"), metavar="MPS", help="start hdot (m/s, + up)")
    p.add_argument("--x-ref", type=_finite_float("--x-ref"), metavar="X", help="flow ref (1/s)")
    p.add_argument("--snr-db", type=_finite_float("--snr-db"), metavar="DB", help="synthetic SNR")
    p.add_argument("--seed", type=_nonneg_int("--seed"), metavar="N", help="deck and noise seed")
    p.add_argument("--config", metavar="FILE.toml", help="scenario file (sections as config.toml)")
    shipped = "; ".join(f"{n}: {preset_summary(n)}" for n in preset_names())
    p.add_argument("--preset", choices=preset_names(), metavar="NAME",
                   help=f"a shipped variant (mjland/config/presets): {shipped}")  # fmt: skip
    p.add_argument(
        "--set", action="append", default=[], metavar="SECTION.KEY=VALUE", help="any config key"
    )


def scenario_config(args: argparse.Namespace) -> Config:
    """The resolved Config: defaults < --config file < --preset < --set < the named options."""
    config = load_toml(args.config) if args.config else Config()
    if args.preset:
        config = config.with_overrides(load_preset(args.preset))
    over: dict[str, dict] = _parse_set(args.set)
    named = {
        ("run", "scheme"): args.scheme,
        ("sensor", "kind"): args.sensor,
        ("run", "h0_m"): args.h0,
        ("run", "v0_mps"): args.v0,
        ("run", "x_ref"): args.x_ref,
        ("sensor", "snr_db"): args.snr_db,
        ("run", "seed"): args.seed,
        ("platform", "seed"): args.seed,
    }
    for (section, key), value in named.items():
        if value is not None:
            over.setdefault(section, {})[key] = value
    return config.with_overrides(over)


#: The named scenario options beside --set (``scenario_config``).
_NAMED = ("scheme", "sensor", "h0", "v0", "x_ref", "snr_db", "seed")


def _sweep_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", metavar="FILE.toml", help="sweep file: distributions + base")
    p.add_argument("--n", type=_nonneg_int("--n"), default=None, help="number of landings")
    p.add_argument("--seed", type=_nonneg_int("--seed"), default=None)
    p.add_argument("--out", metavar="DIR", default=None,
                   help="sweep folder (default: runs/sweep-seed<SEED>-n<N> of the current folder)")
    p.add_argument("--backend", choices=("local", "ray"), default="local")
    p.add_argument("--ray-address", default=None, metavar="ADDR")
    p.add_argument("--workers", type=_nonneg_int("--workers"), default=0, metavar="N",
                   help="landings at a time: 0 (the default) one per CPU core, 1 one after another "
                        "in this process; with --backend ray, the CPUs of the Ray cluster started "
                        "here (0: every core; unused with --ray-address)")  # fmt: skip
