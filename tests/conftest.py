"""Shared fixtures: Scenes built from config overrides, always closed after the test."""

import signal

import pytest

from mjland.config import Config

# The signal tests need the dispositions an interactive start gives: a shell's background job
# (`cmd &`) starts with SIGINT ignored and nohup with SIGHUP ignored, and an ignored signal
# stays ignored in every process the tests start.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)
if signal.getsignal(signal.SIGHUP) is signal.SIG_IGN:
    signal.signal(signal.SIGHUP, signal.SIG_DFL)

#: The flight time of a stand-in landing (``short_landings``): 10 control steps.
SHORT_LANDING_S = 0.1


def shorten_landings(monkeypatch):
    """Every ``mjland.landing.land`` in this process flies 0.1 s (until ``monkeypatch`` undoes it)."""
    import mjland.landing

    real = mjland.landing.land

    def land(config, **kwargs):
        short = min(config.run.max_time_s, SHORT_LANDING_S)
        return real(config.with_overrides({"run": {"max_time_s": short}}), **kwargs)

    monkeypatch.setattr(mjland.landing, "land", land)
    return land


@pytest.fixture
def short_landings(monkeypatch):
    """Every ``mjland.landing.land`` in this process flies 0.1 s: a fake unit of work for campaigns.

    Compare and sweep orchestration (folders, tables, resumption, figures) is checked on
    real run folders in milliseconds; what the landings measure is checked elsewhere.
    """
    return shorten_landings(monkeypatch)


@pytest.fixture
def make_scene():
    """make_scene(**{section: {key: value}}) -> an open Scene, closed at teardown."""
    from mjland.sim.scene import Scene

    scenes = []

    def make(**overrides):
        scene = Scene(Config().with_overrides(overrides))
        scenes.append(scene)
        return scene

    yield make
    for s in scenes:
        s.close()
