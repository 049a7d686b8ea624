"""Old flat keys (``sensor.width``, ``mpc.osqp_eps_abs``...) load at their new place, saying so."""

import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from mjland.config import Config, ConfigError, legacy, load_toml
from mjland.config.legacy import RENAMED, flat_keys, migrate
from mjland.config.reference import describe

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def _fresh_process_memory(monkeypatch):
    """Each test starts as a new process: no old key named yet."""
    monkeypatch.setattr(legacy, "_told", set())


def _nested(key, value):
    *path, name = key.split(".")
    out = {name: value}
    for p in reversed(path):
        out = {p: out}
    return out


def _another_value(key):
    """A value of ``key`` other than its default that the config accepts."""
    entry = next(e for e in describe(Config()) if e.key == key)
    d = entry.default
    if isinstance(d, bool):
        candidates = [not d]
    elif isinstance(d, str) and d == "nominal":
        candidates = [0.03]
    elif isinstance(d, str):
        candidates = [c.strip("'") for c in entry.allowed.split(" (")[0].split(", ")]
    elif isinstance(d, int):
        candidates = [d + 1, d - 1]
    else:
        candidates = [d * 0.5, d * 2, d + 1]
    for c in candidates:
        if c == d:
            continue
        try:
            Config().with_overrides(_nested(key, c))
        except ConfigError:
            continue
        return c
    raise AssertionError(f"no other value for {key}")


def test_the_renamed_keys_are_every_key_of_the_mode_sections():
    modes = ("sensor.vision.", "mpc.osqp.", "baselines.pi.", "baselines.adaptive_pi.", "platform.sine.")
    assert sorted(RENAMED.values()) == sorted(e.key for e in describe(Config()) if e.key.startswith(modes))


@pytest.mark.parametrize("old", sorted(RENAMED))
def test_an_old_key_maps_to_its_new_place_with_one_line(old, capsys):
    new = RENAMED[old]
    value = _another_value(new)
    section, name = old.split(".")
    got = Config().with_overrides({section: {name: value}})
    assert got == Config().with_overrides(_nested(new, value)) != Config()
    assert capsys.readouterr().err.splitlines() == [f"mjland: config: old key {old} read as {new}"]
    Config().with_overrides({section: {name: value}})  # once a process
    assert capsys.readouterr().err == ""


def test_an_old_key_in_a_file_and_in_set_through_the_cli(tmp_path):
    f = tmp_path / "old.toml"
    f.write_text("[sensor]\nkind = 'vision'\nwidth = 200\n[baselines]\nadaptive_reduction = 0.25\n")
    cmd = [sys.executable, "-m", "mjland", "config", "show", "--config", str(f)]
    cmd += ["--set", "mpc.osqp_max_iter=77"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stderr.splitlines() == [
        "mjland: config: old key sensor.width read as sensor.vision.width",
        "mjland: config: old key baselines.adaptive_reduction read as baselines.adaptive_pi.reduction",
        "mjland: config: old key mpc.osqp_max_iter read as mpc.osqp.max_iter",
    ]
    shown = {line.split(" = ")[0]: line.split(" = ")[1].split()[0] for line in r.stdout.splitlines()}
    assert shown["sensor.vision.width"] == "200" and shown["baselines.adaptive_pi.reduction"] == "0.25"
    assert shown["mpc.osqp.max_iter"] == "77"


def test_an_old_key_beside_its_new_key_is_refused_in_one_line():
    with pytest.raises(ConfigError, match=r"^sensor\.width: the old name of sensor\.vision\.width, which is"):
        Config().with_overrides({"sensor": {"width": 200, "vision": {"width": 300}}})


def test_an_old_override_wins_over_the_new_base_key():
    base = Config().with_overrides({"sensor": {"vision": {"width": 300}}})
    assert base.with_overrides({"sensor": {"width": 200}}).sensor.vision.width == 200


def _committed_configs():
    # runs/example's config.toml as written before the keys moved (commit 79330fc): an old file.
    return [ROOT / "tests" / "config" / "fixtures" / "old_flat_keys_config.toml"]


@pytest.mark.parametrize("path", _committed_configs(), ids=lambda p: str(p.relative_to(ROOT)))
def test_a_committed_config_file_loads_every_key_at_its_place(path):
    raw = tomllib.loads(path.read_text())
    values = {e.key: e.value for e in describe(load_toml(path))}
    written = {f"{s}.{k}": v for s, table in raw.items() for k, v in table.items()}
    assert any(k in RENAMED for k in written)  # an old file: it holds the flat keys
    for key, value in written.items():
        assert values[RENAMED.get(key, key)] == value, key
    # A key added since the file was written loads at its default (old files keep loading).
    defaults = {e.key: e.value for e in describe(Config())}
    newer = set(values) - {RENAMED.get(k, k) for k in written}
    assert {k: values[k] for k in newer} == {k: defaults[k] for k in newer}


def test_the_flat_spelling_inverts_the_move():
    old = Config().to_dict()
    flat = flat_keys(old)
    assert "vision" not in flat["sensor"] and flat["sensor"]["width"] == 160
    assert flat["mpc"]["osqp_eps_abs"] == 1e-6 and flat["baselines"] == flat_keys(migrate(flat))["baselines"]
    assert migrate(flat) == old


def test_a_sweep_spelled_either_way_is_the_same_sweep():
    from mjland.campaigns.sweep.spec import SweepSpec
    from mjland.campaigns.sweep.store import sweep_fingerprint

    new = SweepSpec(n=2, base={"sensor": {"kind": "vision", "vision": {"deck_normal": "homography"}}})
    old = SweepSpec(n=2, base={"sensor": {"kind": "vision", "deck_normal": "homography"}})
    other = SweepSpec(n=2, base={"sensor": {"kind": "vision"}})
    assert sweep_fingerprint(new) == sweep_fingerprint(old) != sweep_fingerprint(other)
