"""The realistic Jacobi mission under OMSimulator's time (the sum of its steps, each step passed as the
difference of two sums) gives our master's numbers: the units take time on their step grid
(fmus/common/clock.py). Before they did, the sample age of the controller wrapped a step apart at
t = 2.15 s and the vehicle ended 8.54 mm apart (docs/ssp.md)."""
import numpy as np
import pytest

from conftest import ROOT
from cosim import runner
from cosim.scenario import load
from cosim.system import build_system

pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("summed_time")]


def summing(algorithm):
    """`algorithm` stepped as OMSimulator's SystemWC steps: t_next = t + h, the step t_next - t."""
    inner, state = algorithm.step, {}

    def step(time, h):
        t = state.setdefault("t", time)
        t_next = t + h
        inner(t, t_next - t)
        state["t"] = t_next
    algorithm.step = step
    return algorithm


def test_the_realistic_jacobi_mission_is_the_same_under_summed_time(monkeypatch):
    scenario = load(ROOT / "scenarios" / "sampling_1kg_realistic_jacobi.yaml")
    exact = runner.run_system(build_system(scenario, mode="in-process"), None)
    make = runner.make_algorithm
    monkeypatch.setattr(runner, "make_algorithm", lambda scheme: summing(make(scheme)))
    summed = runner.run_system(build_system(scenario, mode="in-process"), None)
    assert exact.complete and summed.complete and exact.columns == summed.columns
    a, b = np.array(exact.rows), np.array(summed.rows)
    position = [exact.columns.index(f"vehicle.{n}") for n in "xyz"]
    still = a[:, 0] < 5.0                                   # the path holds still until 5 s: no float time enters
    np.testing.assert_array_equal(b[still], a[still])
    assert np.abs(b[:, position] - a[:, position]).max() < 1e-9
