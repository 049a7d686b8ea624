"""Config files and ``--set`` keys of earlier versions: read them still.

Every run folder's ``config.toml`` holds every key of its day. A mode's keys that were
flat, marked by a prefix, now live in the mode's own section (``RENAMED``: e.g.
``sensor.width`` -> ``sensor.vision.width``, ``mpc.osqp_eps_abs`` -> ``mpc.osqp.eps_abs``,
``baselines.pi_kp`` -> ``baselines.pi.kp``): each is moved there, and one line on stderr
(once a process) names its new key. Keys that were merged into one choice are translated
where the old combination has a new name, and refused in one line that says where the
choice went otherwise:

- ``koopman.split``, ``.weighting``, ``.b_schedule`` -> ``koopman.structure``
  (``full`` + ``min_norm`` + ``paper`` -> ``paper_law``; the state-first, WLS forms keep
  their structure's name; ``flow_integral`` went with ``constant_trend``/``constant_scaled``);
- ``koopman.min_rank`` (1 only) and ``mpc.rate_weight`` (0 only): removed;
- ``mpc.r_scaling`` + ``mpc.input_reference`` -> ``mpc.input_cost``
  (``none`` + ``zero`` -> ``paper``; ``input_gain`` + ``steady`` -> ``steady_gain_scaled``);
- ``triggers.resolve_on_adaptation`` -> ``experimental.resolve_on_adaptation``.
"""

from __future__ import annotations

import sys

from mjland.config.checks import ConfigError

_VISION = ("width", "height", "frame_divisor", "estimator", "method", "keyframe_max_frames", "slope_window",
           "slope_order", "deck_normal", "consistency_gate", "flow_release_after", "feature_tiles",
           "latency_compensation_s")  # fmt: skip
_OSQP = ("eps_abs", "eps_rel", "max_iter", "polishing", "scaling")
_ADAPTIVE = ("gain_start", "ki_over_kp", "growth_per_s", "osc_variance", "window_s", "lowpass_s",
             "transition_s", "reduction", "settle_s", "gain_min", "saturation_fraction",
             "critical_gain_per_m")  # fmt: skip

#: Old flat key -> its key in the mode's own section (``section.key`` -> ``section.mode.key``).
RENAMED: dict[str, str] = {
    **{f"sensor.{k}": f"sensor.vision.{k}" for k in _VISION},
    **{f"mpc.osqp_{k}": f"mpc.osqp.{k}" for k in _OSQP},
    **{f"baselines.pi_{k}": f"baselines.pi.{k}" for k in ("kp", "ki")},
    **{f"baselines.adaptive_{k}": f"baselines.adaptive_pi.{k}" for k in _ADAPTIVE},
    "platform.sine_omega_rad_s": "platform.sine.omega_rad_s",
}
# The old keys already named on stderr by this process: a sweep reads its file's keys thousands of times.
_told: set[str] = set()


def _tell(old: str, new: str) -> None:
    if old not in _told:
        _told.add(old)
        print(f"mjland: config: old key {old} read as {new}", file=sys.stderr)


def _move_renamed(out: dict) -> None:
    """Every old flat key of ``out`` (a one-level copy) moved into its mode's section."""
    for old, new in RENAMED.items():
        section, name = old.split(".")
        table = out.get(section)
        if not isinstance(table, dict) or name not in table:
            continue
        _, mode, key = new.split(".")
        sub = table.get(mode, {})
        if not isinstance(sub, dict):
            raise ConfigError(f"{section}.{mode}: expected a table of keys, got {sub!r}")
        if key in sub:
            raise ConfigError(f"{old}: the old name of {new}, which is also given; keep {new} only")
        table[mode] = {**sub, key: table.pop(name)}
        _tell(old, new)

_KOOPMAN_OLD = {"split": "state_first", "weighting": "wls", "b_schedule": "adapt"}
# (old structure, split, weighting, b_schedule) -> the structure that is that law now.
_STRUCTURE = {
    ("full", "min_norm", "paper", "adapt"): "paper_law",
    ("full", "state_first", "wls", "adapt"): "full",
    ("input_affine", "state_first", "wls", "adapt"): "input_affine",
    ("constant_trend", "state_first", "wls", "flow_integral"): "constant_trend",
    ("constant_scaled", "state_first", "wls", "flow_integral"): "constant_scaled",
}
_INPUT_COST = {("none", "zero"): "paper", ("input_gain", "steady"): "steady_gain_scaled"}


def flat_keys(data: dict) -> dict:
    """``{section: {key: value}}`` with each mode's keys back in their old flat spelling (a copy).

    The inverse of ``RENAMED``'s moves: a canonical spelling, for what must not depend on
    which spelling a file used (a sweep's fingerprint).
    """
    out = {k: dict(v) if isinstance(v, dict) else v for k, v in data.items()}
    for old, new in RENAMED.items():
        section, mode, key = new.split(".")
        table = out.get(section)
        sub = table.get(mode) if isinstance(table, dict) else None
        if not isinstance(sub, dict) or key not in sub:
            continue
        assert isinstance(table, dict)
        sub = dict(sub)
        table[old.split(".")[1]] = sub.pop(key)
        if sub:
            table[mode] = sub
        else:
            del table[mode]
    return out


def migrate(data: dict) -> dict:
    """``{section: {key: value}}`` with the old keys translated (a copy); ConfigError where none fits."""
    out = {k: dict(v) if isinstance(v, dict) else v for k, v in data.items()}
    _move_renamed(out)
    k = out.get("koopman")
    if isinstance(k, dict):
        if "min_rank" in k and k.pop("min_rank") != 1:
            raise ConfigError("koopman.min_rank: removed (no shipped configuration used it); delete the key")
        if any(key in k for key in _KOOPMAN_OLD):
            old = tuple([k.get("structure", "input_affine")] + [k.pop(n, d) for n, d in _KOOPMAN_OLD.items()])
            new = _STRUCTURE.get(old)
            if new is None:
                raise ConfigError(
                    "koopman.split: koopman.split, .weighting and .b_schedule are now part of "
                    "koopman.structure ('paper_law': the paper's min-norm law with forgetting on the "
                    "errors; 'constant_trend'/'constant_scaled': B from the flow integral); the "
                    f"combination {old} has no structure"
                )
            k["structure"] = new
    m = out.get("mpc")
    if isinstance(m, dict):
        if "rate_weight" in m and m.pop("rate_weight") != 0:
            raise ConfigError("mpc.rate_weight: removed (no shipped configuration used it); delete the key")
        if "r_scaling" in m or "input_reference" in m:
            old = (m.pop("r_scaling", "none"), m.pop("input_reference", "zero"))
            if old not in _INPUT_COST:
                raise ConfigError(
                    "mpc.r_scaling: mpc.r_scaling and mpc.input_reference are now mpc.input_cost "
                    f"('paper' or 'steady_gain_scaled'); the combination {old} has none"
                )
            m["input_cost"] = _INPUT_COST[old]
    t = out.get("triggers")
    if isinstance(t, dict) and "resolve_on_adaptation" in t:
        out.setdefault("experimental", {})
        if isinstance(out["experimental"], dict):
            out["experimental"]["resolve_on_adaptation"] = t.pop("resolve_on_adaptation")
    return out


__all__ = ["RENAMED", "flat_keys", "migrate"]
