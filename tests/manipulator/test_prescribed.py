"""The prescribed joint drive (docs/manipulator.md, "Prescribed motion"): with joint_drive = 1 the joints
are the inputs q_set, qd_set, qdd_set at every communication point, the outputs follow them exactly, the
wrench is the dynamics' at those values, and a motion whose rates and accelerations are consistent with
its angles conserves a free-floating system's momentum."""
import numpy as np
import pytest

from fmus.manipulator.data import ArmData
from fmus.manipulator.dynamics import ArmDynamics
from fmus.manipulator.model import PRESCRIBED, ManipulatorModel, ObjectSpec
from fmus.manipulator.schedule import STOW
from fmus.manipulator.slave import PRESCRIBED_INPUTS, Manipulator
from fmus.vehicle.model import VehicleModel
from test_coupling import free_floating_vehicle, system_momentum_and_centre

ARM = ArmData.from_yaml()
Q_TO = np.array([np.pi - 0.5, 0.7, 1.28, 1.0])
ETA = np.array([1.0, -2.0, 5.0, 0.1, -0.2, 0.3])
NU = np.array([0.2, -0.1, 0.05, 0.02, -0.03, 0.04])
NU_DOT = np.array([0.01, 0.02, -0.03, 0.004, 0.005, -0.006])
V_C = np.array([0.1, -0.2, 0.05])


def quintic(t, T=12.0, q_from=np.array(STOW), q_to=Q_TO):
    """q, qd, qdd of a rest-to-rest quintic from q_from to q_to over T."""
    s = np.clip(t / T, 0.0, 1.0)
    inside = 0.0 < t / T < 1.0
    dq = q_to - q_from
    return (q_from + dq * (10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5),
            dq * (30 * s ** 2 - 60 * s ** 3 + 30 * s ** 4) / T * inside,
            dq * (60 * s - 180 * s ** 2 + 120 * s ** 3) / T ** 2 * inside)


def slave(drive):
    unit = Manipulator(instance_name="arm", resources=None)
    unit.par["joint_drive"] = drive
    unit.par["object_mass"] = 0.0
    unit.eta[:], unit.nu[:], unit.nu_dot[:], unit.v_c[:] = ETA, NU, NU_DOT, V_C
    vrs = {var.name: vr for vr, var in unit.vars.items()}
    return unit, lambda *names: np.array(unit.get_real([vrs[n] for n in names]))


def prescribe(unit, t):
    q, qd, qdd = quintic(t)
    unit.q_set[:], unit.qd_set[:], unit.qdd_set[:] = q, qd, qdd
    return q, qd, qdd


def test_the_prescribed_inputs_are_declared_with_units_and_the_wrench_depends_on_them():
    unit, _ = slave(0)
    rows = {row["name"]: row for row in unit.describe()}
    assert [rows[n]["unit"] for n in PRESCRIBED_INPUTS] == ["rad"] * 4 + ["rad/s"] * 4 + ["rad/s2"] * 4
    assert all(rows[n]["causality"] == "input" and rows[n]["description"] for n in PRESCRIBED_INPUTS)
    assert rows["joint_drive"]["causality"] == "parameter" and rows["joint_drive"]["start"] == 0
    deps = unit.output_dependencies()
    for name in ("F_X", "F_N", "tau_2"):
        assert set(PRESCRIBED_INPUTS) <= set(deps[name])
    assert set(deps["q_1"]) == {f"q_set_{j}" for j in range(1, 5)}
    assert set(deps["qd_3"]) == {f"qd_set_{j}" for j in range(1, 5)}


def test_in_prescribed_mode_the_outputs_follow_the_inputs_exactly_and_the_wrench_is_the_dynamics():
    unit, read = slave(PRESCRIBED)
    q0, _, _ = prescribe(unit, 0.0)
    unit.enter_initialization_mode()
    unit.exit_initialization_mode()
    np.testing.assert_array_equal(read("q_1", "q_2", "q_3", "q_4"), q0)
    for k, t in enumerate(np.arange(0.0, 12.0, 0.7)):
        q, qd, qdd = prescribe(unit, t)                      # set at the communication point ...
        for _ in range(2):                                   # ... read before and after the step
            np.testing.assert_array_equal(read("q_1", "q_2", "q_3", "q_4"), q)
            np.testing.assert_array_equal(read("qd_1", "qd_2", "qd_3", "qd_4"), qd)
            F, tau = ArmDynamics(ARM, q, 1000.0, 9.82).wrench(ETA, NU, NU_DOT, qd, qdd, V_C)
            np.testing.assert_allclose(read("F_X", "F_Y", "F_Z", "F_K", "F_M", "F_N"), F, rtol=0, atol=1e-12)
            np.testing.assert_allclose(read("tau_1", "tau_2", "tau_3", "tau_4"), tau, rtol=0, atol=1e-12)
            assert unit.do_step(t, 0.7)
    assert np.any(np.abs(qdd) > 0) and np.any(np.abs(qd) > 0)


