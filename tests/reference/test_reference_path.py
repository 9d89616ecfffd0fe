"""Sampling flight path of section 3.4: analytic derivatives, smoothness at the joints, mission shape."""
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repository root, for `import fmus`

from fmus.reference import PRESETS, SamplingPath  # noqa: E402

PATHS = [SamplingPath(), SamplingPath.from_preset("mass_2p25kg"),
         SamplingPath(start=(1.0, -2.0, 3.0), heading=0.7, pitch=np.radians(-25.0), pitch_time=5.0)]


@pytest.mark.parametrize("path", PATHS)
def test_derivatives_match_central_differences(path):
    """Step 1e-4 s; truncation ~1e-8 * |third derivative|: 1e-8 absolute on velocity and acceleration.
    Points closer than 1e-3 s to a joint are skipped (the jerk jumps there)."""
    dt = 1e-4
    ts = np.linspace(0.0, path.end_time + 5.0, 2001)
    ts = ts[np.min(np.abs(ts[:, None] - np.array(path.joint_times)[None]), axis=1) > 1e-3]
    for t in ts:
        eta, eta_dot, eta_ddot = path.evaluate(t)
        (ep, vp, _), (em, vm, _) = path.evaluate(t + dt), path.evaluate(t - dt)
        np.testing.assert_allclose(eta_dot, (ep - em) / (2 * dt), atol=1e-8)
        np.testing.assert_allclose(eta_ddot, (vp - vm) / (2 * dt), atol=1e-8)


@pytest.mark.parametrize("path", PATHS)
def test_position_velocity_acceleration_continuous_at_every_joint(path):
    assert len(path.joint_times) >= 6
    for t in path.joint_times:
        for before, after in zip(path.evaluate(t - 1e-9), path.evaluate(t + 1e-9)):
            np.testing.assert_allclose(before, after, rtol=0, atol=1e-9)


def test_total_length_is_about_11_m():
    path = SamplingPath()
    ts = np.linspace(0.0, path.end_time, 14001)
    speed = np.array([np.linalg.norm(path.evaluate(t)[1][:3]) for t in ts])
    length = np.sum(0.5 * (speed[1:] + speed[:-1]) * np.diff(ts))
    assert abs(length - 11.0) < 1.1
    assert abs(length - path.length) < 1e-6


def test_pause_holds_the_mass_steps_of_both_missions():
    for path, t_mass in ((SamplingPath(), 71.0), (SamplingPath.from_preset("mass_2p25kg"), 31.0)):
        t0, t1 = path.pause_interval
        assert t0 + 5.0 <= t_mass <= t1 - 5.0
        eta0, *_ = path.evaluate(t0)
        for t in np.linspace(t0, t1, 21):
            eta, eta_dot, eta_ddot = path.evaluate(t)
            np.testing.assert_allclose(eta, eta0, atol=1e-12)           # a fixed point ...
            assert not eta_dot.any() and not eta_ddot.any()             # ... at rest
        assert eta0[2] > path.eta0[2] + 3.0                             # deeper than the start (z down)


def test_commissioning_hold_then_approach_with_bow_down():
    path = SamplingPath()
    start = path.eta0
    for t in np.linspace(0.0, 5.0, 11):
        eta, eta_dot, _ = path.evaluate(t)
        np.testing.assert_array_equal(eta, start)
        assert not eta_dot.any()
    t_start, (t_pause, _) = path.joint_times[0], path.pause_interval
    pick_up = path.evaluate(t_pause)[0]
    line = (pick_up - start)[:3] / np.linalg.norm((pick_up - start)[:3])
    for t in np.linspace(t_start + 0.1, t_pause, 50):
        eta, *_ = path.evaluate(t)
        offset = eta[:3] - start[:3]
        np.testing.assert_allclose(np.cross(offset, line), 0.0, atol=1e-12)  # rectilinear
        assert eta[4] < 0.0                                                 # bow down towards the object
    assert path.evaluate(0.5 * (t_start + t_pause))[0][4] == pytest.approx(np.radians(-15.0))


def test_velocity_vanishes_smoothly_towards_the_object():
    path = SamplingPath()
    t_pause = path.pause_interval[0]
    ts = t_pause - np.array([8.0, 4.0, 2.0, 1.0])
    speeds = np.array([np.linalg.norm(path.evaluate(t)[1][:3]) for t in ts])
    assert np.all(np.diff(speeds) < 0.0)
    np.testing.assert_allclose(speeds[2:] / speeds[1:-1], 0.25, rtol=0.15)   # ~ (t_pause - t)^2


def test_retreat_backwards_with_increasing_speed_then_turn_on_the_spot():
    path = SamplingPath()
    t_retreat = path.pause_interval[1]
    line = path.evaluate(t_retreat)[0][:3] - path.eta0[:3]
    speeds = [np.linalg.norm(path.evaluate(t_retreat + dt)[1][:3]) for dt in (1.0, 2.0, 4.0, 8.0)]
    assert np.all(np.diff(speeds) > 0.0)
    eta, eta_dot, _ = path.evaluate(t_retreat + 10.0)
    assert eta_dot[:3] @ line < 0.0 and eta[5] == path.eta0[5]        # backwards, same heading
    t_turn = path.joint_times[-2]
    eta, eta_dot, _ = path.evaluate(t_turn)
    np.testing.assert_allclose(eta, path.eta0, atol=1e-12)             # back at the start, level
    np.testing.assert_allclose(eta_dot, 0.0, atol=1e-12)
    for t in np.linspace(t_turn, path.end_time + 10.0, 30):
        eta, *_ = path.evaluate(t)
        np.testing.assert_allclose(eta[:5], path.eta0[:5], atol=1e-12)  # on the spot
    assert path.evaluate(path.end_time)[0][5] == pytest.approx(path.eta0[5] + np.pi)


def test_presets_and_invalid_parameters():
    assert set(PRESETS) == {"mass_1kg", "mass_2p25kg"}
    assert SamplingPath.from_preset("mass_1kg").joint_times == SamplingPath().joint_times
    assert SamplingPath.from_preset("mass_2p25kg", pause_time=30.0).pause_interval == (26.0, 56.0)
    with pytest.raises(ValueError, match="preset"):
        SamplingPath.from_preset("mass_3kg")
    with pytest.raises(ValueError, match="approach_time"):
        SamplingPath(approach_time=0.0)
    with pytest.raises(ValueError, match="pitch_time"):
        SamplingPath(pitch_time=60.0)
    with pytest.raises(ValueError, match="pitch"):
        SamplingPath(pitch=np.radians(70.0))
