"""Kinematics of the Reach Alpha 5 (fmus/manipulator/kinematics.py, eqs M1-M3) against the public URDF.

The reference chain is Reach-Robotics/reach_robotics_sdk, ROS2/reach_alpha_description/urdf/alpha_5.urdf.xacro
(and urdf/end_effectors/standard_jaws.urdf.xacro for the fingers), written out below as plain numpy 4x4
transforms: nothing of the project's kinematics is used to build it. Each URDF joint is T(origin xyz, rpy)
followed by a rotation about its axis by q (Rodrigues). The arm's base frame is the mount frame
(ArmData.mount_r, mount_rpy = 0: no rotation), so the URDF base_link sits at mount_r in the vehicle frame.
"""
import itertools
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repository root, for `import fmus`

from fmus.common.kinematics import R_zyx  # noqa: E402
from fmus.manipulator.data import ArmData  # noqa: E402
from fmus.manipulator.kinematics import ArmPose, inverse_kinematics, jaw_centre, jaw_ned  # noqa: E402

# --- the URDF, verbatim -------------------------------------------------------------------------------
# (name, origin xyz, origin rpy, axis); base_link -> m3_inline_link is a fixed identity joint.
URDF_JOINTS = [
    ("axis_e", (0.0, 0.0, 0.014), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)),          # m3_inline -> m2_1_1
    ("axis_d", (-0.02, 0.0, 0.033), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)),        # m2_1_1 -> m2_joint
    ("axis_c", (-0.04, 0.0, -0.1453), (0.0, 0.0, 3.14159), (0.0, 1.0, 0.0)),  # m2_joint -> m2_1_2
    ("axis_b", (0.02, 0.0, 0.033), (0.0, 0.0, 2.09439), (0.0, 0.0, -1.0)),    # m2_1_2 -> m1
]
URDF_LOWER = np.array([0.0, 0.0, 0.0, 0.0])
URDF_UPPER = np.array([6.3, 3.8, 3.5, 6.2])
JAWS_BASE = 0.09975                     # m1 -> jaws_base_link, along the m1 z axis
FINGER_ROOT = JAWS_BASE + 0.0069        # standard_jaws: finger joints at z = 0.0069 from the jaws base
FINGER_TIP = FINGER_ROOT + 0.09         # the fingers' collision boxes are 0.09 m long, from their joint


def rodrigues(axis, angle):
    k = np.asarray(axis, dtype=float)
    k = k / np.linalg.norm(k)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * K @ K


def rpy_matrix(roll, pitch, yaw):
    """URDF rpy: fixed-axis roll about x, then pitch about y, then yaw about z: Rz(yaw) Ry(pitch) Rx(roll)."""
    return rodrigues((0, 0, 1), yaw) @ rodrigues((0, 1, 0), pitch) @ rodrigues((1, 0, 0), roll)


def transform(R=np.eye(3), p=(0.0, 0.0, 0.0)):
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def urdf_chain(q, base_position):
    """The URDF at joint angles q, base_link at base_position (no rotation): for each joint its axis
    direction and origin (a point of its axis) in the vehicle frame, and the child link's frame (4x4)."""
    T = transform(p=base_position)
    axes, origins, links = [], [], []
    for (_, xyz, rpy, axis), q_j in zip(URDF_JOINTS, q):
        T = T @ transform(rpy_matrix(*rpy), xyz)           # the joint frame
        axes.append(T[:3, :3] @ np.asarray(axis, dtype=float))
        origins.append(T[:3, 3].copy())
        T = T @ transform(rodrigues(axis, q_j))           # the child link
        links.append(T.copy())
    return np.array(axes), np.array(origins), links


def distance_to_line(x, point, direction):
    e = direction / np.linalg.norm(direction)
    d = x - point
    return float(np.linalg.norm(d - (d @ e) * e))


def common_perpendicular_foot(p1, e1, p2, e2):
    """The point of line 2 (p2, e2) closest to line 1 (p1, e1)."""
    w = p2 - p1
    a, b, c = e1 @ e1, e1 @ e2, e2 @ e2
    d, e = e1 @ w, e2 @ w
    t = (b * d - a * e) / (a * c - b * b)
    return p2 + t * e2


@pytest.fixture(scope="module")
def arm():
    return ArmData.from_yaml()


def joint_vectors():
    """The 16 corners of the URDF's joint box and 8 random vectors within it (seeded)."""
    corners = [np.array(c) for c in itertools.product(*zip(URDF_LOWER, URDF_UPPER))]
    rng = np.random.default_rng(2024)
    return corners + [rng.uniform(URDF_LOWER, URDF_UPPER) for _ in range(8)]


