"""Statics and inertia of the arm (fmus/manipulator/dynamics.py, eqs M5-M9), against independent sums over
the links of alpha5.yaml (read here with a plain YAML loader, not through ArmData).

Frames: vehicle body FRD at O', NED earth frame (z down); wrenches [F; M at O']. The link frames come from
ArmPose (link i's com/cob are given in its frame (R[i], p[i])): the kinematics is tested elsewhere
(test_arm_kinematics.py); here only the sums of forces and moments are re-done.
"""
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from ruamel.yaml import YAML
from scipy.optimize import brentq

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repository root, for `import fmus`

from fmus.common.kinematics import R_zyx, skew  # noqa: E402
from fmus.manipulator.data import DEFAULT_DATA, ArmData  # noqa: E402
from fmus.manipulator.dynamics import ArmDynamics, static_wrench  # noqa: E402
from fmus.manipulator.kinematics import ArmPose  # noqa: E402

RHO, G = 1000.0, 9.82            # kg/m^3 and m/s^2, the unit's defaults (fmus/manipulator/slave.py)
ZERO6, ZERO4, ZERO3 = np.zeros(6), np.zeros(4), np.zeros(3)
DEG = math.pi / 180.0
POSES = [np.zeros(4), np.array([np.pi, 1.3, 2.87, 0.0]), np.array([1.0, 2.0, 1.5, 3.0]),
         np.array([0.3, 0.5, 2.5, 1.0]), np.array([6.3, 3.8, 3.5, 6.2]), np.array([4.0, 0.2, 0.1, 5.0])]
ATTITUDES = [(0.0, 0.0, 0.0), (40 * DEG, 0.0, 0.0), (0.0, -40 * DEG, 0.0), (-40 * DEG, 40 * DEG, 1.2),
             (25 * DEG, -35 * DEG, -2.0)]


@pytest.fixture(scope="module")
def arm():
    return ArmData.from_yaml()


@pytest.fixture(scope="module")
def links():
    """Masses, volumes, com and cob of the links, straight from alpha5.yaml."""
    raw = YAML(typ="safe").load(DEFAULT_DATA.read_text())["links"]
    return (np.array(raw["mass"], float), np.array(raw["volume"], float), np.array(raw["com"], float),
            np.array(raw["cob"], float))


def gravity_body(phi, theta, psi):
    return R_zyx(phi, theta, psi).T @ np.array([0.0, 0.0, G])


def loads(arm, links, q, attitude, rho, held_mass=0.0, held_density=1.0):
    """The weights (at the centres of mass) and buoyancies (at the centres of buoyancy) of the links and of
    the held object (both at the jaw centre): a list of (force, point) in the vehicle frame."""
    mass, volume, com, cob = links
    pose = ArmPose(arm, q)
    g_b = gravity_body(*attitude)
    out = []
    for i in range(5):
        out.append((mass[i] * g_b, pose.p[i] + pose.R[i] @ com[i], i))                 # weight
        out.append((-rho * volume[i] * g_b, pose.p[i] + pose.R[i] @ cob[i], i))        # buoyancy
    if held_mass > 0.0:
        out.append((held_mass * g_b, pose.p_jaw, 4))
        out.append((-rho * held_mass / held_density * g_b, pose.p_jaw, 4))
    return out, pose


def rest_wrench(dynamics, attitude):
    return dynamics.wrench(np.r_[0.0, 0.0, 0.0, attitude], ZERO6, ZERO6, ZERO4, ZERO4, ZERO3)


@pytest.mark.parametrize("held", [(0.0, 1.0), (1.0, 2700.0)], ids=["arm", "arm+1kg_aluminium"])
def test_static_wrench_is_weight_minus_buoyancy_with_moments_about_O(arm, links, held):
    for q in POSES:
        for attitude in ATTITUDES:
            forces, _ = loads(arm, links, q, attitude, RHO, *held)
            expected = np.zeros(6)
            for f, r, _ in forces:
                expected[:3] += f
                expected[3:] += np.cross(r, f)
            F_m, _ = rest_wrench(ArmDynamics(arm, q, RHO, G, *held), attitude)
            # 1e-9 of the largest entry: the same sums in another order (~1e-15 relative); the yaml's
            # numbers and the frames are the same, so anything beyond round-off is a wrong term
            np.testing.assert_allclose(F_m, expected, rtol=0.0, atol=1e-9 * np.abs(expected).max())
            eta = np.r_[5.0, -3.0, 20.0, attitude]        # static_wrench: the same, the position plays no part
            np.testing.assert_allclose(static_wrench(arm, q, eta, RHO, G, *held), expected, rtol=0.0,
                                       atol=1e-9 * np.abs(expected).max())


