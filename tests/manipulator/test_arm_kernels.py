"""The compiled kernels of the arm (fmus/common/jit.py: kinematics.chain, dynamics.screws / arm_bodies /
forward_pass / link_forces / backward_pass / arm_loads / drag, servo.servo_rk4) against the numpy
evaluation of the same source: each kernel against its own Python function (`py_func`) in this process,
and the composed ArmPose, ArmDynamics (.wrench, .M_m) and JointServos.step with UVMS_NO_JIT=1 in a child
process against the compiled ones (tests/conftest.py), within conftest.KERNEL_REL (1e-13 of the largest
entry: IEEE arithmetic without fast-math, the same operations in the same order up to LLVM's
scheduling)."""
import inspect
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from fmus.common.kinematics import R_zyx  # noqa: E402
from fmus.manipulator.data import ArmData  # noqa: E402
from fmus.manipulator.dynamics import (arm_bodies, arm_loads, backward_pass, drag, forward_pass,  # noqa: E402
                                       link_forces, screws)
from fmus.manipulator.kinematics import ArmPose, chain  # noqa: E402
from fmus.manipulator.servo import servo_acceleration, servo_rk4  # noqa: E402
from conftest import close, numpy_and_compiled  # noqa: E402

compiled = pytest.mark.skipif(not hasattr(chain, "py_func"), reason="numba not installed or UVMS_NO_JIT set")


def states(n, seed):
    """Random joint angles (within the limits), vehicle pose, nu, nu_dot, qd, qdd, current, held object."""
    rng = np.random.default_rng(seed)
    for k in range(n):
        q = rng.uniform([0.0, 0.0, 0.0, 0.0], [6.3, 3.8, 3.5, 6.2])
        eta = np.r_[rng.uniform(-5, 5, 3), rng.uniform(-0.7, 0.7, 2), rng.uniform(-3, 3)]
        held = (1.0 + k % 2, 2700.0) if k % 3 else (0.0, 1.0)
        yield (q, eta, rng.normal(0, 0.5, 6), rng.normal(0, 1.0, 6), rng.normal(0, 0.4, 4),
               rng.normal(0, 2.0, 4), rng.normal(0, 0.3, 3), held)


@pytest.fixture(scope="module")
def arm():
    return ArmData.from_yaml()


def chain_outputs(f, arm, q):
    out = [np.empty((5, 3, 3)), np.empty((5, 3)), np.empty((4, 3)), np.empty((4, 3)), np.empty((3, 3)),
           np.empty(3)]
    f(np.asarray(q, dtype=float), arm.d, arm.a, arm.alpha, arm.offset, arm.tool_offset, R_zyx(*arm.mount_rpy),
      arm.mount_r, *out)
    return out


