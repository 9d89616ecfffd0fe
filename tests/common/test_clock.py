"""Time on the step grid (fmus/common/clock.py): every unit computes the same numbers whether the host
passes exact communication points (our master: tick / TICKS_PER_SECOND) or sums its steps as
OMSimulator does (t += h, the step passed as the difference of two sums)."""
import math

import numpy as np
import pytest

from cosim.catalog import CATALOG
from cosim.system import TICKS_PER_SECOND
from fmus.common.clock import StepClock, whole_steps
from fmus.controller.robust import SampleAge

H = 0.01
STEPS = 14000                  # a 140 s mission of 10 ms steps
# units whose outputs are a continuous function of the host's float time (paths): equal to the rounding of
# that time (the summed time stays within 1e-10 s of the exact one over the run, the paths move < 1 m/s)
CONTINUOUS_IN_TIME = {"reference": 1e-10, "arm_reference": 1e-10}
# parameters that switch on each unit's time-based decisions (samples, delays, stage timers, wraps)
PARAMETERS = {
    "navigation": {"preset": "bluerov2", "latency": 0.05, "seed": 1},
    "controller": {"sample_age": True, "supervisor": True, "sup_growth_arm_time": 0.5, "sup_dwell": 1.0,
                   "sup_freeze_dwell": 0.5, **{f"sup_error_bound[{k}]": 1.0 for k in range(1, 7)},
                   **{f"transport_latency[{k}]": 0.06 for k in range(1, 7)},
                   **{f"design_latency[{k}]": 0.12 for k in range(1, 7)}},
    "manipulator": {"load_cell_latency": 0.03, "load_cell_sigma_force": 0.5},
    "vehicle": {"current_sigma": 0.05, "current_tau": 20.0},
}


def exact_times():
    """Our master's communication points and steps: integer ticks."""
    ticks = round(H * TICKS_PER_SECOND)
    return [(k * ticks / TICKS_PER_SECOND, ticks / TICKS_PER_SECOND) for k in range(STEPS)]


def summed_times():
    """OMSimulator's (SystemWC::doStep): tNext = time + h, the step tNext - time, time = tNext."""
    times, t = [], 0.0
    for _ in range(STEPS):
        t_next = t + H
        times.append((t, t_next - t))
        t = t_next
    return times


