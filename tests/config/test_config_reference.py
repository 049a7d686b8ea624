"""`mjland config show` lists every key of the dataclasses, its meaning and range; the checks use it."""

import dataclasses
import json
import re
import subprocess
import sys
import typing

import pytest

from mjland.cli import main
from mjland.config import CameraConfig, Config, ConfigError, OSQPConfig
from mjland.config.keys import Choice, Int, Real
from mjland.config.reference import describe, markdown_table
from mjland.config.rules import RULES


def _leaf_keys(cls, prefix=""):
    """Every leaf field's dotted name, found from the type hints alone (not the key declarations)."""
    out = []
    for name, hint in typing.get_type_hints(cls).items():
        if name not in {f.name for f in dataclasses.fields(cls)}:
            continue
        if dataclasses.is_dataclass(hint):
            out += _leaf_keys(hint, f"{prefix}{name}.")
        else:
            out.append(f"{prefix}{name}")
    return out


def _show(capsys, *args):
    assert main(["config", "show", "--json", *args]) == 0
    out = capsys.readouterr()
    return {e["key"]: e for e in json.loads(out.out)}, out.err


def test_config_show_json_lists_exactly_the_dataclasses_fields(capsys):
    shown, err = _show(capsys, "--defaults")
    keys = _leaf_keys(Config)
    assert list(shown) == keys and len(keys) > 100 and err == ""
    assert "sensor.vision.width" in shown and "mpc.osqp.eps_abs" in shown and "baselines.pi.kp" in shown
    assert "baselines.adaptive_pi.gain_start" in shown and "sensor.width" not in shown
    default = Config()
    for key, e in shown.items():
        obj = default
        for part in key.split("."):
            obj = getattr(obj, part)
        assert e["value"] == e["default"] == obj, key


def test_every_key_has_one_line_of_meaning_and_its_allowed_values():
    for e in describe(Config()):
        assert e.meaning.strip() and "\n" not in e.meaning, e.key
        assert e.allowed.strip() and "\n" not in e.allowed, e.key


def _section_and_name(key):
    *path, name = key.split(".")
    return path, name


def _nested(key, value):
    *path, name = key.split(".")
    out = {name: value}
    for p in reversed(path):
        out = {p: out}
    return out


def _allowed(key):
    path, name = _section_and_name(key)
    cls = Config
    for p in path:
        cls = typing.get_type_hints(cls)[p]
    return {f.name: f for f in dataclasses.fields(cls)}[name].metadata["allowed"]


def _outside(allowed):
    """Values the declared range refuses (a step past each end, or not a choice)."""
    if isinstance(allowed, Real):
        step = max(abs(allowed.hi - allowed.lo), 1.0)
        return [allowed.lo - step, allowed.hi + step] + ([allowed.lo] if allowed.lo_open else [])
    if isinstance(allowed, Int):
        return [allowed.lo - 1] + ([allowed.hi + 1] if allowed.hi < 2**63 - 1 else [])
    if isinstance(allowed, Choice):
        return ["no-such-choice", 12345]
    return [{"not": "a value"}]


@pytest.mark.parametrize("key", [e.key for e in describe(Config())])
def test_the_checks_refuse_what_the_listed_range_excludes(key):
    for value in _outside(_allowed(key)):
        with pytest.raises(ConfigError, match=f"^{re.escape(key)}: "):
            Config().with_overrides(_nested(key, value))


def test_a_range_is_listed_as_it_is_checked():
    shown = {e.key: e.allowed for e in describe(Config())}
    assert shown["sensor.vision.width"] == "integer in [16, 640]"
    assert shown["run.x_ref"] == "[-1, 0)"
    assert shown["triggers.beta"] == "(0, 1]"
    assert shown["sensor.kind"] == "'vision', 'synthetic'"
    assert shown["vehicle.motor_time_constant_s"] == "'nominal' or [0, 0.5]"


def test_config_show_with_set_and_a_file_shows_the_values(capsys, tmp_path):
    f = tmp_path / "c.toml"
    f.write_text("[run]\nh0_m = 7.5\n[mpc.osqp]\nmax_iter = 99\n")
    shown, err = _show(capsys, "--config", str(f), "--set", "sensor.vision.width=320", "--sensor", "vision")
    assert err == ""
    assert shown["sensor.vision.width"]["value"] == 320 and shown["sensor.vision.width"]["default"] == 160
    assert shown["run.h0_m"]["value"] == 7.5 and shown["mpc.osqp.max_iter"]["value"] == 99
    assert shown["sensor.kind"]["value"] == "vision"
    assert main(["config", "show", "--set", "baselines.pi.kp=12.5"]) == 0
    text = capsys.readouterr().out
    line = next(x for x in text.splitlines() if x.startswith("baselines.pi.kp "))
    assert line.startswith("baselines.pi.kp = 12.5 ") and "default 40.0" in line and "(0, 10000]" in line


