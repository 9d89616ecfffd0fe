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


def test_a_run_that_ended_before_its_pick_up_says_so_and_measures_nothing_of_it():
    # issue 31: a run stopped at 7 s printed "U16(1,1): 0.040 before the pick-up" of a pick-up at 71 s
    t = np.round(np.arange(0.0, 7.0, 0.01), 2)
    columns = ["time", "controller.U16_11"]
    metrics = compute(columns, np.column_stack([t, 0.04 + 0 * t]).tolist(), pickups=[71.0], ended=7.0)
    assert metrics["pickups_not_reached"] == [71.0] and "U16_11_before_pickups" not in metrics
    lines = describe(metrics)
    assert lines[0] == "the run ended at t = 7 s, before its stop time: what follows covers the time it ran"
    assert "pick-up at t = 71 s: not reached (the run ended before it)" in lines
    assert not any("before the pick-up" in line for line in lines)
    complete = compute(columns, np.column_stack([t, 0.04 + 0 * t]).tolist(), pickups=[5.0])
    assert "pickups_not_reached" not in complete and "ended_early_s" not in complete
    assert complete["U16_11_before_pickups"] == [0.04]


def test_an_arm_run_that_ended_before_the_grasp_says_it_was_not_reached_not_that_it_failed():
    t = np.round(np.arange(0.0, 68.0, 0.5), 2)
    names = ["held_mass", "grasped", "grasp_distance", "grasp_misses", "over_rating"]
    columns = ["time"] + [f"manipulator.{n}" for n in names]
    rows = np.column_stack([t, 0 * t, 0 * t, -1.0 + 0 * t, 0 * t, 0 * t]).tolist()   # the jaws never closed
    stopped = [line for line in describe(compute(columns, rows, ended=68.0)) if line.startswith("manipulator:")]
    assert stopped == ["manipulator: grasp not reached: the run ended at t = 68 s, before the jaws closed"]
    ran = [line for line in describe(compute(columns, rows)) if line.startswith("manipulator:")]
    assert ran == ["manipulator: GRASP NEVER TRIED: the jaws did not close"]
