"""Frames: quaternion and Euler round trips, the FLU -> FRD signs (synthetic, and on a dev trial's own
roll/pitch/yaw columns when the data set is at /work/data), attitude interpolation."""
from pathlib import Path

import numpy as np
import pytest

from validation import frames as fr

DATA = Path("/work/data/data")
rng = np.random.default_rng(7)


def random_quats(n):
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return q * np.where(q[:, 3:] < 0, -1.0, 1.0)


def test_quaternion_matrix_round_trip():
    q = random_quats(500)
    R = fr.quat_to_matrix(q)
    assert np.allclose(R @ np.swapaxes(R, 1, 2), np.eye(3), atol=1e-12)
    assert np.allclose(np.linalg.det(R), 1.0)
    assert np.allclose(fr.matrix_to_quat(R), q, atol=1e-12)


def test_euler_round_trip():
    e = np.column_stack([rng.uniform(-3, 3, 500), rng.uniform(-1.5, 1.5, 500), rng.uniform(-3, 3, 500)])
    assert np.allclose(fr.matrix_to_euler(fr.euler_to_matrix(e)), e, atol=1e-12)
    R = fr.euler_to_matrix(e)
    assert np.allclose(fr.quat_to_euler(fr.matrix_to_quat(R)), e, atol=1e-12)


def test_zyx_order():
    phi, theta, psi = 0.3, -0.2, 1.1
    rx = np.array([[1, 0, 0], [0, np.cos(phi), -np.sin(phi)], [0, np.sin(phi), np.cos(phi)]])
    ry = np.array([[np.cos(theta), 0, np.sin(theta)], [0, 1, 0], [-np.sin(theta), 0, np.cos(theta)]])
    rz = np.array([[np.cos(psi), -np.sin(psi), 0], [np.sin(psi), np.cos(psi), 0], [0, 0, 1]])
    assert np.allclose(fr.euler_to_matrix([phi, theta, psi]), rz @ ry @ rx)


def test_flu_to_frd_signs():
    e_flu = np.array([[0.2, 0.3, -0.7], [-0.1, -0.25, 2.0]])
    q_flu = fr.matrix_to_quat(fr.euler_to_matrix(e_flu))
    e_frd = fr.quat_to_euler(fr.flu_quat_to_frd(q_flu))
    assert np.allclose(e_frd, e_flu * [1, -1, -1])
    assert np.allclose(fr.flu_to_frd(fr.euler_to_matrix(e_flu)), fr.euler_to_matrix(e_frd))
    assert np.allclose(fr.zup_to_ned([1.0, 2.0, 3.0]), [1.0, -2.0, -3.0])


def test_nose_up_is_positive_ned_pitch():
    """Nose up: body x (forward) rises, z-up world z of it > 0; in NED its z < 0 and theta > 0."""
    R_flu = fr.euler_to_matrix([0.0, -0.3, 0.0])      # FLU zyx pitch -0.3: Ry(-0.3) lifts x towards +z
    assert (R_flu @ [1, 0, 0])[2] > 0
    R_frd = fr.flu_to_frd(R_flu)
    assert (R_frd @ [1, 0, 0])[2] < 0
    assert fr.matrix_to_euler(R_frd)[1] == pytest.approx(0.3)


def test_interpolation_sign_continuity_and_slerp():
    t = np.array([0.0, 1.0, 2.0])
    e = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.4], [0.0, 0.0, 0.8]])
    q = fr.matrix_to_quat(fr.euler_to_matrix(e))
    q[1] *= -1                                          # the same rotation, the other sign
    for method in ("linear", "slerp"):
        out = fr.quat_to_euler(fr.interpolate_quat([0.5, 1.5], t, q, method))
        assert np.allclose(out[:, 2], [0.2, 0.6], atol=1e-3 if method == "linear" else 1e-12)
    with pytest.raises(ValueError):
        fr.interpolate_quat([0.5], t, q, "cubic")


@pytest.mark.skipif(not DATA.is_dir(), reason="the data set is not at /work/data")
def test_file_angles_are_flu_zyx_and_ned_pitch_is_negated():
    from validation import load_trial
    trial = load_trial(DATA, "_alt_001-0")
    m = trial.mocap
    wrap = lambda a: np.angle(np.exp(1j * a))       # noqa: E731
    assert np.abs(wrap(fr.quat_to_euler(m.quat) - m.rpy)).max() < 1e-6
    _, e_ned = fr.ned_pose(m)
    assert np.abs(wrap(e_ned - m.rpy * [1, -1, -1])).max() < 1e-6
    at = fr.interpolate_attitude(m.t[5:50], trial, frame="FLU")
    assert np.abs(wrap(at - m.rpy[5:50])).max() < 1e-9
