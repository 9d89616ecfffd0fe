"""The Hinsdale arm's data (fmus/manipulator/hinsdale_alpha.yaml, from hkolano/UVMS-SysID-with-EAs at
/work/data) and data.load_parameters: every link's centre of mass through their URDF's chain (parsed
here: joint origins, rpy, axes) and through the project's chain with the file's numbers agree to < 1 mm;
the mount is the feasibility trial's; load_parameters(alpha5.yaml) is the unit's defaults."""
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from fmus.manipulator.data import DEFAULT_DATA, ArmData, load_parameters
from fmus.manipulator.dynamics import ArmDynamics
from fmus.manipulator.kinematics import ArmPose
from fmus.manipulator.slave import Manipulator

HINSDALE = Path(__file__).parents[2] / "fmus" / "manipulator" / "hinsdale_alpha.yaml"
URDF = Path("/work/data/urdf/blue_rov_hardware.urdf")
FLU_TO_FRD = np.diag([1.0, -1.0, -1.0])
JOINTS = ["r5m_joint5", "r5m_joint4", "r5m_joint3", "r5m_joint2"]            # E, D, C, B
LINKS = ["r5m_base_link", "r5m_shoulder_link", "r5m_upper_arm_link", "r5m_forearm_link", "r5m_wrist_link"]
# MagicNumAlpha.jl lines 12-17: centres of mass in their link frames; masses lines 33-38; jaw line 18
MA_COM = {"r5m_base_link": (-0.075, -0.006, -0.003), "r5m_shoulder_link": (0.005, -0.001, 0.016),
          "r5m_upper_arm_link": (0.073, 0.0, 0.0), "r5m_forearm_link": (0.017, -0.026, -0.002),
          "r5m_wrist_link": (0.0, 0.0, -0.098), "r5m_jaw": (0.0, 0.0, 0.0)}
MA_MASS = {"r5m_base_link": 0.341, "r5m_shoulder_link": 0.194, "r5m_upper_arm_link": 0.429,
           "r5m_forearm_link": 0.115, "r5m_wrist_link": 0.333, "r5m_jaw": 0.05}
POSES = [[0.0, 0.0, 0.0, 0.0], [3.100966, 0.078197, 0.027432, 1.610033], [1.5, 2.8, 0.4, 2.9],
         [0.9, 1.3, 2.5, 1.2], [5.9, 3.3, 3.2, 5.5], [4.0, 0.6, 1.7, 0.3]]