@compiled
def test_each_arm_kernel_equals_its_numpy_evaluation(arm):
    for q, eta, nu, nu_dot, qd, qdd, v_c, (held_mass, held_density) in states(30, 3):
        for a, b in zip(chain_outputs(chain, arm, q), chain_outputs(chain.py_func, arm, q)):
            assert close(a, b), "chain"
        pose = ArmPose(arm, q)
        args = (pose.R, pose.p, pose.p_jaw, arm.mass, arm.com, arm.volume, arm.cob, arm.cyl_start, arm.cyl_end,
                arm.diameter, arm.C_A, 1000.0, held_mass, held_density, arm.object_C_A)
        bodies, bodies_py = arm_bodies(*args), arm_bodies.py_func(*args)
        for a, b in zip(bodies, bodies_py):
            assert close(a, b), "arm_bodies"
        S = screws(pose.point, pose.axis)
        assert close(S, screws.py_func(pose.point, pose.axis)), "screws"
        # S_j = [p_j x s_j; s_j] (eq M4), independently
        assert close(S, np.concatenate((np.cross(pose.point, pose.axis), pose.axis), axis=1)), "screws"
        load_args = (bodies, S, eta[3:6], nu, nu_dot, qd, qdd, v_c, 1000.0, 9.82, arm.diameter, arm.C_D,
                     arm.object_C_D, arm.strips)
        for a, b in zip(arm_loads(*load_args), arm_loads.py_func(*load_args)):
            assert close(a, b), "arm_loads"
        V, A = forward_pass(S, nu, nu_dot, qd, qdd)
        for a, b in zip((V, A), forward_pass.py_func(S, nu, nu_dot, qd, qdd)):
            assert close(a, b), "forward_pass"
        R_T = R_zyx(*eta[3:6]).T
        V_c = np.r_[R_T @ v_c, np.zeros(3)]
        force_args = (bodies, V, A, R_T[:, 2] * 9.82, V_c, 1000.0, arm.diameter, arm.C_D, arm.object_C_D,
                      arm.strips)
        f = link_forces(*force_args)
        assert close(f, link_forces.py_func(*force_args)), "link_forces"
        for a, b in zip(backward_pass(S, f.copy()), backward_pass.py_func(S, f.copy())):
            assert close(a, b), "backward_pass"
        Vr = nu - V_c
        for k in range(bodies.link.shape[0]):
            drag_args = (Vr, bodies.seg_start[k], bodies.seg_end[k], bodies.radius[k], arm.diameter, arm.C_D,
                         arm.object_C_D, 1000.0, arm.strips)
            assert close(drag(*drag_args), drag.py_func(*drag_args)), "drag"
        servo_args = (q, qd, np.clip(q + qdd, arm.q_min, arm.q_max), arm.position_gain, arm.rate_limit,
                      arm.velocity_time_constant)
        assert close(servo_acceleration(*servo_args), servo_acceleration.py_func(*servo_args))
        for a, b in zip(servo_rk4(*servo_args, 0.02, 5), servo_rk4.py_func(*servo_args, 0.02, 5)):
            assert close(a, b), "servo_rk4"


@compiled
def test_composed_arm_equals_the_model_evaluated_as_numpy_code():
    """ArmPose, ArmDynamics.wrench (F_m and tau), M_m and JointServos.step (10 steps of 0.02 s) compiled,
    against UVMS_NO_JIT=1 in a child."""
    script = """
import json, sys
sys.path.insert(0, sys.argv[1])
import numpy as np
from fmus.manipulator.data import ArmData
from fmus.manipulator.dynamics import ArmDynamics
from fmus.manipulator.kinematics import ArmPose
from fmus.manipulator.servo import JointServos
""" + inspect.getsource(states) + """
arm = ArmData.from_yaml()
out = []
for q, eta, nu, nu_dot, qd, qdd, v_c, held in states(20, 8):
    pose = ArmPose(arm, q)
    row = [pose.R.ravel().tolist() + pose.p.ravel().tolist() + pose.axis.ravel().tolist()
           + pose.point.ravel().tolist() + pose.R_jaw.ravel().tolist() + pose.p_jaw.tolist()]
    for rho in (1000.0, 0.0):
        dynamics = ArmDynamics(arm, q, rho, 9.82, *held)
        F_m, tau = dynamics.wrench(eta, nu, nu_dot, qd, qdd, v_c)
        row += [F_m.tolist(), tau.tolist(), dynamics.M_m.ravel().tolist()]
    servos = JointServos(arm, q)
    servos.qd = qd.copy()
    trajectory = []
    for _ in range(10):
        servos.step(0.02, q + qdd)
        trajectory += servos.q.tolist() + servos.qd.tolist()
    row.append(trajectory)
    out.append(row)
print(json.dumps(out))
"""
    reference, fast = numpy_and_compiled(script)
    assert len(reference) == len(fast) == 20
    for ref_row, row in zip(reference, fast):
        for ref, value in zip(ref_row, row):
            assert close(value, ref), (value, ref)
