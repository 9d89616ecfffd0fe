"""The coupling of vehicle and arm (docs/manipulator.md, "Coupling"): the co-simulation with the arm's
reflected inertia in the vehicle's mass matrix (eq M13) against a monolithic reference that integrates
both together, against itself at half the step, and the explicit exchange the eigenvalue analysis says
diverges; a free-floating vehicle and arm conserve momentum."""
import numpy as np
import pytest

import cosim.system
from conftest import ROOT
from cosim.scenario import load
from cosim.system import build_system
from cosim.units import InProcessUnit
from fmus.common.kinematics import R_zyx
from fmus.manipulator.data import ArmData
from fmus.manipulator.dynamics import ArmDynamics
from fmus.manipulator.model import ManipulatorModel, ObjectSpec
from fmus.common.profiles import smooth_step

pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("coupling")]   # one worker: the arm mission of `cosim_run`, run once
from fmus.manipulator.schedule import STOW
from fmus.vehicle.equations import M_b
from fmus.vehicle.model import VehicleModel
from fmus.vehicle.parameters import VehicleParameters
from fmus.vehicle.slave import NO_ARM
from mission import coupling, run_mission
from monolithic import MonolithicVehicleArm

ARM_SCENARIO = ROOT / "scenarios" / "sampling_1kg_arm.yaml"
POSE = ["x", "y", "z", "phi", "theta", "psi"]


def arm_mission(tmp_path, name, step=None, drop=(), stop=None, vehicle_inputs=None):
    scenario = load(ARM_SCENARIO)
    spec = scenario.spec
    if step is not None:
        spec.step = step
    if stop is not None:
        spec.stop = stop
    spec.connections = [c for c in spec.connections if not any(d in c for d in drop)]
    if vehicle_inputs:
        spec.units["vehicle"].inputs.update(vehicle_inputs)
    spec.output.record = ["reference.*", "vehicle.*", "manipulator.*", "thrusters.sat_*"]
    return run_mission(build_system(scenario, mode="in-process"), tmp_path / f"{name}.csv")


def monolithic_mission(tmp_path, monkeypatch):
    """The mission with vehicle and arm replaced by MonolithicVehicleArm (in process)."""
    make_unit = cosim.system.make_unit

    def with_monolithic(scenario, name, spec, mode, fmu_dir):
        if name == "vehicle":
            return InProcessUnit(name, MonolithicVehicleArm)
        return make_unit(scenario, name, spec, mode, fmu_dir)

    monkeypatch.setattr(cosim.system, "make_unit", with_monolithic)
    scenario = load(ARM_SCENARIO)
    spec = scenario.spec
    del spec.units["manipulator"]
    spec.units["vehicle"].inputs = {"F_c_*": 0.0, "V_c_*": 0.0, "payload_mass": 0.0}
    spec.units["vehicle"].parameters = {"z_0": 2.0, "object_mass": 1.0}
    spec.algorithm.order = [u for u in spec.algorithm.order if u != "manipulator"]
    spec.connections = [c for c in spec.connections if "manipulator" not in c] + ["arm_reference.* -> vehicle.*"]
    spec.output.record = ["reference.*", "vehicle.*"]
    return run_mission(build_system(scenario, mode="in-process"), tmp_path / "monolithic.csv")


def pose_columns(result):
    rows = np.array(result.rows)
    return rows[:, 0], np.column_stack([rows[:, result.columns.index(f"vehicle.{n}")] for n in POSE])


def difference(a, b):
    """(max |position difference| m, max |attitude difference| deg) of two runs on a common time grid."""
    (ta, pa), (tb, pb) = pose_columns(a), pose_columns(b)
    common = np.intersect1d(np.round(ta, 9), np.round(tb, 9))
    pa = pa[np.isin(np.round(ta, 9), common)]
    pb = pb[np.isin(np.round(tb, 9), common)]
    return (float(np.linalg.norm(pa[:, :3] - pb[:, :3], axis=1).max()),
            float(np.degrees(np.abs(pa[:, 3:] - pb[:, 3:]).max())))


@pytest.fixture(scope="module")
def cosim_run(tmp_path_factory):
    result = arm_mission(tmp_path_factory.mktemp("cosim"), "cosim")
    assert result.complete, result.error
    return result


def test_the_cosimulation_follows_the_monolithic_reference(cosim_run, tmp_path, monkeypatch):
    """Issue 16's target: within 0.05 cm and 0.05 deg of vehicle and arm integrated together, over the
    whole 1 kg mission (arm unfolding, grasp, lift, fold), grasp included. Measured: 0.016 mm and
    0.0007 deg (the arm steps before the vehicle, so the grasp and the joints' mean accelerations reach
    the vehicle in the step they happen; with the vehicle first: 0.22 mm and 0.053 deg at the grasp)."""
    reference = monolithic_mission(tmp_path, monkeypatch)
    assert reference.complete, reference.error
    held = np.array(reference.rows)[:, reference.columns.index("vehicle.held_mass")]
    assert held[-1] == 1.0                                    # the reference grasped too
    position, attitude = difference(cosim_run, reference)
    assert position <= 0.0005 and attitude <= 0.05, (position, attitude)


def test_half_the_step_changes_the_mission_by_less_than_half_a_millimetre(cosim_run, tmp_path):
    half = arm_mission(tmp_path, "half", step=0.005)
    assert half.complete, half.error
    position, attitude = difference(cosim_run, half)
    assert position <= 0.0005 and attitude <= 0.05, (position, attitude)


