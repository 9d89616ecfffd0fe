"""A recorded row is one instant: an output with direct feed-through (the arm's jaw position on the
vehicle's pose) is refreshed from the inputs of the row's time before the row is recorded (algorithm.py
`refresh`), in either scheme; a unit that cannot be refreshed has its columns named as lagging."""
from pathlib import Path

import numpy as np
import pytest

from cosim.observers.recorder import lagging_columns
from cosim.scenario import load
from cosim.system import build_system
from fmus.manipulator.data import ArmData
from fmus.manipulator.kinematics import jaw_ned
from mission import run_mission

ROOT = Path(__file__).resolve().parents[2]
POSE = ["x", "y", "z", "phi", "theta", "psi"]


def arm_run(tmp_path, algorithm, stop=2.0):
    """The first seconds of the arm scenario, the arm unfolding at once (its order: the arm before the
    vehicle, so the vehicle's pose changes after the arm has stepped)."""
    scenario = load(ROOT / "scenarios" / "sampling_1kg_arm.yaml")
    scenario.spec.stop = stop
    scenario.spec.units["arm_reference"].parameters = {"t_deploy": 0.2, "unfold_time": 6.5}
    if algorithm == "jacobi":
        scenario.spec.algorithm.type = "jacobi"
    system = build_system(scenario, mode="in-process")
    result = run_mission(system, tmp_path / f"{algorithm}.csv")
    assert result.complete, result.error
    return system, result


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_the_jaw_in_a_row_is_the_forward_kinematics_of_the_same_rows_pose(tmp_path, algorithm):
    system, result = arm_run(tmp_path, algorithm)
    assert system.order.index("manipulator") < system.order.index("vehicle")
    rows, col = np.array(result.rows), result.columns.index
    arm = ArmData.from_yaml()
    worst = 0.0
    for row in rows[1:]:
        eta = row[[col(f"vehicle.{n}") for n in POSE]]
        q = row[[col(f"manipulator.q_{j}") for j in range(1, 5)]]
        ee = row[[col(f"manipulator.ee_{a}") for a in "xyz"]]
        worst = max(worst, np.max(np.abs(ee - jaw_ned(arm, q, eta))))
    assert worst <= 1e-12, worst
    # the check can fail: the previous row's pose puts the jaw elsewhere by the vehicle's motion in a step
    previous = rows[-2][[col(f"vehicle.{n}") for n in POSE]]
    q, ee = rows[-1][[col(f"manipulator.q_{j}") for j in range(1, 5)]], rows[-1][[col(f"manipulator.ee_{a}")
                                                                                    for a in "xyz"]]
    assert np.max(np.abs(ee - jaw_ned(arm, q, previous))) > 1e-6
    assert lagging_columns(system) == []


def test_a_dcp_unit_s_fed_through_columns_are_named_as_lagging(tmp_path):
    """A DCP slave's outputs change only when it sends them after a step: its fed-through columns are
    listed in the sidecar, the others are not."""
    from cosim.units.base import Unit

    scenario = load(ROOT / "scenarios" / "sampling_1kg_arm.yaml")
    system = build_system(scenario, mode="in-process")
    arm = system.units["manipulator"]
    type(arm).outputs_follow_inputs = False          # as a DcpUnit declares it
    try:
        lagging = lagging_columns(system)
    finally:
        type(arm).outputs_follow_inputs = Unit.outputs_follow_inputs
    assert {"manipulator.ee_x", "manipulator.F_X", "manipulator.tau_1"} <= set(lagging)
    assert "manipulator.held_mass" not in lagging and "vehicle.z" not in lagging