def held_inputs(k, n, bounds, zero):
    """Input values at step k: slow sines sampled every 10 steps and quantised to 0.05 (held samples that
    repeat, as a navigation unit's are), inside each input's declared bounds; 0 where `zero` is set (an
    arm's reflected inertia, which must stay positive semi-definite)."""
    phase = np.arange(n)
    values = 0.05 * np.round(10.0 * np.sin(0.02 * (k // 10) * (1.0 + 0.1 * phase) + phase))
    return np.where(zero, 0.0, np.clip(values, bounds[:, 0], bounds[:, 1]))


def make_slave(name):
    """A fresh instance of the slave class of catalogue unit `name`."""
    entry = CATALOG[name]
    module = __import__(f"fmus.{entry.package}.{entry.module}", fromlist=[entry.cls])
    return getattr(module, entry.cls)(instance_name=name, resources=None)


def output_names(name):
    """The Real outputs of unit `name`, in the order of run_unit's columns."""
    return [row["name"] for row in make_slave(name).describe()
            if row["causality"] == "output" and row["type"] == "Real"]


def run_unit(name, times):
    """Every Real output of unit `name` after each step of `times`, stepped in process (its slave class)."""
    slave = make_slave(name)
    rows = {row["name"]: row for row in slave.describe()}
    for parameter, value in PARAMETERS.get(name, {}).items():
        row = rows[parameter]
        getattr(slave, f"set_{row['type'].lower()}")([row["vr"]], [value])
    inputs = [row for row in rows.values() if row["causality"] == "input" and row["type"] == "Real"]
    outputs = [row["vr"] for row in rows.values() if row["causality"] == "output" and row["type"] == "Real"]
    bounds = np.array([[-np.inf if r["min"] is None else r["min"], np.inf if r["max"] is None else r["max"]]
                       for r in inputs]).reshape(-1, 2)
    zero = np.array([r["name"].startswith("M_m_") for r in inputs], dtype=bool)
    slave.setup_experiment(0.0, STEPS * H, None)
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()
    result = []
    for k, (t, h) in enumerate(times):
        if inputs:
            slave.set_real([r["vr"] for r in inputs], held_inputs(k, len(inputs), bounds, zero))
        assert slave.do_step(t, h), [m.msg for m in slave.log_queue][-3:]
        result.append(slave.get_real(outputs))
    return np.array(result)


def test_the_summed_times_carry_the_rounding_the_units_must_not_see():
    summed, exact = summed_times(), exact_times()
    assert summed[2][1] == 0.009999999999999998 and exact[2][1] == 0.01
    assert summed[7100][0] == 70.99999999999942 and exact[7100][0] == 71.0
    assert max(abs(a[0] - b[0]) for a, b in zip(summed, exact)) < 1e-10


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(CATALOG))
def test_every_unit_gives_the_same_outputs_for_summed_and_exact_times(name):
    exact, summed = run_unit(name, exact_times()), run_unit(name, summed_times())
    assert np.ptp(exact, axis=0).max() > 0.0                   # the outputs move
    if name == "controller":                                   # every stage of the supervisor, so its timers
        stages = exact[:, output_names(name).index("supervisor_stage")]
        assert set(stages) == {0.0, 1.0, 2.0, 3.0} and np.count_nonzero(np.diff(stages)) == 8
    if name in CONTINUOUS_IN_TIME:
        np.testing.assert_allclose(summed, exact, rtol=0.0, atol=CONTINUOUS_IN_TIME[name])
    else:
        np.testing.assert_array_equal(summed, exact)


def test_the_arm_reference_closes_the_jaws_at_the_grid_point_of_t_grip():
    grip = {key: run_unit("arm_reference", times)[:, -1] for key, times in
            (("exact", exact_times()), ("summed", summed_times()))}
    for values in grip.values():                               # row k: after the step ending at (k + 1) h
        assert values[7098] == 0.0 and values[7099] == 1.0


def test_a_sample_age_wraps_on_whole_steps_whatever_the_rounding_of_the_steps():
    # a 10 Hz sample that repeats its value (a quantised depth at rest): the age wraps at the period, 0 on
    # every tenth step; with OMSimulator's steps from step 11 on (0.009999999999999995, ...) a float
    # sum of ten steps fell below the period they measured first, and the age was a whole period
    steps = [h for _, h in summed_times()[11:42]]
    for hs in ([H] * 31, steps):
        ages = SampleAge(np.zeros(6))
        horizons = [ages.update(h, np.full(6, float(min(k // 10, 1)))).copy() for k, h in enumerate(hs)]
        assert [round(horizon[2] / H) for horizon in horizons[10:31:10]] == [0, 0, 0]
        assert [round(horizon[2] / H) for horizon in horizons[21:30]] == list(range(1, 10))


def test_the_clock_counts_grid_points_and_refuses_a_step_off_them():
    clock = StepClock()
    assert clock.advance(0.0, 0.01) == 0.01 and (clock.t0, clock.h, clock.k) == (0.0, 0.01, 1)
    t = 0.01
    for _ in range(7099):
        assert clock.advance(t, (t + 0.01) - t) == 0.01                # the grid's h, not the host's rounding
        t += 0.01
    assert clock.k == 7100 and t != 71.0 and clock.reached(71.0) and not clock.reached(71.0 + 1e-3)
    assert clock.advance(t, 71.0 - t) == 0.0 and clock.k == 7100   # the host's remainder: a step of nothing
    with pytest.raises(ValueError, match="needs a fixed step"):
        clock.advance(71.0, 0.02)
    assert clock.advance(71.0, 0.005) == 0.005 and clock.cut and clock.k == 7100   # a last step cut short
    with pytest.raises(ValueError, match=r"then a last step cut short\): this unit needs a fixed step"):
        clock.advance(71.005, 0.005)
    assert whole_steps(0.05, 0.01) == 5 and whole_steps(0.0500001, 0.01) == 6 and whole_steps(0.0, 0.01) == 0
    assert whole_steps(0.05 + 0.01 * 1e-7, 0.01) == 5 and math.isclose(clock.h * clock.k, 71.0)
