"""The scorer's numbers on series whose errors are known in closed form."""
import numpy as np
import pytest

from validation.score import attitude_score, heave_rmse, joint_replay_error, still_window, trim_error

T = np.arange(0.0, 20.0, 0.01)
OMEGA = 2 * np.pi / 4.0        # a 4 s swing


def measured(times):
    return 0.05 * np.sin(OMEGA * times), 0.1 * np.sin(OMEGA * times)


def test_a_constant_offset_is_its_own_rmse_and_max():
    phi, theta = measured(T)
    score = attitude_score(T, phi + np.radians(0.5), theta - np.radians(1.5), measured)
    assert score.pitch_rmse == pytest.approx(1.5, abs=1e-9)
    assert score.pitch_max == pytest.approx(1.5, abs=1e-9)
    assert score.roll_rmse == pytest.approx(0.5, abs=1e-9)


def test_a_sine_error_has_rmse_amplitude_over_root_two():
    phi, theta = measured(T)
    error = np.radians(2.0) * np.sin(3.0 * T)
    score = attitude_score(T, phi, theta + error, measured)
    assert score.pitch_rmse == pytest.approx(2.0 / np.sqrt(2), rel=5e-3)   # 20 s: not whole periods
    assert score.pitch_max == pytest.approx(2.0, rel=1e-3)


def test_the_best_shift_finds_a_model_that_runs_late():
    late = 0.36
    phi, theta = measured(T - late)       # the model is the measurement delayed by 0.36 s
    score = attitude_score(T, phi, theta, measured)
    assert score.shift_s == pytest.approx(late, abs=1e-9)
    assert score.pitch_rmse_shifted < 1e-9 < score.pitch_rmse


def test_heave_compares_displacements_not_positions():
    z_model = 3.0 - 0.02 * T
    z_measured = -1.0 - 0.02 * T + 0.1
    assert heave_rmse(T, z_model, z_measured) == pytest.approx(0.0, abs=1e-12)
    assert heave_rmse(T, z_model, z_measured - 0.01 * T) == pytest.approx(0.01 * np.sqrt(np.mean(T * T)), rel=1e-9)


def test_joint_replay_error_in_degrees():
    t_model = np.arange(0.0, 10.0, 0.02)
    q_model = np.column_stack([np.sin(t_model + j) for j in range(4)])
    q_model[:, 2] += np.radians(0.1)

    def record(times):
        inside = times <= 8.0                  # the log ends at 8 s: NaN beyond, not scored
        return np.where(inside[:, None], np.column_stack([np.sin(times + j) for j in range(4)]), np.nan)

    rms, worst = joint_replay_error(t_model, q_model, record)
    assert rms == pytest.approx(0.1, abs=1e-9) and worst == pytest.approx(0.1, abs=1e-9)


def test_trim_error_is_the_mean_attitude_before_the_arm_moves():
    window = still_window(0.0, 8.0)
    assert window == (0.0, 8.0 - 0.2)
    roll, pitch = trim_error((0.0, 8.0), 0.01, 0.02, measured)      # a whole number of swings: mean zero
    assert roll == pytest.approx(np.degrees(0.01), abs=1e-9) and pitch == pytest.approx(np.degrees(0.02), abs=1e-9)
    assert still_window(0.0, 0.9) is None and still_window(0.0, None) is None