def _cli(*args):
    cmd = [sys.executable, "-m", "mjland", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


#: One violation of each rule between sections: rule -> (--set items, the key its line names).
RULE_CASES = {
    "_max_time_holds_a_step": (["run.max_time_s=0.005", "scene.control_dt_s=0.01"], "run.max_time_s"),
    "_failsafe_knows_the_start": (
        ["failsafe.max_start_height_m=3", "run.h0_m=5"], "failsafe.max_start_height_m"
    ),
    "_timing_sees_the_pad": (["guidance.timing=quiescent", "sensor.kind=synthetic"], "guidance.timing"),
}


def test_every_rule_between_sections_has_a_case():
    assert set(RULE_CASES) == {r.__name__ for r in RULES}


@pytest.mark.parametrize("rule", sorted(RULE_CASES))
def test_each_rule_between_sections_is_one_line_exit_2(rule):
    items, key = RULE_CASES[rule]
    r = _cli("config", "show", *[a for item in items for a in ("--set", item)])
    assert r.returncode == 2 and r.stdout == ""
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"mjland: error: {key}: "), r.stderr


def test_config_show_refuses_defaults_with_a_set_in_one_line():
    r = _cli("config", "show", "--defaults", "--set", "run.h0_m=3")
    assert r.returncode == 2 and r.stderr.strip().splitlines() == [
        "mjland: error: --defaults: lists the defaults, so it takes no --set; drop one of them"
    ]


def test_a_bad_value_in_a_nested_section_is_one_line_naming_it():
    r = _cli("config", "show", "--set", "mpc.osqp.scaling=101")
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [
        "mjland: error: mpc.osqp.scaling: must be an integer in [0, 100], got 101"
    ]
    r = _cli("config", "show", "--set", "sensor.vision=3")
    assert r.returncode == 2
    assert r.stderr.strip() == "mjland: error: sensor.vision: expected a table of keys, got 3"


def test_the_docs_table_is_the_reference():
    table = markdown_table(Config())
    rows = [line for line in table.splitlines()[2:]]
    assert len(rows) == len(describe(Config()))
    assert "| `sensor.vision.width` | `160` | integer in [16, 640] | " in table


def test_the_runtime_params_take_their_defaults_from_the_sections():
    from mjland.control.osqp_solver import OSQPSettings
    from mjland.sensing.camera_effects import CameraEffectsParams

    assert OSQPSettings.of(OSQPConfig()) == OSQPSettings()
    assert CameraEffectsParams.of(CameraConfig()) == CameraEffectsParams()
    assert not CameraConfig().enabled and CameraConfig(blur_samples=9).enabled
    assert CameraConfig(latency_s=0.02).enabled and not CameraConfig(light_step_time_s=3.0).enabled
    settings = OSQPSettings.of(OSQPConfig(eps_abs=1e-4, max_iter=10, polishing=True, scaling=3))
    assert (settings.eps_abs, settings.max_iter, settings.polishing, settings.scaling) == (1e-4, 10, True, 3)


def test_the_camera_effects_accept_exactly_the_camera_sections_ranges():
    from mjland.sensing.camera_effects import CameraEffectsParams

    own = {f.name for f in dataclasses.fields(CameraEffectsParams)}
    shared = [f for f in dataclasses.fields(CameraConfig) if f.name in own and f.name != "light_step_time_s"]
    assert len(shared) == 9
    for f in shared:
        allowed = f.metadata["allowed"]
        for end in (allowed.lo, allowed.hi):
            CameraEffectsParams(**{f.name: end})  # the section's ends are the params' too
        for value in _outside(allowed):
            with pytest.raises(ValueError, match=f.name):
                CameraEffectsParams(**{f.name: value})


def test_the_docs_configuration_page_lists_every_key_config_show_lists(capsys):
    """docs/configuration.md (the site's reference page) names each key `config show --json` names, once."""
    from mjland.campaigns.doc_tables import repo_root

    shown, _ = _show(capsys, "--defaults")
    page = (repo_root() / "docs" / "configuration.md").read_text()
    table = page.split("<!-- table: config -->", 1)[1].split("<!-- /table -->", 1)[0]
    listed = re.findall(r"^\| `([a-z0-9_.]+)` \|", table, flags=re.M)
    assert listed == list(shown)