def test_level_heave_force_is_the_arm_wet_weight(arm, links):
    mass, volume, _, _ = links
    assert math.isclose(mass.sum(), 1.272, abs_tol=1e-12)            # kg, [KD] Table 2
    assert math.isclose(volume.sum(), 0.573e-3, abs_tol=1e-15)       # m^3, [KD] Table 3
    wet_weight = (1.272 - RHO * 0.573e-3) * G                        # 6.86418 N
    assert math.isclose(wet_weight, 6.864, abs_tol=5e-4)
    for q in POSES:
        F_m = static_wrench(arm, q, ZERO6, RHO, G)
        # the force does not depend on the pose; 1e-9 N: round-off of a sum of ten terms of ~10 N
        assert abs(F_m[2] - wet_weight) < 1e-9, (q, F_m)
        assert abs(F_m[0]) < 1e-12 and abs(F_m[1]) < 1e-12
    # in air the whole weight
    assert abs(static_wrench(arm, POSES[1], ZERO6, 0.0, G)[2] - 1.272 * G) < 1e-9


def potential(arm, links, q, attitude, rho, held_mass=0.0, held_density=1.0):
    """U(q) of the arm (and object) in the vehicle frame: -sum f . r over the weights and buoyancies."""
    forces, _ = loads(arm, links, q, attitude, rho, held_mass, held_density)
    return -sum(f @ r for f, r, _ in forces)


@pytest.mark.parametrize("held", [(0.0, 1.0), (1.0, 2700.0)], ids=["arm", "arm+1kg_aluminium"])
def test_joint_torques_at_rest_hold_the_distal_links(arm, links, held):
    """Derivation. Cut the chain at joint j: the links i >= j (the object with link 4) feel their weights
    W_i at c_i and buoyancies B_i at b_i (external forces, vehicle frame) and the wrench of joint j. At
    rest the sum of moments about the joint's point p_j is zero, so joint j applies the moment
    -sum_{i >= j} (r_i - p_j) x f_i; the actuator supplies its component along the axis s_j:

        tau_j = -s_j . sum_{i >= j} [(c_i - p_j) x W_i + (b_i - p_j) x B_i]

    (the torque the motor applies to the distal links in the +q_j sense). Equivalently, by virtual work,
    tau_j = dU/dq_j with U = -sum f . r the potential of these forces (checked by central differences)."""
    for q in POSES:
        for attitude in ATTITUDES[:4]:
            forces, pose = loads(arm, links, q, attitude, RHO, *held)
            _, tau = rest_wrench(ArmDynamics(arm, q, RHO, G, *held), attitude)
            expected = np.zeros(4)
            for j in range(4):
                s, p = pose.axis[j], pose.point[j]
                expected[j] = -s @ sum(np.cross(r - p, f) for f, r, link in forces if link >= j + 1)
            # 1e-9 of the largest torque (or 1e-12 N m): round-off only
            np.testing.assert_allclose(tau, expected, rtol=0.0, atol=max(1e-9 * np.abs(expected).max(), 1e-12))
            h = 1e-5                                    # rad; central difference error h^2 U''' ~ 1e-10 N m
            gradient = [(potential(arm, links, q + h * e, attitude, RHO, *held)
                         - potential(arm, links, q - h * e, attitude, RHO, *held)) / (2 * h) for e in np.eye(4)]
            np.testing.assert_allclose(tau, gradient, rtol=0.0, atol=1e-8)


def test_positive_torque_accelerates_the_joint_positively(arm):
    """The torque convention of the model: without gravity, buoyancy and motion, qdd = e_j needs
    tau = H e_j with H the joint-space inertia, positive definite, so tau_j > 0."""
    for q in POSES:
        dynamics = ArmDynamics(arm, q, RHO, 0.0)
        H = np.column_stack([dynamics.wrench(ZERO6, ZERO6, ZERO6, ZERO4, e, ZERO3)[1] for e in np.eye(4)])
        assert np.allclose(H, H.T, rtol=0.0, atol=1e-12 * np.abs(H).max())
        assert np.linalg.eigvalsh(H).min() > 0.0, q


