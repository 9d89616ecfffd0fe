"""The arm's part of a results CSV: which columns the arm's pictures need, and `ArmRun`, the table read
as time, pose, joints, wrench, grasps and the object (mission/arm_figures.py, arm_animation.py)."""
from pathlib import Path

import numpy as np

from cosim.errors import CosimError
from cosim.observers.recorder import read_results

from .pickup import grasps
from .scene import POSE

JOINT_NAMES = ("E", "D", "C", "B")       # q_1 .. q_4
WRENCH = ("F_X", "F_Y", "F_Z", "F_K", "F_M", "F_N")
JOINTS = ("q_1", "q_2", "q_3", "q_4")
HINT = ("record the manipulator unit's q_1..q_4 and F_X..F_N and the vehicle's x y z phi theta psi: "
        "run a scenario with the arm as a unit, e.g. scenarios/sampling_1kg_arm.yaml")


def _unit_of(header, names, prefer):
    """The unit whose `unit.name` columns hold all `names` (`prefer` first), or None."""
    units = [prefer] + sorted({c.split(".", 1)[0] for c in header if "." in c} - {prefer})
    for unit in units:
        if all(f"{unit}.{n}" in header for n in names):
            return unit
    return None


def missing_columns(header):
    """The columns the arm pictures need and `header` lacks ([] when it has them all)."""
    missing = []
    if _unit_of(header, JOINTS + WRENCH, "manipulator") is None:
        missing += [f"manipulator.{n}" for n in JOINTS + WRENCH if f"manipulator.{n}" not in header]
    if _unit_of(header, POSE, "vehicle") is None:
        missing += [f"vehicle.{n}" for n in POSE if f"vehicle.{n}" not in header]
    return missing


def has_arm(header):
    return not missing_columns(header)


def require_arm(header, path):
    missing = missing_columns(header)
    if missing:
        raise CosimError(f"{str(path)!r} has no arm to draw: it lacks the column(s) {', '.join(missing)}",
                         hint=HINT)


class ArmRun:
    """The arm's part of a results table: time t (n,), pose eta (n, 6), reference eta_r (n, 6) or None,
    joint angles q (n, 4), wrench (n, 6), grasps [(time, mass)] and the object (`object_position`);
    `subtitle` (controller, scenario, navigation: mission/run_info.py) goes under the figures' titles."""

    def __init__(self, header, data, name="run", subtitle=""):
        arm_unit = _unit_of(header, JOINTS + WRENCH, "manipulator")
        vehicle = _unit_of(header, POSE, "vehicle")
        if arm_unit is None or vehicle is None:
            require_arm(header, name)
        col = {c: i for i, c in enumerate(header)}

        def take(unit, names):
            return data[:, [col[f"{unit}.{n}"] for n in names]]

        def optional(unit, n):
            return data[:, col[f"{unit}.{n}"]] if f"{unit}.{n}" in col else None

        self.name, self.t, self.subtitle = name, data[:, 0], subtitle
        self.eta, self.q, self.wrench = take(vehicle, POSE), take(arm_unit, JOINTS), take(arm_unit, WRENCH)
        reference = _unit_of(header, [n + "_r" for n in POSE], "reference")
        self.eta_r = None if reference is None else take(reference, [n + "_r" for n in POSE])
        self.grasps = grasps(header, data)
        self.ee = take(arm_unit, ("ee_x", "ee_y", "ee_z")) if all(
            f"{arm_unit}.{n}" in col for n in ("ee_x", "ee_y", "ee_z")) else None
        self.grasped = optional(arm_unit, "grasped")
        self.grasp_distance = optional(arm_unit, "grasp_distance")
        self.held_mass = optional(arm_unit, "held_mass")

    def title(self, what):
        return f"{self.name}: {what}" + (f"\n{self.subtitle}" if self.subtitle else "")

    def __len__(self):
        return len(self.t)

    def row(self, time):
        """The index of the row nearest `time`."""
        k = int(np.clip(np.searchsorted(self.t, time), 0, len(self.t) - 1))
        return k - 1 if k > 0 and abs(self.t[k - 1] - time) <= abs(self.t[k] - time) else k

    def object_position(self):
        """(index, NED position (3,), grasped) of the object: the jaw centre when the jaws closed on it,
        the row before the first grasped row (the arm shows a closing after the step that starts with
        it, mission/pickup.py); when it is never grasped, before the first row the jaw's distance to it
        is known (a miss); or None."""
        if self.ee is None:
            return None
        if self.grasped is not None and np.any(self.grasped > 0.5):
            k = max(int(np.flatnonzero(self.grasped > 0.5)[0]) - 1, 0)
            return k, self.ee[k].copy(), True
        if self.grasp_distance is not None and np.any(self.grasp_distance >= 0.0):
            k = max(int(np.flatnonzero(self.grasp_distance >= 0.0)[0]) - 1, 0)
            return k, self.ee[k].copy(), False
        return None

    def grasp_index(self):
        """The row of the first grasp (or of the miss), or None."""
        if self.grasps:
            return self.row(self.grasps[0][0])
        found = self.object_position()
        return None if found is None else found[0]


def load(path):
    header, data, _ = read_results(path)
    require_arm(header, path)
    return ArmRun(header, data, Path(path).stem)
