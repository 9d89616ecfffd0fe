"""The run summary's metric lines (mission/metrics.py) on small synthetic recordings."""
import numpy as np

from mission.metrics import compute, describe

POSE = ("x", "y", "z", "phi", "theta", "psi")


def pose_recording(heave_error):
    """Columns and rows of a vehicle that tracks a still reference but for `heave_error(t)` [m]."""
    t = np.arange(0.0, 60.01, 0.1)
    columns = ["time"] + [f"vehicle.{n}" for n in POSE] + [f"reference.{n}_r" for n in POSE]
    data = np.zeros((len(t), len(columns)))
    data[:, 0] = t
    data[:, 3] = heave_error(t)
    return columns, data.tolist()


def pickup_line(heave_error):
    columns, rows = pose_recording(heave_error)
    lines = describe(compute(columns, rows, pickups=[30.0]))
    return next(line for line in lines if line.startswith("pick-up at t = 30 s"))


def test_a_deviation_that_stays_under_2_cm_is_never_above_it():
    line = pickup_line(lambda t: 0.01 * np.exp(-np.abs(t - 31.0)))
    assert line.endswith("never above 2 cm") and "back under" not in line and "peak heave deviation 1.00 cm" in line


def test_a_deviation_above_2_cm_says_when_it_came_back():
    line = pickup_line(lambda t: np.where((t >= 30.0) & (t <= 33.05), 0.03, 0.0))
    assert line.endswith("back under 2 cm after 3.00 s") and "never" not in line


def norms_recording(stop, drift_law=5, drift=0.01):
    """A controller's U16_11 and U_norm_1..16 at 1 s; U_drift_law's norm ramps by `drift` (relative) over
    the last 10 min, the others are constant."""
    t = np.arange(0.0, stop + 0.5, 1.0)
    columns = ["time", "controller.U16_11"] + [f"controller.U_norm_{i}" for i in range(1, 17)]
    data = np.ones((len(t), len(columns)))
    data[:, 0] = t
    data[:, 1 + drift_law] = 1.0 + drift * np.clip((t - (t[-1] - 600.0)) / 600.0, 0.0, 1.0)
    data[:, 1 + drift_law] /= data[-1, 1 + drift_law]            # relative to its final value
    return columns, data.tolist()


def test_a_long_run_reports_the_change_of_any_U_i_over_the_last_10_min():
    lines = describe(compute(*norms_recording(1500.0)))
    line = next(line for line in lines if line.startswith("change of any U_i over the last 10 min"))
    assert "at most 0.990 % (U_5;" in line          # ptp 0.01 / 1.01 of the final norm


def test_a_run_under_20_min_reports_no_settled_change():
    lines = describe(compute(*norms_recording(1100.0)))
    assert lines and not any("over the last 10 min" in line for line in lines)
