"""The [guidance] section: its defaults, its checks, and the command line's --set of it."""

import subprocess
import sys

import pytest

from mjland.config import Config, ConfigError


def test_position_hold_is_off_by_default_and_switchable_per_run():
    assert not Config().guidance.position_hold
    assert Config().with_overrides({"guidance": {"position_hold": True}}).guidance.position_hold


@pytest.mark.parametrize("bad, match", [
    ({"tilt_near_deg": 25.0, "tilt_far_deg": 20.0}, "guidance.tilt_near_deg"),
    ({"omega_rad_s": 0.0}, "guidance.omega_rad_s"),
    ({"pad_frame_divisor": 0}, "guidance.pad_frame_divisor"),
    ({"position_hold": "yes"}, "guidance.position_hold"),
])  # fmt: skip
def test_bad_values_are_refused_naming_the_key(bad, match):
    with pytest.raises(ConfigError, match=match):
        Config().with_overrides({"guidance": bad})


def test_bad_value_on_the_command_line_is_one_line_and_exit_2(tmp_path):
    argv = [sys.executable, "-m", "mjland", "land", "--set", "guidance.tilt_near_deg=25"]
    argv += ["--out", str(tmp_path / "r")]
    out = subprocess.run(argv, capture_output=True, text=True, timeout=120)
    assert out.returncode == 2
    assert out.stderr.strip().count("\n") == 0 and "guidance.tilt_near_deg" in out.stderr


MARKED_VISION = {"sensor": {"kind": "vision"}, "platform": {"marking": "aruco"}}


def test_timing_is_off_by_default_and_quiescent_on_a_marked_deck_with_the_camera():
    g = Config().guidance
    assert (g.timing, g.timing_hold_height_m) == ("none", 1.5)
    assert (g.timing_max_wait_s, g.timing_margin_sigmas) == (30.0, 2.0)
    cfg = Config().with_overrides({**MARKED_VISION, "guidance": {"timing": "quiescent"}})
    assert cfg.guidance.timing == "quiescent"


@pytest.mark.parametrize("bad, match", [
    ({"timing": "soon"}, "guidance.timing"),
    ({"timing_hold_height_m": 0.1}, "guidance.timing_hold_height_m"),
    ({"timing_max_wait_s": -1.0}, "guidance.timing_max_wait_s"),
    ({"timing_margin_sigmas": 9.0}, "guidance.timing_margin_sigmas"),
])  # fmt: skip
def test_bad_timing_values_are_refused_naming_the_key(bad, match):
    with pytest.raises(ConfigError, match=match):
        Config().with_overrides({**MARKED_VISION, "guidance": bad})


@pytest.mark.parametrize("world", [
    {"platform": {"marking": "aruco"}},  # the synthetic sensor: no frames, no pad
    {"sensor": {"kind": "vision"}},  # the unmarked deck
])  # fmt: skip
def test_timing_without_a_pad_to_see_is_refused_not_silently_off(world):
    with pytest.raises(ConfigError, match=r"^guidance\.timing: 'quiescent' needs the deck's pose"):
        Config().with_overrides({**world, "guidance": {"timing": "quiescent"}})