def rpy_matrix(r, p, y):
    """URDF's rpy: Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return (np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]]) @ np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
            @ np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]]))


def about(axis, angle):
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def urdf_frames(q_urdf):
    """{link: (R, p)} in their vehicle_frame (FLU) for their joint angles {joint: angle}."""
    root = ET.parse(URDF).getroot()
    by_child = {j.find("child").get("link"): j for j in root.findall("joint")}

    def frame(link):
        if link not in by_child:
            return np.eye(3), np.zeros(3)
        joint = by_child[link]
        R, p = frame(joint.find("parent").get("link"))
        origin = joint.find("origin")
        xyz = np.array([float(v) for v in origin.get("xyz", "0 0 0").split()])
        rpy = [float(v) for v in origin.get("rpy", "0 0 0").split()]
        p, R = p + R @ xyz, R @ rpy_matrix(*rpy)
        if joint.get("type") == "revolute":
            R = R @ about([float(v) for v in joint.find("axis").get("xyz").split()], q_urdf.get(joint.get("name"), 0.0))
        return R, p

    return {link: frame(link) for link in LINKS + ["r5m_jaw"]}


def urdf_centres(q):
    """Every link's centre of mass (the jaw lumped into the wrist), vehicle frame FRD, through their URDF
    with their joint angles q_1 - pi, q_2, q_3, q_4 (hinsdale_alpha.yaml, "Frames")."""
    frames = urdf_frames(dict(zip(JOINTS, np.asarray(q) - [np.pi, 0.0, 0.0, 0.0])))
    world = {link: FLU_TO_FRD @ (p + R @ np.array(MA_COM[link])) for link, (R, p) in frames.items()}
    wrist = (MA_MASS["r5m_wrist_link"] * world["r5m_wrist_link"] + MA_MASS["r5m_jaw"] * world["r5m_jaw"]) \
        / (MA_MASS["r5m_wrist_link"] + MA_MASS["r5m_jaw"])
    return np.array([world[link] for link in LINKS[:4]] + [wrist])


pytestmark = pytest.mark.skipif(not URDF.exists(), reason="the Hinsdale data set is not at /work/data")


@pytest.mark.parametrize("q", POSES)
def test_every_links_centre_of_mass_agrees_with_their_urdf_chain_within_a_millimetre(q):
    arm = ArmData.from_yaml(HINSDALE)
    pose = ArmPose(arm, q)
    ours = np.array([pose.p[i] + pose.R[i] @ arm.com[i] for i in range(5)])
    residual = np.linalg.norm(ours - urdf_centres(q), axis=1)
    assert residual.max() < 1e-3, residual
    dynamics = ArmDynamics(arm, q, 997.0, 9.81)                 # and the dynamics' bodies are those points
    np.testing.assert_allclose(dynamics.bodies.com[:5], ours, atol=1e-12)


def test_the_jaw_frame_is_their_jaw_origin():
    arm = ArmData.from_yaml(HINSDALE)
    for q in POSES:
        R, p = urdf_frames(dict(zip(JOINTS, np.asarray(q) - [np.pi, 0.0, 0.0, 0.0])))["r5m_jaw"]
        assert np.linalg.norm(ArmPose(arm, q).p_jaw - FLU_TO_FRD @ p) < 1e-3


def test_the_mount_is_their_urdfs_in_frd_and_the_feasibility_trials():
    arm = ArmData.from_yaml(HINSDALE)
    R, p = urdf_frames({})["r5m_base_link"]
    np.testing.assert_allclose(arm.mount_r, FLU_TO_FRD @ p, atol=1e-12)
    np.testing.assert_allclose(arm.mount_r, [0.25, 0.10965, -0.005], atol=1e-12)
    np.testing.assert_allclose(arm.mount_rpy, [np.pi, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(ArmPose(arm, np.zeros(4)).R[0], FLU_TO_FRD @ R, atol=1e-12)


def test_the_lumped_wrist_and_the_totals():
    arm = ArmData.from_yaml(HINSDALE)
    assert arm.mass.sum() == pytest.approx(0.341 + 0.194 + 0.429 + 0.115 + 0.333 + 0.05)
    assert arm.volume.sum() == pytest.approx((0.202 + 0.018 + 0.203 + 0.025 + 0.155 + 0.02) * 1e-3)
    assert arm.mass[4] * arm.com[4, 2] == pytest.approx(-0.333 * 0.098 - 0.05 * 0.190)
    assert arm.volume[4] * arm.cob[4, 2] == pytest.approx((-0.155 * 0.098 - 0.02 * 0.190) * 1e-3)


def test_load_parameters_of_alpha5_are_the_units_defaults():
    unit = Manipulator(instance_name="arm", resources=None)
    values = load_parameters(DEFAULT_DATA)
    assert len(values) == 6 + 11 + 2 + 8 + 16 + 10 + 30
    assert {name: unit.par[name] for name in values} == values
    assert all(type(unit.par[name]) is type(value) for name, value in values.items())


def test_load_parameters_of_the_hinsdale_file_set_the_unit_to_that_arm():
    unit = Manipulator(instance_name="arm", resources=None)
    values = load_parameters(HINSDALE)
    assert values["mount_y"] == 0.10965 and values["mount_phi"] == np.pi and values["dh_d[4]"] == -0.190
    assert values["link_mass[4]"] == 0.383 and values["link_com[0,1]"] == -0.075
    unit.par.update(values)
    arm, hinsdale = unit.arm_data(), ArmData.from_yaml(HINSDALE)
    for name in ("d", "a", "alpha", "offset", "mass", "com", "volume", "cob", "mount_r", "mount_rpy", "q_min",
                 "q_max"):
        np.testing.assert_array_equal(getattr(arm, name), getattr(hinsdale, name))