def test_the_project_uses_the_urdf_limits_and_an_unrotated_mount(arm):
    # the comparison below assumes the base frame = the mount frame without rotation and the URDF's limits
    assert np.array_equal(arm.mount_rpy, np.zeros(3))
    assert np.array_equal(arm.q_min, URDF_LOWER) and np.array_equal(arm.q_max, URDF_UPPER)


@pytest.mark.parametrize("q", joint_vectors(), ids=lambda q: np.array2string(q, precision=2))
def test_joint_axes_and_jaw_lie_on_the_urdf_chain(arm, q):
    pose = ArmPose(arm, q)
    axes, origins, links = urdf_chain(q, arm.mount_r)
    for j in range(4):
        # Direction, with its sign: the project's q has the URDF's zero and sign. 1e-5: the URDF writes pi as
        # 3.14159 (2.7e-6 rad short) and 2 pi/3 as 2.09439 (5.1e-6 rad short); exact DH alphas otherwise.
        e = axes[j] / np.linalg.norm(axes[j])
        assert np.linalg.norm(np.cross(pose.axis[j], e)) < 1e-5, (j, pose.axis[j], e)
        assert pose.axis[j] @ e > 0.0, (j, pose.axis[j], e)
        # Location: 1 mm. [KD]'s d_1 = 46.2 mm against the URDF's 14 + 33 = 47 mm moves joints D, C and B
        # by 0.8 mm along z_0; a_2 = 150.7 mm against the URDF's sqrt(40^2 + 145.3^2) = 150.705 mm adds 5 um.
        assert distance_to_line(pose.point[j], origins[j], axes[j]) < 1e-3, j
    # the jaw centre on the wrist (m1 link) z axis, which is joint B's axis
    wrist_origin, wrist_z = links[3][:3, 3], links[3][:3, 2]
    assert distance_to_line(pose.p_jaw, wrist_origin, wrist_z) < 1e-3      # the same 0.8 mm of d_1
    # Along it: measured from the foot of the common perpendicular of axes C and B (the wrist centre, where
    # [KD] puts frame 3), the jaw centre is d_4 = 0.180 m out; the URDF's jaws base is 0.033 + 0.09975 =
    # 0.13275 m out and its fingers span 0.13965 .. 0.22965 m, with their middle at 0.18465 m: 0.170 .. 0.190.
    foot = common_perpendicular_foot(origins[2], axes[2], origins[3], wrist_z)
    along = (pose.p_jaw - foot) @ wrist_z
    assert 0.170 <= along <= 0.190, along
    # and, from the URDF's own joint-B origin, between the fingers' root and tip
    from_b = (pose.p_jaw - wrist_origin) @ wrist_z
    assert FINGER_ROOT <= from_b <= FINGER_TIP, from_b


def test_with_the_urdf_shoulder_height_the_chains_coincide(arm):
    """With d_1 set to the URDF's 47 mm the only differences left are a_2 (5 um) and the URDF's rounded
    pi (2.7e-6 rad times <= 0.4 m, 1 um): every axis point within 0.02 mm of the URDF's axis."""
    urdf_arm = arm.with_values(d=np.r_[0.047, arm.d[1:]])
    for q in joint_vectors():
        pose = ArmPose(urdf_arm, q)
        axes, origins, links = urdf_chain(q, arm.mount_r)
        for j in range(4):
            assert distance_to_line(pose.point[j], origins[j], axes[j]) < 2e-5, (q, j)
        assert distance_to_line(pose.p_jaw, links[3][:3, 3], links[3][:3, 2]) < 2e-5, q


def test_the_jaw_frame_is_fixed_to_the_urdf_wrist(arm):
    """The jaw frame (DH frame 4 turned by tool_offset) is a frame of the wrist link: its orientation in the
    URDF's m1 frame is the same at every joint vector (this pins joint B's zero, which the points on its
    axis cannot see), and its x axis points out along the wrist axis, towards the fingers."""
    reference = None
    for q in joint_vectors():
        pose = ArmPose(arm, q)
        _, _, links = urdf_chain(q, arm.mount_r)
        relative = links[3][:3, :3].T @ pose.R_jaw
        if reference is None:
            reference = relative
        # 1e-5: the URDF's rounded pi and 2 pi/3 (<= 5.1e-6 rad) of rotation between the two at some q
        assert np.abs(relative - reference).max() < 1e-5, q
        assert pose.R_jaw[:, 0] @ links[3][:3, 2] > 1.0 - 1e-9, q