def stretched_pose(arm):
    """Joint E turned to face forward (q_1 = pi) and q_2, q_3 found by root search so that the upper arm
    (joint D to C) and the forearm (joint B's point to the jaw centre) are horizontal and point forward."""
    def upper_arm(q2):
        pose = ArmPose(arm, [np.pi, q2, 0.0, 0.0])
        return pose.point[2] - pose.point[1]

    def forearm(q2, q3):
        pose = ArmPose(arm, [np.pi, q2, q3, 0.0])
        return pose.p_jaw - pose.point[3]

    def root(f, lo, hi, forward):
        grid = np.linspace(lo, hi, 200)
        z = np.array([f(x)[2] for x in grid])
        for k in np.nonzero(np.sign(z[:-1]) != np.sign(z[1:]))[0]:
            x = brentq(lambda x: f(x)[2], grid[k], grid[k + 1], xtol=1e-14)
            if forward(f(x)):
                return x
        raise AssertionError("no horizontal, forward root")

    q2 = root(upper_arm, arm.q_min[1], arm.q_max[1], lambda v: v[0] > 0.99 * np.linalg.norm(v))
    q3 = root(lambda x: forearm(q2, x), arm.q_min[2], arm.q_max[2], lambda v: v[0] > 0.99 * np.linalg.norm(v))
    return np.array([np.pi, q2, q3, 0.0])


def test_rated_lift_at_full_reach_is_within_the_joint_rating(arm):
    """2.0 kg ([RA5001]) of aluminium (2700 kg/m^3) at full reach, in water: every |tau_j| <= 9 N m (URDF
    effort). Numbers (q = [pi, 1.30216, 2.87295, 0], the jaw 0.3307 m ahead of joint D, 0.020 m above it):
        water (rho 1000): tau = [0, -4.937, 2.472, 0.0001] N m   (the arm alone: [0, -0.848, 0.246, 0.0001])
        air   (rho 0):    tau = [0, -7.880, 3.910, 0.0001] N m   (the arm alone: [0, -1.385, 0.375, 0.0001])
    """
    q = stretched_pose(arm)
    pose = ArmPose(arm, q)
    reach = pose.p_jaw - pose.point[1]
    # the full reach: a_2 + d_4 = 0.1507 + 0.180 m forward of joint D, and a_3 = 0.020 m up (z < 0: the
    # forearm's axis sits a_3 beside the elbow's); 1e-9 m: the roots are found to 1e-14 rad
    assert abs(reach[0] - 0.3307) < 1e-9 and abs(reach[1]) < 1e-9 and abs(reach[2] + 0.020) < 1e-9
    assert np.all(q >= arm.q_min) and np.all(q <= arm.q_max)
    _, tau_water = rest_wrench(ArmDynamics(arm, q, 1000.0, G, arm.rated_lift, 2700.0), (0.0, 0.0, 0.0))
    _, tau_air = rest_wrench(ArmDynamics(arm, q, 0.0, G, arm.rated_lift, 2700.0), (0.0, 0.0, 0.0))
    print("stretched pose", q, "tau in water", tau_water, "tau in air", tau_air)
    assert arm.rated_lift == 2.0
    assert np.all(np.abs(tau_water) <= arm.torque_limit) and arm.torque_limit == 9.0
    assert np.all(np.isfinite(tau_air))
    # the shoulder carries the object's wet weight at 0.33 m: 2 (1 - 1000/2700) 9.82 0.3307 = 4.09 N m of
    # the 4.94; less than 1 N m left for the arm's own wet weight (6.86 N, its centre < 0.15 m out)
    object_moment = 2.0 * (1 - 1000.0 / 2700.0) * G * reach[0]
    assert object_moment < abs(tau_water[1]) < object_moment + 1.0


# --- reflected inertia and momentum (M8) -------------------------------------------------------------

@pytest.mark.parametrize("held", [(0.0, 1.0), (1.5, 2700.0)], ids=["arm", "arm+1.5kg"])
def test_reflected_inertia_is_symmetric_positive_semidefinite(arm, held):
    for q in POSES:
        for rho in (0.0, RHO):
            M = ArmDynamics(arm, q, rho, G, *held).M_m
            scale = np.abs(M).max()
            assert np.abs(M - M.T).max() <= 1e-12 * scale                  # round-off of X^T M X
            assert np.linalg.eigvalsh(0.5 * (M + M.T)).min() >= -1e-12 * scale


@pytest.mark.parametrize("held", [(0.0, 1.0), (1.5, 2700.0)], ids=["arm", "arm+1.5kg"])
def test_reflected_inertia_in_air_is_the_rigid_body_inertia(arm, held):
    for q in POSES:
        dynamics = ArmDynamics(arm, q, 0.0, G, *held)
        m, c, _, _ = dynamics.mass_properties()
        assert math.isclose(m, arm.mass.sum() + held[0], rel_tol=1e-15)
        M = dynamics.M_m
        # [m I, -m S(c); m S(c), I_O]: the inertia of the arm at O' (the velocity at c is v + w x c)
        np.testing.assert_allclose(M[:3, :3], m * np.eye(3), rtol=0.0, atol=1e-12)
        np.testing.assert_allclose(M[:3, 3:], -m * skew(c), rtol=0.0, atol=1e-12)
        np.testing.assert_allclose(M[3:, :3], m * skew(c), rtol=0.0, atol=1e-12)


