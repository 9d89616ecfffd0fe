"""An arm FMU written outside the project, with only the contract's interface (docs/manipulator.md), in
place of ours: the vehicle without the arm accepts it (explicit exchange, M_m = 0) and floats as with our
arm at rest in the same pose."""
import numpy as np

from conftest import write_scenario
from cosim.scenario import load
from cosim.system import build_system
from mission import run_mission

SCENARIO = """
step: 0.01
stop: 30.0
algorithm: {{type: gauss-seidel, order: [arm, vehicle]}}
units:
  vehicle:
    builtin: vehicle_no_arm
    parameters: {{z_0: 5.0}}
    inputs: {{tau_*: 0.0, F_c_*: 0.0, V_c_*: 0.0, payload_mass: 0.0{extra}}}
  arm:
    {arm}
connections:
  - vehicle.* -> arm.*
  - arm.F_* -> vehicle.F_m_*
{more}
output:
  record: [vehicle.*, arm.F_*]
"""


def run(tmp_path, name, arm, extra="", more=""):
    path = write_scenario(tmp_path, SCENARIO.format(arm=arm, extra=extra, more=more), f"{name}.yaml")
    result = run_mission(build_system(load(path), mode="in-process"), tmp_path / f"{name}.csv")
    assert result.complete, result.error
    rows = np.array(result.rows)
    return {c: rows[:, i] for i, c in enumerate(result.columns)}


def test_a_wrench_only_third_party_arm_floats_the_vehicle_as_ours_does(tmp_path, third_party_fmus):
    """The lump (the stowed arm's mass, volume, centres of mass and buoyancy) and our arm in its stowed
    pose trim the vehicle alike: 1.0 N light and level (tests/manipulator/test_trim.py), so both rise,
    0.77 and 0.76 m in 30 s, and pitch only in the first seconds (the lump's and the links' reaction to
    the vehicle's acceleration; 0.20 and 0.28 deg at most). What differs is the links' own inertia,
    added mass and drag: our arm's drag at the 2.6 cm/s of the rise tilts the vehicle by 0.04 deg."""
    theirs = run(tmp_path, "theirs", f"fmu: {third_party_fmus['tp_arm']}", ", M_m_*: 0.0")
    ours = run(tmp_path, "ours", "builtin: manipulator\n    inputs: {V_c_*: 0.0, grip: 0.0}",
               more="  - arm.M_m_* -> vehicle.M_m_*")
    rise = {name: r["vehicle.z"][0] - r["vehicle.z"][-1] for name, r in (("theirs", theirs), ("ours", ours))}
    assert rise["ours"] > 0.5 and abs(rise["theirs"] - rise["ours"]) < 0.02 * rise["ours"]
    for r in (theirs, ours):
        assert np.abs(np.degrees(r["vehicle.theta"])).max() < 0.5
    assert np.abs(np.degrees(theirs["vehicle.theta"] - ours["vehicle.theta"])).max() < 0.15
    np.testing.assert_allclose(theirs["arm.F_Z"][-1], ours["arm.F_Z"][-1], rtol=5e-3)   # 6.86 N wet weight
    np.testing.assert_allclose(theirs["arm.F_M"][-1], ours["arm.F_M"][-1], rtol=5e-3)