def test_the_plain_explicit_exchange_diverges_after_the_grasp(tmp_path):
    """Without M_m (an arm giving only its wrench, eq M13 with M_m = 0), holding 1 kg gives
    lambda_max(M^-1 M_m) = 1.48 > 1 (python -m mission.coupling): the exchange grows every step and
    the run fails within a second of the grasp at 71 s, while it flew to the grasp."""
    result = arm_mission(tmp_path, "explicit", drop=("M_m_",), stop=75.0, vehicle_inputs={"M_m_*": 0.0})
    assert not result.complete
    assert 71.0 < result.simulated < 72.0, (result.simulated, result.error)


def test_a_wrench_only_arm_is_stable_with_a_constant_estimate_of_its_inertia(tmp_path):
    """The fallback for a third-party arm that gives only the contract's wrench: the vehicle's M_m inputs
    set to a constant estimate (here the reach pose holding 1 kg) keep the exchange stable through the
    grasp, as the eigenvalues of (M + M_est)^-1 (M_m - M_est) say (all below 1 for every pose)."""
    _, q_reach, _ = coupling.cases()[2]
    M_est = ArmDynamics(ArmData.from_yaml(), q_reach, NO_ARM.rho, NO_ARM.g, 1.0, 2700.0).M_m
    inputs = {f"M_m_{i + 1}{j + 1}": float(M_est[i, j]) for i in range(6) for j in range(i, 6)}
    result = arm_mission(tmp_path, "estimate", drop=("M_m_",), stop=85.0, vehicle_inputs=inputs)
    assert result.complete, result.error
    assert result.metrics["manipulator"]["manipulator"]["grasp_succeeded"]
    assert result.metrics["pickups"][0]["peak_heave_deviation_m"] < 0.01


# -- free floating ---------------------------------------------------------------------------------

def free_floating_vehicle():
    """The vehicle without arm in a void: no water (no added mass, damping, buoyancy), no gravity."""
    p = NO_ARM
    return VehicleParameters(m=p.m, r_G=p.r_G, r_B=p.r_B, I_O=p.I_O, V=p.V, rho=p.rho, g=0.0,
                             M_a=np.zeros((6, 6)), D_l=np.zeros((6, 6)), D_q=np.zeros((6, 6, 6)),
                             r_p=p.r_p, rho_p=p.rho_p)


def system_momentum_and_centre(vehicle, arm_model):
    """Linear and angular momentum (NED, about the NED origin) and centre of mass of vehicle and arm."""
    p, props = vehicle.params, vehicle.mass_properties
    h = M_b(props.m, props.r_G, props.I_O) @ vehicle.nu               # the vehicle's rigid body (no water)
    dynamics = arm_model.dynamics
    h = h + dynamics.momentum(vehicle.nu, arm_model.qd)
    R = R_zyx(*vehicle.eta[3:])
    position = vehicle.eta[:3]
    linear = R @ h[:3]
    angular = R @ h[3:] + np.cross(position, linear)
    m_a, c_a, _, _ = dynamics.mass_properties()
    centre = position + R @ ((p.m * p.r_G + m_a * c_a) / (p.m + m_a))
    return linear, angular, centre


@pytest.mark.parametrize("step", [0.01, 0.005])
def test_moving_the_arm_in_a_void_conserves_momentum_and_keeps_the_centre_of_mass(step):
    """Gravity, buoyancy and water off: holding 1 kg, the arm turns joint E by 0.5 rad, unfolds and
    turns its wrist over 12 s while the vehicle floats free (it yaws 0.12 rad in reaction: psi from
    0.30 to 0.42 rad); the
    co-simulated pair (eq M13, the wrench with the last step's mean joint accelerations, M14) keeps the
    system's linear and angular momentum at zero and its centre of mass in place. The exchange holds the
    wrench over a step, so both drift at first order in the step: measured 5.6e-5 kg m/s, 2.8e-4 kg m^2/s
    and 0.015 mm at 10 ms, about half of it at 5 ms (with the joints' accelerations taken at the start of
    each step instead of their mean, 0.11 kg m/s and 66 mm). The bounds: those figures with a margin,
    scaled with the step."""
    arm = ArmData.from_yaml()
    vehicle = VehicleModel(free_floating_vehicle(), eta0=[0.0, 0.0, 5.0, 0.1, -0.2, 0.3])
    model = ManipulatorModel(arm, STOW, ObjectSpec([0.0, 0.0, 0.0], 1.0, 2700.0), rho=0.0, g=0.0)
    model.held = True                                   # hold the object from the start
    q_to = np.array([np.pi - 0.5, 0.7, 1.28, 1.0])
    _, _, centre0 = system_momentum_and_centre(vehicle, model)
    worst = np.zeros(3)
    for k in range(int(round(16.0 / step))):
        q_ref = np.array(STOW) + (q_to - np.array(STOW)) * smooth_step(k * step / 12.0)[0]
        model.step(step, q_ref)                      # the scenarios' order: the arm, then the vehicle
        F, _ = model.wrench(vehicle.eta, vehicle.nu, vehicle.nu_dot, np.zeros(3))
        vehicle.set_attached_inertia(model.dynamics.M_m)
        vehicle.step(step, np.zeros(6), F_m=F)
        linear, angular, centre = system_momentum_and_centre(vehicle, model)
        worst = np.maximum(worst, [np.linalg.norm(linear), np.linalg.norm(angular),
                                   np.linalg.norm(centre - centre0)])
    bound = np.array([1e-4, 5e-4, 3e-5]) * (step / 0.01)      # kg m/s, kg m^2/s, m
    assert np.all(worst <= bound), worst
    assert 0.1 < vehicle.eta[5] - 0.3 < 0.15                  # the vehicle did turn in reaction: 0.121 rad