def rotation_vector(R):
    """The axis times the angle of a small rotation R (first order)."""
    return 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])


@pytest.mark.parametrize("q", joint_vectors()[16:], ids=lambda q: np.array2string(q, precision=2))
def test_the_same_joint_motion_moves_both_chains_the_same_way(arm, q):
    """Increasing q_j turns the distal links the same way in both chains, and the elbow (on axis C, fixed
    to the upper arm) and the jaw centre (fixed to the wrist) move with the same velocity."""
    h = 1e-6                                              # rad, finite-difference step
    pose = ArmPose(arm, q)
    _, _, links = urdf_chain(q, arm.mount_r)
    # the project's elbow and jaw as points fixed in the URDF's upper arm (child of D) and wrist (child of B)
    elbow_local = np.linalg.solve(links[1], np.r_[pose.point[2], 1.0])
    jaw_local = np.linalg.solve(links[3], np.r_[pose.p_jaw, 1.0])
    for j in range(4):
        dq = np.zeros(4)
        dq[j] = h
        moved = ArmPose(arm, q + dq)
        _, _, links_moved = urdf_chain(q + dq, arm.mount_r)
        # turn of the jaw frame (project) and of the m1 link (URDF) per radian: both the joint's unit axis;
        # 1e-5 covers the URDF's rounded pi and the O(h) error of the difference
        w_project = rotation_vector(moved.R_jaw @ pose.R_jaw.T) / h
        w_urdf = rotation_vector(links_moved[3][:3, :3] @ links[3][:3, :3].T) / h
        assert np.linalg.norm(w_project - w_urdf) < 1e-5, (j, w_project, w_urdf)
        # point velocities per radian: s x (r - p) differs by at most |s x (p_project - p_urdf)| <= 1 mm
        # (the axis locations above) plus |r| 1e-5 (directions): 1.1e-3 m/rad
        for k, local, link in ((2, elbow_local, 1), (None, jaw_local, 3)):
            before = pose.point[2] if k == 2 else pose.p_jaw
            after = moved.point[2] if k == 2 else moved.p_jaw
            v_project = (after - before) / h
            v_urdf = (links_moved[link] @ local - links[link] @ local)[:3] / h
            assert np.linalg.norm(v_project - v_urdf) < 1.1e-3, (j, k, v_project, v_urdf)
            if np.linalg.norm(v_urdf) > 0.05:             # a lever of 5 cm or more: the direction is defined
                cosine = v_project @ v_urdf / np.linalg.norm(v_project) / np.linalg.norm(v_urdf)
                assert cosine > 0.99, (j, k, cosine)


def test_increasing_q2_moves_the_elbow_the_same_way_in_both_chains(arm):
    q = np.array([np.pi, 1.0, 1.5, 0.0])
    dq = np.array([0.0, 0.05, 0.0, 0.0])
    _, origins, _ = urdf_chain(q, arm.mount_r)
    _, origins_moved, _ = urdf_chain(q + dq, arm.mount_r)
    d_urdf = origins_moved[2] - origins[2]                # the URDF's joint-C origin, on the elbow's axis
    d_project = ArmPose(arm, q + dq).point[2] - ArmPose(arm, q).point[2]
    # 0.05 rad at a 0.15 m upper arm: 7.5 mm; the two elbow points are <= 1 mm apart on the same axis line
    assert np.linalg.norm(d_urdf) > 5e-3
    assert d_project @ d_urdf / np.linalg.norm(d_project) / np.linalg.norm(d_urdf) > 0.999


# --- inverse kinematics (M3) --------------------------------------------------------------------------

def test_inverse_kinematics_round_trip(arm):
    rng = np.random.default_rng(7)
    margin = 0.2                                          # rad away from the limits: a regular neighbourhood
    for _ in range(12):
        q = rng.uniform(arm.q_min + margin, arm.q_max - margin)
        target = jaw_centre(arm, q)
        guess = np.clip(q + rng.uniform(-0.3, 0.3, 4), arm.q_min, arm.q_max)
        guess[3] = q[3]                                   # q_4 is kept: the jaw centre lies on joint B's axis
        solution = inverse_kinematics(arm, target, guess)
        assert solution[3] == q[3]
        assert np.all(solution >= arm.q_min) and np.all(solution <= arm.q_max)
        # 1e-7 m: a reached target is met to ~1e-15 m (Levenberg-Marquardt to a step of 1e-15 rad)
        assert np.linalg.norm(jaw_centre(arm, solution) - target) < 1e-7


