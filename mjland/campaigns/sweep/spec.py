"""A Monte Carlo campaign's specification: base scenario + distributions, and its draws (pure).

The sweep file (TOML)::

    [sweep]
    n = 200          # landings
    seed = 0         # draw seed
    preset = "vision_lag_tolerant"   # optional: a shipped preset under [base]

    [base.run]       # any config.toml sections/keys: the fixed part of every landing
    scheme = "etac"

    [vary]           # what is drawn per landing; each a distribution
    h0_m = { uniform = [3.0, 8.0] }
    v0_mps = { uniform = [-1.0, 1.0] }
    deck_seed = { integers = [0, 1000000] }
    sensor = { choice = ["synthetic"] }

Distributions: ``{uniform = [lo, hi]}``, ``{integers = [lo, hi]}`` (hi exclusive),
``{choice = [a, b, ...]}`` or a plain constant. Landing ``i`` is drawn from
``default_rng([seed, i])``: it does not depend on ``n`` or on which worker runs it.

Crossing: a ``[cross]`` table names variables (any key of ``VARIABLES``, none also under
``[vary]``), each with a list of values; every draw is then flown by every combination of
them (their product, in the order the file gives the keys and values), so the
combinations are compared on the very same starts, decks and noise::

    [cross]
    scheme = ["etac", "ttac", "etc", "pi", "adaptive_pi", "oracle_mpc"]
    sensor = ["synthetic", "vision"]

``n`` still counts draws: the sweep flies ``n x`` (number of combinations) landings. Landing
``id = draw x combinations + combination``: its row holds ``draw`` (the draw's index, whose
values it shares with the other combinations) and the crossed values; its draws come from
``default_rng([seed, draw])``, so adding or removing a crossed value changes no draw. The
summary has one row per combination (``mjland.campaigns.sweep.summary``). Without
``[cross]`` nothing changes: ``id = draw`` and the rows have no ``draw`` key.

Conditions: the variable ``condition`` takes names of whole sets of overrides, the shipped
ones (``mjland.campaigns.sweep.conditions``: the at-sea ladder) or the file's own::

    [cross]
    condition = ["calm", "ss4_wind5", "gusty"]

    [conditions.gusty]          # any config sections/keys, as under [base]
    wind = { gust_speed_mps = 6.0 }

A landing's overrides are its base, then its condition's, then its other values.

Every distribution is checked over its whole range before any landing: each
combination of the ends of the ranges (and of every choice) must make a configuration
that mjland accepts. Every numeric field's allowed values form an interval, so the
ends stand for everything in between.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mjland.config import Config, ConfigError, merge_overrides, read_toml

#: Drawable quantities and the config key each sets.
VARIABLES: dict[str, tuple[str, str]] = {
    "h0_m": ("run", "h0_m"),
    "v0_mps": ("run", "v0_mps"),
    "deck_seed": ("platform", "seed"),
    # The deck's surface: a procedural family and its seed (a vision landing sees it).
    "texture": ("platform", "texture"),
    "texture_seed": ("platform", "texture_seed"),
    "snr_db": ("sensor", "snr_db"),
    "x_ref": ("run", "x_ref"),
    "k_b": ("ground_effect", "k_b"),
    "sensor": ("sensor", "kind"),
    "scheme": ("run", "scheme"),
    "noise_seed": ("run", "seed"),
    # An injected loss of the flow sensor (docs/failsafe.md).
    "loss_after_s": ("sensor_loss", "after_s"),
    "loss_below_m": ("sensor_loss", "below_m"),
    "loss_duration_s": ("sensor_loss", "duration_s"),
    # At sea (docs/at_sea.md).
    "sea_state": ("sea", "state"),
    "wind_mps": ("wind", "mean_speed_mps"),
    "wind_direction_deg": ("wind", "direction_deg"),
    "turbulence": ("wind", "turbulence"),
    "motor_tau_s": ("motors", "time_constant_s"),
    "imu": ("imu", "enabled"),
    # A named set of overrides (mjland.campaigns.sweep.conditions, or the file's [conditions.NAME]).
    "condition": ("condition", "name"),
}

DEFAULT_VARY: dict[str, Any] = {
    "h0_m": {"uniform": [3.0, 8.0]},
    "v0_mps": {"uniform": [-1.0, 1.0]},
    "deck_seed": {"integers": [0, 1_000_000]},
    "noise_seed": {"integers": [0, 1_000_000]},
}


class SweepError(ConfigError):
    """A sweep file or option that is not allowed; the message names the field."""


_INT64 = 2**63
#: The most landings one sweep may fly (draws x combinations): orders of magnitude past any
#: campaign here; a larger ``n`` is a typo, refused before any work.
MAX_LANDINGS = 100_000
#: Above this many combinations of range ends, each variable's ends are tried alone.
MAX_CORNERS = 4096


def _number(a: Any) -> bool:
    return isinstance(a, (int, float)) and not isinstance(a, bool) and math.isfinite(a)


def _check_dist(name: str, spec: Any) -> None:
    if not isinstance(spec, dict):
        return  # a constant
    if len(spec) != 1 or next(iter(spec)) not in ("uniform", "integers", "choice"):
        raise SweepError(f"vary.{name}: expected {{uniform=[lo,hi]}}, {{integers=[lo,hi]}}, {{choice=[..]}}")
    kind, arg = next(iter(spec.items()))
    if not isinstance(arg, list) or not arg:
        raise SweepError(f"vary.{name}.{kind}: expected a non-empty list, got {arg!r}")
    if kind == "uniform":
        ok = len(arg) == 2 and all(_number(a) for a in arg) and arg[0] <= arg[1]
        if not ok or not math.isfinite(arg[1] - arg[0]):
            raise SweepError(f"vary.{name}.uniform: expected finite [lo, hi] with lo <= hi, got {arg!r}")
    elif kind == "integers":
        ok = len(arg) == 2 and all(_number(a) and float(a).is_integer() for a in arg)
        if not ok or not -_INT64 <= arg[0] < arg[1] <= _INT64:
            raise SweepError(
                f"vary.{name}.integers: expected whole numbers [lo, hi) with lo < hi "
                f"(within +-2^63), got {arg!r}"
            )


def _ends(spec: Any) -> list:
    """The values a distribution reaches at its ends (every value, for a choice)."""
    if not isinstance(spec, dict):
        return [spec]
    kind, arg = next(iter(spec.items()))
    if kind == "uniform":
        return sorted({float(arg[0]), float(arg[1])})
    if kind == "integers":
        return sorted({int(arg[0]), int(arg[1]) - 1})
    unique: list = []
    for a in arg:
        if not any(a == u and type(a) is type(u) for u in unique):
            unique.append(a)
    return unique


def _describe(name: str, spec: Any, value: Any) -> str:
    if not isinstance(spec, dict):
        return f"vary.{name}: {value!r}"
    kind, arg = next(iter(spec.items()))
    verb = "includes" if kind == "choice" else "reaches"
    return f"vary.{name}.{kind}: {arg!r} {verb} {value!r}"


def _draw(rng: np.random.Generator, spec: Any):
    if not isinstance(spec, dict):
        return spec
    kind, arg = next(iter(spec.items()))
    if kind == "uniform":
        return float(rng.uniform(arg[0], arg[1]))
    if kind == "integers":
        return int(rng.integers(int(arg[0]), int(arg[1])))
    return arg[int(rng.integers(len(arg)))]


@dataclass(frozen=True)
class SweepSpec:
    """What a sweep draws from: base overrides, distributions, how many, from which seed."""

    n: int = 200
    seed: int = 0
    base: dict = field(default_factory=dict)
    vary: dict = field(default_factory=lambda: dict(DEFAULT_VARY))
    #: Crossed variables: name -> list of values; every draw flies every combination.
    cross: dict = field(default_factory=dict)
    #: The file's own named conditions (beside the shipped ones): name -> overrides.
    conditions: dict = field(default_factory=dict)

    def __post_init__(self):
        if isinstance(self.n, bool) or not isinstance(self.n, int) or self.n < 1:
            raise SweepError(f"sweep.n: must be an integer >= 1, got {self.n!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise SweepError(f"sweep.seed: must be an integer >= 0, got {self.seed!r}")
        for name, spec in self.vary.items():
            if name not in VARIABLES:
                raise SweepError(f"vary.{name}: unknown; allowed: {', '.join(VARIABLES)}")
            _check_dist(name, spec)
        for name, values in self.cross.items():
            if name not in VARIABLES:
                raise SweepError(f"cross.{name}: unknown; allowed: {', '.join(VARIABLES)}")
            if name in self.vary:
                raise SweepError(f"cross.{name}: also under [vary]; a variable is drawn or crossed, not both")
            if not isinstance(values, list) or not values:
                raise SweepError(f"cross.{name}: expected a non-empty list of values, got {values!r}")
            if len(_ends({"choice": values})) != len(values):
                raise SweepError(f"cross.{name}: a value is listed twice in {values!r}")
        self._check_conditions()
        if self.landings > MAX_LANDINGS:
            raise SweepError(
                f"sweep.n: {self.n} draws x {len(self.combinations())} combinations = "
                f"{self.landings} landings; at most {MAX_LANDINGS} per sweep"
            )
        Config().with_overrides(self.base)  # refuse unknown base keys now, not per landing
        for values in self.corners():  # and any value, over each whole range, that no landing takes
            try:
                Config().with_overrides(self.overrides_for(values))
            except ConfigError as exc:
                raise self.refusal(values, exc) from None

    @property
    def all_conditions(self) -> dict:
        """Every condition a landing may name: the shipped ones, then the file's."""
        from mjland.campaigns.sweep.conditions import CONDITIONS

        return CONDITIONS | self.conditions

    def _check_conditions(self) -> None:
        known = self.all_conditions
        for name, over in self.conditions.items():
            if not isinstance(over, dict):
                raise SweepError(f"conditions.{name}: expected a table of config sections, got {over!r}")
            try:
                Config().with_overrides(over)
            except ConfigError as exc:
                raise SweepError(f"conditions.{name}: {exc}") from None
        spec = self.cross.get("condition", self.vary.get("condition"))
        if spec is None:
            return
        for value in spec if isinstance(spec, list) else _ends(spec):
            if not isinstance(value, str) or value not in known:
                where = "cross" if "condition" in self.cross else "vary"
                raise SweepError(
                    f"{where}.condition: {value!r} is no condition; allowed: {', '.join(known)} "
                    "(or a [conditions.NAME] table of the file)"
                )

    def corners(self, max_count: int = MAX_CORNERS) -> list[dict]:
        """The drawn values to try before any landing: every combination of the ranges' ends.

        Past ``max_count`` of them, one variable at a time, the others at their first end.
        """
        names = sorted(self.vary) + list(self.cross)
        ends = [_ends(self.vary[n]) for n in sorted(self.vary)] + [list(v) for v in self.cross.values()]
        if math.prod(len(e) for e in ends) <= max_count:
            return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*ends)]
        first = {n: e[0] for n, e in zip(names, ends, strict=True)}
        return [first | {n: v} for n, e in zip(names, ends, strict=True) for v in e]

    def refusal(self, values: dict, exc: Exception) -> SweepError:
        """One line: which distribution reaches a value mjland refuses, and the field's own rule."""
        text = str(exc)
        field_name, _, rule = text.partition(": ")
        for name, value in values.items():
            section, key = VARIABLES[name]
            if field_name == f"{section}.{key}":
                if name in self.cross:
                    where = f"cross.{name}: {self.cross[name]!r} includes {value!r}"
                else:
                    where = _describe(name, self.vary[name], value)
                return SweepError(f"{where}, which {field_name} refuses ({rule})")
        drawn = ", ".join(f"{k} = {v!r}" for k, v in values.items())
        return SweepError(f"{text} (for the draw {drawn})" if drawn else text)

    def combinations(self) -> list[dict]:
        """The crossed values of each combination, in order (one empty dict without ``[cross]``)."""
        names = list(self.cross)
        return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*self.cross.values())]

    @property
    def landings(self) -> int:
        """Landings the sweep flies: ``n`` draws times the combinations."""
        return self.n * len(self.combinations())

    def scenario(self, i: int) -> dict:
        """Landing ``i``'s drawn (and crossed) values, keyed by variable name (plus ``id``, ``draw``)."""
        combos = self.combinations()
        draw, c = divmod(i, len(combos))
        rng = np.random.default_rng([self.seed, draw])
        # Draw in a fixed order so adding a variable does not shift the others' streams.
        drawn = {name: _draw(rng, self.vary[name]) for name in sorted(self.vary)}
        if not self.cross:
            return {"id": i} | drawn
        return {"id": i, "draw": draw} | drawn | combos[c]

    def overrides(self, i: int) -> dict:
        """Config overrides of landing ``i``: base, then its drawn values."""
        return self.overrides_for({k: v for k, v in self.scenario(i).items() if k not in ("id", "draw")})

    def overrides_for(self, values: dict) -> dict:
        """Config overrides for drawn ``values`` (keyed by variable name): base, then the values."""
        over = {s: dict(v) for s, v in self.base.items()}
        if "condition" in values:
            over = merge_overrides(over, self.all_conditions[values["condition"]])
        for name, value in values.items():
            if name == "condition":
                continue
            section, key = VARIABLES[name]
            over.setdefault(section, {})[key] = value
        return over


