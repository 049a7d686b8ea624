"""The flow hold's correction bound (``vehicle.lateral_correction_max_deg``): a tilt limit about the trim."""

import math

import pytest

from mjland.config import ConfigError, VehicleConfig
from mjland.sim.vehicle import InnerLoop, VehicleParams

P = VehicleParams(mass_kg=1.3, gravity_mps2=9.81, inertia_kgm2=(0.01, 0.01, 0.02),
                  rotor_xy_m=((0.1, 0.1), (-0.1, 0.1), (-0.1, -0.1), (0.1, -0.1)),
                  yaw_torque_per_n=(0.01, -0.01, 0.01, -0.01), thrust_max_n=13.0)  # fmt: skip


def _trimmed(corr_deg, steps=600, flow=(0.2, -0.1)):
    """A loop whose integral has learned a trim from a steady drift (the wind's)."""
    loop = InnerLoop(P, VehicleConfig(lateral_correction_max_deg=corr_deg))
    for _ in range(steps):
        loop.tilt_command(flow)
    return loop


def test_off_by_default_and_equal_to_the_unbounded_hold_for_small_corrections():
    assert VehicleConfig().lateral_correction_max_deg == 0.0
    a, b = _trimmed(0.0), _trimmed(6.0)
    assert a.trim_rad == b.trim_rad
    small = (0.3, 0.2)  # k f = 0.03 rad, 1.7 deg: inside the bound
    assert a.tilt_command(small) == pytest.approx(b.tilt_command(small), abs=1e-15)


def test_near_the_deck_the_correction_is_held_to_its_bound_about_the_trim():
    """A lateral drift of 0.5 m/s at 0.1 m is a flow of 5 1/s: 29 deg of correction unbounded, 6 bounded."""
    a, b = _trimmed(0.0), _trimmed(6.0)
    trim_roll, trim_pitch = b.trim_rad
    assert abs(math.degrees(trim_pitch)) > 6.0  # a trim worth the name (0.1 x 0.2 x 6 s = 0.12 rad)
    big = (5.0, -5.0)
    roll, pitch = b.tilt_command(big)
    ki = b.k_i
    # The integral moved by one step of the big flow too; the correction is the bound, exactly.
    trim_pitch2, trim_roll2 = -ki * b.flow_integral[0], -ki * b.flow_integral[1]
    assert pitch == pytest.approx(trim_pitch2 - math.radians(6.0))
    assert roll == pytest.approx(trim_roll2 + math.radians(6.0))
    ra, pa = a.tilt_command(big)
    assert abs(pa - trim_pitch2) > math.radians(20.0)  # unbounded: the 30 deg limit's business
    assert abs(pitch) <= math.radians(30.0) and abs(pa) <= math.radians(30.0)


def test_a_bound_out_of_range_is_refused_in_one_line():
    with pytest.raises(ConfigError, match=r"^vehicle\.lateral_correction_max_deg"):
        VehicleConfig(lateral_correction_max_deg=-1.0)