def scipy_inverse_kinematics(arm, target, q_guess):
    """The inverse kinematics as it was solved before it had to run without scipy: scipy's bounded least
    squares (trust-region reflective) from the same start, to xtol = ftol = gtol = 1e-14."""
    least_squares = pytest.importorskip("scipy.optimize").least_squares
    lower, upper = arm.q_min[:3], arm.q_max[:3]
    start = np.clip(q_guess[:3], lower + 1e-9, upper - 1e-9)
    fit = least_squares(lambda x: jaw_centre(arm, np.concatenate((x, q_guess[3:]))) - target, start,
                        bounds=(lower, upper), xtol=1e-14, ftol=1e-14, gtol=1e-14)
    return np.concatenate((fit.x, q_guess[3:]))


def test_inverse_kinematics_matches_scipys_bounded_least_squares(arm):
    """Targets of 40 random poses 0.2 rad inside the limits, guesses within 0.1 rad: the same joint angles
    as scipy's least squares to 1e-8 rad (scipy stops up to ~1e-9 rad short), the jaw on the target to
    1e-13 m."""
    rng = np.random.default_rng(5)
    for _ in range(40):
        q = rng.uniform(arm.q_min + 0.2, arm.q_max - 0.2)
        target = jaw_centre(arm, q)
        guess = np.clip(q + rng.uniform(-0.1, 0.1, 4), arm.q_min, arm.q_max)
        guess[3] = q[3]
        solution = inverse_kinematics(arm, target, guess)
        np.testing.assert_allclose(solution, scipy_inverse_kinematics(arm, target, guess), rtol=0, atol=1e-8)
        assert np.linalg.norm(jaw_centre(arm, solution) - target) < 1e-13


def test_the_missions_reach_poses_match_scipys(arm, monkeypatch):
    """The default plan's reach and approach poses (schedule.py: the elbow-up guess, the object on the
    path's pause) equal those of scipy's least squares to 1e-9 rad."""
    from fmus.manipulator import schedule
    from fmus.manipulator.schedule_slave import TIMES

    times = {name: value for name, value, _ in TIMES} | {"fold_time": 12.0}
    args = (arm, schedule.STOW, schedule.OBJECT, schedule.GRASP_POSE, times, 0.06)
    ours = schedule.ArmPlan(*args)
    monkeypatch.setattr(schedule, "inverse_kinematics", lambda a, t, g: scipy_inverse_kinematics(a, t, g))
    reference = schedule.ArmPlan(*args)
    np.testing.assert_allclose(ours.q_reach, reference.q_reach, rtol=0, atol=1e-9)
    np.testing.assert_allclose(ours.q_above, reference.q_above, rtol=0, atol=1e-9)


def test_inverse_kinematics_refuses_an_unreachable_target(arm):
    # 1 m forward of the base: the chain is at most 0.0462 + 0.020 + 0.1507 + 0.020 + 0.180 = 0.42 m long
    target = arm.mount_r + np.array([1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="cannot reach"):
        inverse_kinematics(arm, target, np.array([np.pi, 1.3, 2.9, 0.0]))


# --- the jaw in NED --------------------------------------------------------------------------------------

def test_jaw_ned_is_vehicle_position_plus_rotated_jaw_centre(arm):
    rng = np.random.default_rng(11)
    q = np.array([np.pi, 1.3, 2.0, 0.5])
    attitudes = [(0.0, 0.0, 0.0), (0.7, 0.0, 0.0), (0.0, -0.7, 0.0), (0.0, 0.0, 2.5), (-0.4, 0.6, -1.9)]
    for phi, theta, psi in attitudes:
        eta = np.r_[rng.uniform(-20, 20, 3), phi, theta, psi]
        expected = eta[:3] + R_zyx(phi, theta, psi) @ jaw_centre(arm, q)
        assert np.allclose(jaw_ned(arm, q, eta), expected, rtol=0.0, atol=1e-12)     # the same arithmetic
        # and R_zyx is Rz(psi) Ry(theta) Rx(phi) (body -> NED), from elementary rotations
        R = rodrigues((0, 0, 1), psi) @ rodrigues((0, 1, 0), theta) @ rodrigues((1, 0, 0), phi)
        assert np.allclose(jaw_ned(arm, q, eta), eta[:3] + R @ jaw_centre(arm, q), rtol=0.0, atol=1e-12)