def test_a_prescribed_pose_beyond_the_joint_limits_is_taken_as_given():
    unit, read = slave(PRESCRIBED)
    unit.enter_initialization_mode()
    unit.exit_initialization_mode()
    unit.q_set[:] = [-0.2, 4.0, 0.5, 6.5]
    np.testing.assert_array_equal(read("q_1", "q_2", "q_3", "q_4"), [-0.2, 4.0, 0.5, 6.5])


def test_the_servo_mode_ignores_the_prescribed_inputs():
    unit, read = slave(0)
    unit.enter_initialization_mode()
    unit.exit_initialization_mode()
    assert unit.do_step(0.0, 0.01)
    names = ("F_X", "F_Z", "F_M", "q_1", "q_2", "qd_2", "tau_2", "ee_x")
    before = read(*names)
    prescribe(unit, 6.0)
    np.testing.assert_array_equal(read(*names), before)
    np.testing.assert_array_equal(read("q_1", "q_2", "q_3", "q_4"), STOW)


def test_the_model_refuses_an_unknown_drive_and_prescribing_to_servos():
    obj = ObjectSpec([0.0, 0.0, 0.0], 0.0, 2700.0)
    with pytest.raises(ValueError, match="joint drive"):
        ManipulatorModel(ARM, STOW, obj, 1000.0, 9.82, drive=2)
    with pytest.raises(ValueError, match="prescribed joint drive"):
        ManipulatorModel(ARM, STOW, obj, 1000.0, 9.82).prescribe(STOW, np.zeros(4), np.zeros(4))


@pytest.mark.parametrize("step", [0.01, 0.005])
def test_a_prescribed_consistent_motion_in_a_void_conserves_momentum_as_the_servos_do(step):
    """test_coupling's free-floating case with the joints prescribed: the quintic from the stowed pose to
    the same end pose over 12 s, its exact rates and accelerations, given at each step's midpoint (the
    values that stand for the step the vehicle then makes; the arm steps before the vehicle, as in the
    scenarios). Gravity, buoyancy and water off, holding 1 kg: the system's linear and angular momentum
    stay at zero and its centre of mass in place within the servo path's bounds (1e-4 kg m/s, 5e-4
    kg m^2/s, 0.03 mm at 10 ms, scaled with the step)."""
    vehicle = VehicleModel(free_floating_vehicle(), eta0=[0.0, 0.0, 5.0, 0.1, -0.2, 0.3])
    model = ManipulatorModel(ARM, STOW, ObjectSpec([0.0, 0.0, 0.0], 1.0, 2700.0), rho=0.0, g=0.0,
                             drive=PRESCRIBED)
    model.held = True
    _, _, centre0 = system_momentum_and_centre(vehicle, model)
    worst = np.zeros(3)
    for k in range(int(round(16.0 / step))):
        model.prescribe(*quintic((k + 0.5) * step))
        model.step(step, None)
        F, _ = model.wrench(vehicle.eta, vehicle.nu, vehicle.nu_dot, np.zeros(3))
        vehicle.set_attached_inertia(model.dynamics.M_m)
        vehicle.step(step, np.zeros(6), F_m=F)
        model.prescribe(*quintic((k + 1) * step))           # the joints at the step's end, to measure
        linear, angular, centre = system_momentum_and_centre(vehicle, model)
        worst = np.maximum(worst, [np.linalg.norm(linear), np.linalg.norm(angular),
                                   np.linalg.norm(centre - centre0)])
    print(step, worst)
    bound = np.array([1e-4, 5e-4, 3e-5]) * (step / 0.01)
    assert np.all(worst <= bound), worst
    assert abs(vehicle.eta[5] - 0.3) > 0.1