def load_sweep(path: str | Path | None, *, n: int | None = None, seed: int | None = None) -> SweepSpec:
    """Read a sweep file (or use the defaults); ``n``/``seed`` from the CLI take precedence."""
    data = read_toml(path, SweepError) if path is not None else {}
    unknown = set(data) - {"sweep", "base", "vary", "cross", "conditions"}
    if unknown:
        raise SweepError(
            f"{sorted(unknown)[0]}: unknown section; allowed: sweep, base, vary, cross, conditions"
        )
    head = data.get("sweep", {})
    bad = set(head) - {"n", "seed", "preset"}
    if bad:
        raise SweepError(f"sweep.{sorted(bad)[0]}: unknown key; allowed: n, seed, preset")
    base: dict = {}
    if "preset" in head:  # a shipped preset under the file's own [base]
        from mjland.config.presets import load_preset, preset_names

        if head["preset"] not in preset_names():
            raise SweepError(f"sweep.preset: got {head['preset']!r}; allowed: {', '.join(preset_names())}")
        base = load_preset(head["preset"])
    base = merge_overrides(base, data.get("base", {}))
    return SweepSpec(
        n=n if n is not None else head.get("n", 200),
        seed=seed if seed is not None else head.get("seed", 0),
        base=base,
        vary=data.get("vary", dict(DEFAULT_VARY)),
        cross=data.get("cross", {}),
        conditions=data.get("conditions", {}),
    )