def test_reflected_inertia_in_water_adds_the_morison_added_mass(arm, links):
    """The translational block in water: m_arm I + sum over the links of C_A rho pi D^2/4 L (I - e e^T)
    (each link's cylinder, normal to its axis e, [DNV]) + the object's C_A rho V I (a sphere)."""
    raw = YAML(typ="safe").load(DEFAULT_DATA.read_text())
    start, end = np.array(raw["links"]["cylinder_start"]), np.array(raw["links"]["cylinder_end"])
    D, C_A = raw["links"]["diameter"], raw["hydrodynamics"]["added_mass_coefficient"]
    C_A_object = raw["object"]["added_mass_coefficient"]
    held_mass, held_density = 1.5, 2700.0
    for q in POSES:
        pose = ArmPose(arm, q)
        expected = (links[0].sum() + held_mass) * np.eye(3) + C_A_object * RHO * held_mass / held_density * np.eye(3)
        for i in range(5):
            a, b = pose.p[i] + pose.R[i] @ start[i], pose.p[i] + pose.R[i] @ end[i]
            L = np.linalg.norm(b - a)
            e = (b - a) / L
            expected += C_A * RHO * math.pi * D ** 2 / 4 * L * (np.eye(3) - np.outer(e, e))
        M = ArmDynamics(arm, q, RHO, G, held_mass, held_density).M_m
        np.testing.assert_allclose(M[:3, :3], expected, rtol=0.0, atol=1e-12 * np.abs(expected).max())


def random_states(n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = rng.uniform([0.0, 0.0, 0.0, 0.0], [6.3, 3.8, 3.5, 6.2])
        eta = np.r_[rng.uniform(-5, 5, 3), rng.uniform(-0.7, 0.7, 2), rng.uniform(-3, 3)]
        yield (q, eta, rng.normal(0, 0.5, 6), rng.normal(0, 1.0, 6), rng.normal(0, 0.4, 4), rng.normal(0, 2.0, 4),
               rng.normal(0, 0.3, 3), rng.normal(0, 1.0, 6))


def test_wrench_is_affine_in_the_base_acceleration(arm):
    """F_m(nu_dot0 + a) = F_m(nu_dot0) - M_m a (M8) at any velocity, joint motion and current: the base
    acceleration enters every link's acceleration (and relative acceleration) additively, drag not at all."""
    for held in ((0.0, 1.0), (1.0, 2700.0)):
        for q, eta, nu, nu_dot, qd, qdd, v_c, a in random_states(10, 5):
            dynamics = ArmDynamics(arm, q, RHO, G, *held)
            F0, _ = dynamics.wrench(eta, nu, nu_dot, qd, qdd, v_c)
            F1, _ = dynamics.wrench(eta, nu, nu_dot + a, qd, qdd, v_c)
            expected = F0 - dynamics.M_m @ a
            # 1e-10 of the wrench's size: round-off of sums of terms of ~10 N and ~1 N m
            scale = max(np.abs(F0).max(), np.abs(dynamics.M_m @ a).max())
            np.testing.assert_allclose(F1, expected, rtol=0.0, atol=1e-10 * scale)
            # and the zero-acceleration form of the brief
            Fz, _ = dynamics.wrench(eta, nu, ZERO6, qd, qdd, v_c)
            Fa, _ = dynamics.wrench(eta, nu, a, qd, qdd, v_c)
            np.testing.assert_allclose(Fa, Fz - dynamics.M_m @ a, rtol=0.0, atol=1e-10 * scale)


def test_momentum_of_a_pure_translation(arm):
    rng = np.random.default_rng(9)
    for q in POSES:
        for held in ((0.0, 1.0), (1.0, 2700.0)):
            dynamics = ArmDynamics(arm, q, RHO, G, *held)
            m, c, _, _ = dynamics.mass_properties()
            v = rng.normal(0, 1.0, 3)
            h = dynamics.momentum(np.r_[v, 0.0, 0.0, 0.0], ZERO4)
            # linear momentum m v; angular momentum about O' of a translating body c x m v (1e-12: round-off)
            np.testing.assert_allclose(h[:3], m * v, rtol=0.0, atol=1e-12 * m * np.abs(v).max())
            np.testing.assert_allclose(h[3:], np.cross(c, m * v), rtol=0.0, atol=1e-12 * m * np.abs(v).max())
